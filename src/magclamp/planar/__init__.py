"""The slave in the plane: translation, rotation about the cutter axis, true stick.

The paper's future work: the complete in-plane motion of the slave (x, y, theta) under a
master moving along a pocket path, with dry friction by the limit surface of the pad
(exact for a uniform disc, an annulus and point pads) and exact stick (Moreau-Jean
projection); the magnets' wrench linear, summed over the pairs at their actual offsets, or
their force curve scaled to measured stiffnesses (:class:`~.wrench.ScaledWrench`).
"""

from __future__ import annotations

from .contact import friction_wrench, sliding_twist
from .parameters import CONTACTS, PlanarParameters
from .simulation import (
    PlanarBatchResult,
    PlanarEvents,
    PlanarResult,
    simulate_planar,
    simulate_planar_batch,
)
from .wrench import MagnetWrench

__all__ = [
    "CONTACTS",
    "MagnetWrench",
    "PlanarBatchResult",
    "PlanarEvents",
    "PlanarParameters",
    "PlanarResult",
    "friction_wrench",
    "simulate_planar",
    "simulate_planar_batch",
    "sliding_twist",
]
