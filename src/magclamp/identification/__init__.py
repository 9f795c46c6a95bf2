"""Identification from impact-hammer recordings: signals, decay estimators, the pipeline.

:func:`identify` finds the hits of a recording, integrates the acceleration and fits each
decay with the chosen estimator (:mod:`magclamp.identification.estimators`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .decay import DecayCurves, decay_curves
    from .estimators import METHODS, Estimate
    from .pipeline import identify
    from .result import IdentificationResult
    from .signals import (
        Impact,
        Integration,
        displacement_filter,
        find_impacts,
        integrate,
        noise_sd,
    )
    from .static import static_stiffness

__getattr__, __dir__ = attach(
    __name__,
    {
        "DecayCurves": ".decay",
        "decay_curves": ".decay",
        "METHODS": ".estimators",
        "Estimate": ".estimators",
        "IdentificationResult": ".result",
        "identify": ".pipeline",
        "static_stiffness": ".static",
        "Impact": ".signals",
        "Integration": ".signals",
        "displacement_filter": ".signals",
        "find_impacts": ".signals",
        "integrate": ".signals",
        "noise_sd": ".signals",
    },
)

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
    "noise_sd",
    "static_stiffness",
]
