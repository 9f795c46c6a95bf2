"""One way to time every contender of a benchmark: a warm-up call, then the best of N.

Every ``bench_*.py`` times magclamp and its peers with :func:`best`, so that no contender
is timed once where another is timed best of several.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


def best(fn: Callable[[], Any], repeat: int = 3, *, warm_up: bool = True) -> tuple[float, Any]:
    """The shortest of ``repeat`` timed calls of ``fn`` (s) and the last call's result.

    With ``warm_up``, one untimed call first (numba compiles or loads its cache there).
    """
    if warm_up:
        fn()
    out, times = None, []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out
