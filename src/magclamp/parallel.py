"""Local worker processes that every floor may start: when forking them is safe.

Forked workers inherit the imported modules and compiled kernels (no start-up cost), but
forking after numba's OpenMP or workqueue layer has started is unsafe; spawned workers
start a fresh interpreter (and need the caller's ``__main__`` guard).
"""

from __future__ import annotations

import functools
import os
from typing import Any

__all__ = ["cpu_count", "keep_dynamic_heap", "progress_bar", "start_method"]


def start_method() -> str:
    """``"fork"`` while this process runs one thread and no numba threads, else ``"spawn"``.

    A fork copies only the calling thread: a lock another thread held (numba's pool,
    a progress bar's monitor, a client's event loop) stays locked in the child forever.
    """
    import multiprocessing as mp
    import threading

    import numba

    if "fork" not in mp.get_all_start_methods() or threading.active_count() > 1:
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


_HEAP_SET = False


def keep_dynamic_heap() -> None:
    """Undo a worker's fixed glibc heap thresholds, once per process (Linux only).

    Dask's nannies start workers with ``MALLOC_TRIM_THRESHOLD_=65536``; any explicit
    threshold turns off glibc's dynamic mmap threshold, so every array of a case (160 kB
    at 2 s and 10 kHz) is mmapped and faulted in afresh, and the cases ran 1.9x slower.
    Setting the thresholds here (trim at 128 MiB, mmap above 16 MiB) restores the
    reuse of freed memory on any cluster, including one started by someone else.
    """
    global _HEAP_SET
    if _HEAP_SET:
        return
    _HEAP_SET = True
    import ctypes
    import ctypes.util
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        m_trim_threshold, m_mmap_threshold = -1, -3  # from glibc's malloc.h
        libc.mallopt(m_trim_threshold, 128 * 2**20)
        libc.mallopt(m_mmap_threshold, 16 * 2**20)
    except (OSError, AttributeError):  # not glibc (musl): nothing to undo
        return


def progress_bar(**kwargs: Any) -> Any:
    """A tqdm bar on stderr without tqdm's monitor thread, so that a fork stays safe.

    tqdm starts one monitor thread for all its bars; with it running,
    :func:`start_method` would have to spawn workers. The monitor only thins the updates
    of stalled bars, which ours, updated per batch or hit, do not need.

    Parameters
    ----------
    **kwargs
        As for ``tqdm.tqdm`` (``total``, ``desc``, ``unit``, ``disable`` ...).
    """
    return _bar_class()(**kwargs)


@functools.cache
def _bar_class() -> Any:
    """The bar class without the monitor, made once (tqdm imported only when one is wanted)."""
    from tqdm import tqdm

    class _Bar(tqdm):  # type: ignore[type-arg,misc]
        monitor_interval = 0  # on this subclass only: the user's own bars keep theirs

    return _Bar
