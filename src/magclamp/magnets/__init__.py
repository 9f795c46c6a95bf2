"""Magnetics of the clamp: cylinder-pair integrals, layouts, forces and calibration.

``magclamp.magnets.CylinderMagnet``, ``MagnetLayout`` and ``magnet_forces`` are the names
users script against; the pure pair integrals live in :mod:`magclamp.magnets._pair`, and
:func:`pair_profiles` (one pair's force table along many axis distances) is the public
table the planar wrench builds on.
"""

from __future__ import annotations

from ._pair import pair_profiles
from .calibration import (
    GapParameters,
    MagnetCalibration,
    calibrate_magnets,
    gap_parameters,
    paper_gap_parameters,
)
from .forces import MagnetForces, magnet_forces
from .layout import GRADES, MU0, CylinderMagnet, MagnetLayout

__all__ = [
    "GRADES",
    "MU0",
    "CylinderMagnet",
    "GapParameters",
    "MagnetCalibration",
    "MagnetForces",
    "MagnetLayout",
    "calibrate_magnets",
    "gap_parameters",
    "magnet_forces",
    "pair_profiles",
    "paper_gap_parameters",
]
