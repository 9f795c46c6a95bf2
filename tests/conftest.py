"""Shared fixtures: the paper's clamp in the form the physics notes use for references."""

from __future__ import annotations

import pytest

from magclamp import ClampParameters


@pytest.fixture
def clamp() -> ClampParameters:
    """Reference clamp of shared/notes/physics.md section 2 (5 mm gap, Table 1 and 2)."""
    return ClampParameters(mass=0.67, stiffness=14967.0, damping=0.9, friction_force=11.3)


@pytest.fixture(scope="session")
def demo_folder(tmp_path_factory):
    """``magclamp demo`` run once per test run (30 s), shared by the workers of pytest-xdist.

    Returns the folder and the command's exit status. The workers of one run share the
    parent of their base temp folders; a lock lets the first build it and the others wait.
    """
    import fcntl
    import os

    base = tmp_path_factory.getbasetemp()
    root = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    out, status = root / "shared-demo", root / "shared-demo.status"
    with open(root / "shared-demo.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not status.exists():
            from magclamp.cli import main

            status.write_text(str(main(["demo", "--out", str(out), "--quiet"])))
    return out, int(status.read_text())
