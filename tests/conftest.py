"""Shared fixtures: the paper's clamp in the form the physics notes use for references."""

from __future__ import annotations

import pytest

from magclamp import ClampParameters


@pytest.fixture
def clamp() -> ClampParameters:
    """Reference clamp of shared/notes/physics.md section 2 (5 mm gap, Table 1 and 2)."""
    return ClampParameters(mass=0.67, stiffness=14967.0, damping=0.9, friction_force=11.3)
