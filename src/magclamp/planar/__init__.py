"""The slave in the plane: translation, rotation about the cutter axis, true stick.

The paper's future work: the complete in-plane motion of the slave (x, y, theta) under a
master moving along a pocket path, with dry friction by the limit surface of the pad
(exact for a uniform disc and an annulus) and exact stick (Moreau-Jean projection).
"""

from __future__ import annotations

from .parameters import CONTACTS, PlanarParameters
from .simulation import PlanarEvents, PlanarResult, simulate_planar

__all__ = ["CONTACTS", "PlanarEvents", "PlanarParameters", "PlanarResult", "simulate_planar"]
