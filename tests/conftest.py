"""Shared fixtures: the paper's clamp in the form the physics notes use for references."""

from __future__ import annotations

import pytest

from magclamp import ClampParameters


@pytest.fixture
def clamp() -> ClampParameters:
    """Reference clamp of shared/notes/physics.md section 2 (5 mm gap, Table 1 and 2)."""
    return ClampParameters(mass=0.67, stiffness=14967.0, damping=0.9, friction_force=11.3)


def _once_per_run(tmp_path_factory, name, make):
    """``make()`` once per test run, the workers of pytest-xdist sharing its answer.

    The workers of one run share the parent of their base temp folders; a lock lets the
    first make ``name`` and the others wait for it. ``make`` writes what it makes into the
    folder it is given and returns a JSON-ready or picklable value, stored beside it.
    """
    import fcntl
    import os
    import pickle

    base = tmp_path_factory.getbasetemp()
    root = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    folder, done = root / f"shared-{name}", root / f"shared-{name}.pickle"
    with open(root / f"shared-{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            value = make(folder)
            part = done.with_suffix(".part")
            part.write_bytes(pickle.dumps(value))
            part.replace(done)
    return folder, pickle.loads(done.read_bytes())


@pytest.fixture(scope="session")
def once_per_run(tmp_path_factory):
    """``once_per_run(name, make)``: :func:`_once_per_run` for the fixtures of a module."""
    return lambda name, make: _once_per_run(tmp_path_factory, name, make)[1]


@pytest.fixture(scope="session")
def demo_folder(tmp_path_factory):
    """``magclamp demo`` run once per test run (30 s), shared by the workers of pytest-xdist.

    Returns the folder and the command's exit status.
    """

    def build(out):
        from magclamp.cli import main

        return main(["demo", "--out", str(out), "--quiet"])

    return _once_per_run(tmp_path_factory, "demo", build)
