"""Local worker processes that every floor may start: when forking them is safe.

Forked workers inherit the imported modules and compiled kernels (no start-up cost), but
forking after numba's OpenMP or workqueue layer has started is unsafe; spawned workers
start a fresh interpreter (and need the caller's ``__main__`` guard).
"""

from __future__ import annotations

import os

__all__ = ["cpu_count", "start_method"]


def start_method() -> str:
    """``"fork"`` while numba's threading layer is not running here, else ``"spawn"``."""
    import multiprocessing as mp

    import numba

    if "fork" not in mp.get_all_start_methods():
        return "spawn"
    try:
        numba.threading_layer()
    except ValueError:  # "Threading layer is not initialized"
        return "fork"
    return "spawn"


def cpu_count() -> int:
    """The cores this process may run on (its affinity, not the machine's count)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1
