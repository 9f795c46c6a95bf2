"""The ``magclamp`` command line: parses, calls the library, formats. No physics here.

Exit status: 0 success, 2 bad input or usage (one line ``error: ...`` on stderr),
1 internal error. Nothing is printed on stdout when a command fails. The commands live
in :mod:`.models` and :mod:`.data`, the shared pieces in :mod:`._util`.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from ..errors import InputError, MagclampError
from . import data, follow, models, sweep
from ._util import Parser, UsageError

__all__ = ["build_parser", "main"]

EXIT_OK, EXIT_INTERNAL, EXIT_USAGE = 0, 1, 2


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``magclamp``."""
    from .. import __version__

    p = Parser(prog="magclamp", description="Motion models of magnetic master-slave clamps.")
    p.add_argument("--version", action="version", version=f"magclamp {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    models.register(sub)
    data.register(sub)
    follow.register(sub)
    sweep.register(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``magclamp``; return the exit status."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args_list
    try:
        args = build_parser().parse_args(args_list)
        out = args.func(args)
    except SystemExit as exc:  # --help and --version
        return int(exc.code or 0)
    except (UsageError, MagclampError, InputError) as exc:
        if debug:
            raise
        msg = str(exc).replace("\n", " ")
        print(f"error: {msg}", file=sys.stderr)
        return EXIT_USAGE
    except Exception as exc:
        if debug:
            raise
        print(
            f"error: internal error ({type(exc).__name__}: {exc}); rerun with --debug",
            file=sys.stderr,
        )
        return EXIT_INTERNAL
    print(out)
    return EXIT_OK
