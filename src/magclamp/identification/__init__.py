"""Identification from impact-hammer recordings: signals, decay estimators, the pipeline.

:func:`identify` finds the hits of a recording, integrates the acceleration and fits each
decay with the chosen estimator (:mod:`magclamp.identification.estimators`).
"""

from __future__ import annotations

from .decay import DecayCurves, decay_curves
from .estimators import METHODS, Estimate
from .pipeline import IdentificationResult, identify, static_stiffness
from .signals import Impact, Integration, displacement_filter, find_impacts, integrate

__all__ = [
    "METHODS",
    "DecayCurves",
    "Estimate",
    "IdentificationResult",
    "Impact",
    "Integration",
    "decay_curves",
    "displacement_filter",
    "find_impacts",
    "identify",
    "integrate",
    "static_stiffness",
]
