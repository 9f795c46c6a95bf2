"""``python -m magclamp.cli``."""

import sys

from . import main

sys.exit(main())
