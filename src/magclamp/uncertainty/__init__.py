"""The probability of following: distributions in, a calibrated probability out.

:func:`read_uncertainty` reads what is uncertain (an identification's estimates with
their joint covariance, or a TOML of distributions named by ``follow``'s options);
:func:`probability_of_following` samples it, one whole-program ``follow`` per sample on
any engine, and returns a :class:`FollowingProbability`: the probability, its interval
from the sampling error, the max error's quantiles and which input moves it most.
"""

from __future__ import annotations

from .clamps import IdentifiedClamp
from .probability import (
    FollowingProbability,
    jeffreys,
    predictive_quantiles,
    probability_of_following,
)
from .spec import Distribution, Uncertainty, read_uncertainty

__all__ = [
    "Distribution",
    "FollowingProbability",
    "IdentifiedClamp",
    "Uncertainty",
    "jeffreys",
    "predictive_quantiles",
    "probability_of_following",
    "read_uncertainty",
]
