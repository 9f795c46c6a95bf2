"""The page's workers: verdicts and max-feed searches in processes of their own.

A verdict is a whole ``follow`` run and a max-feed search ten of them; run in the
server's process they held its interpreter lock, and every visitor waited on the others
(16 visitors served one after another, the last after 186 s). Here they run in small
process pools: the server only lays out pages and posts answers.

A job carries what it needs (the program's file in the visitor's private folder, the
inputs, the parameter file's bytes) and talks back through two small files beside the
program: ``.progress-<gen>`` (the share of samples done) and ``.stop-<gen>`` (the page
has newer inputs: the job stops at its next stretch).
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import Cancelled, InputError, MagclampError
from .session import Inputs, Session

__all__ = ["Job", "cancel", "progress_of", "shutdown", "start", "submit"]

#: Processes for verdicts, and for max-feed searches (behind them, so that a search never
#: keeps a visitor's first verdict waiting).
VERDICT_WORKERS = 2
SEARCH_WORKERS = 1
_POOLS: dict[str, ProcessPoolExecutor] = {}
#: A worker's clamps, kept across jobs (the magnet wrench's table costs ~0.5 s).
_CLAMPS: dict[tuple[Any, ...], Any] = {}


@dataclass(frozen=True)
class Job:
    """One visitor's question, as a worker process receives it."""

    kind: str  # "verdict", "max_feed" or "probability"
    folder: str
    program: str
    params_json: bytes | None
    inputs: Inputs
    gen: int


class _Borrowed:
    """The visitor's folder, used by a worker and never removed by it."""

    def __init__(self, name: str) -> None:
        self.name = name

    def cleanup(self) -> None:
        """The page removes the folder, not the worker."""


def _warm() -> None:
    """Each worker's start: the simulator imported and its compiled kernels loaded."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the server's to handle
    os.nice(10)  # the server's answers to visitors come before the workers' sums
    from ..toolpath import follow  # noqa: F401


def _pool(kind: str) -> ProcessPoolExecutor:
    kind = "verdict" if kind == "verdict" else "max_feed"  # a probability: a search's pool
    if kind not in _POOLS:
        n = VERDICT_WORKERS if kind == "verdict" else SEARCH_WORKERS
        ctx = multiprocessing.get_context("spawn")  # the server has threads: never fork it
        _POOLS[kind] = ProcessPoolExecutor(n, mp_context=ctx, initializer=_warm)
    return _POOLS[kind]


def start() -> None:
    """Begin both pools (their processes start and load the kernels while pages open)."""
    for kind in ("verdict", "max_feed"):
        _pool(kind).submit(int)


def shutdown() -> None:
    """Stop the pools and their processes at once (the server is stopping).

    A running job is not waited for: its process is terminated (the executor keeps its
    processes in ``_processes``; there is no public way to stop a running call).
    """
    while _POOLS:
        _, pool = _POOLS.popitem()
        procs = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            proc.terminate()
        for proc in procs:
            proc.join(timeout=5)


def submit(job: Job) -> Future[Any]:
    """Run ``job`` in its pool; the future's result is a follow result or a max feed."""
    return _pool(job.kind).submit(run, job)


def _stop_file(folder: str, gen: int) -> Path:
    return Path(folder) / f".stop-{gen}"


def _progress_file(folder: str, gen: int) -> Path:
    return Path(folder) / f".progress-{gen}"


def cancel(folder: str, gen: int) -> None:
    """Tell the jobs of ``gen`` to stop (newer inputs were given)."""
    try:
        _stop_file(folder, gen).touch()
        _progress_file(folder, gen).unlink(missing_ok=True)
    except OSError:  # the folder is gone: the visitor left
        pass


def progress_of(folder: str, gen: int) -> float | None:
    """The share of a verdict's samples done, or None before its first stretch."""
    try:
        return float(_progress_file(folder, gen).read_text())
    except (OSError, ValueError):
        return None


def run(job: Job) -> Any:
    """A worker's part: the verdict or the max feed, errors as the page shows them."""
    session = Session(name=Path(job.program).name, data=b"", params_json=job.params_json,
                      clamps=_CLAMPS, folder=_Borrowed(job.folder))  # type: ignore[arg-type]  # fmt: skip
    session._written = Path(job.program)
    stop = _stop_file(job.folder, job.gen)

    def stopped() -> bool:
        return stop.exists()

    def progress(done: int, total: int) -> None:
        share = _progress_file(job.folder, job.gen)
        tmp = share.with_suffix(".tmp")
        try:
            tmp.write_text(f"{done / total if total else 0.0:.4f}")
            os.replace(tmp, share)
        except OSError:
            pass

    if len(_CLAMPS) > 32:
        _CLAMPS.clear()
    try:
        if job.kind == "verdict":
            return session.follow(job.inputs, progress=progress, cancel=stopped)
        if job.kind == "probability":
            return session.probability(job.inputs, cancel=stopped)
        return session.max_feed(job.inputs, cancel=stopped)
    except Cancelled:
        raise
    except (MagclampError, ValueError) as exc:
        # the message the page shows, with the folder's name left out as it is there
        raise InputError(session.message(exc).removeprefix("error: ")) from None
    finally:
        _progress_file(job.folder, job.gen).unlink(missing_ok=True)
