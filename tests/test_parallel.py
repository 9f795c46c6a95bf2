"""When local worker processes may be forked (magclamp.parallel)."""

from __future__ import annotations

import threading

import pytest

from magclamp.parallel import cpu_count, progress_bar, start_method

pytestmark = pytest.mark.serial  # forks and spawns: in the main pytest process


def test_a_second_thread_means_spawn_not_fork():
    # a fork copies only the calling thread: whatever lock another holds stays locked
    stop = threading.Event()
    t = threading.Thread(target=stop.wait)
    t.start()
    try:
        assert start_method() == "spawn"
    finally:
        stop.set()
        t.join()


def test_our_progress_bar_starts_no_thread():
    import io

    before = threading.active_count()
    with progress_bar(total=2, disable=False, file=io.StringIO()) as bar:
        bar.update(2)
        assert threading.active_count() == before


def test_cpu_count_is_the_cores_this_process_may_use():
    import os

    assert 1 <= cpu_count() <= (os.cpu_count() or 1)
