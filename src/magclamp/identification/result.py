"""An identification's result: each hit's analysis and the clamp combined from them.

Kept apart from the pipeline (:mod:`.pipeline`) that makes it and from the decay curves
(:mod:`.decay`) that draw it, so that each imports this module and neither the other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..results import Result
from . import estimators
from .estimators import Estimate
from .signals import Impact, Integration

__all__ = [
    "QUANTITIES",
    "HitResult",
    "IdentificationResult",
    "combine_covariances",
    "combine_estimates",
    "covariance_by_name",
]

#: The quantities an identification estimates, each with its interval where it has one.
QUANTITIES = ("omega_n", "omega_d", "zeta", "stiffness", "damping", "friction_force")


@dataclass(frozen=True)
class HitResult:
    """The analysis of one hit: its impact, the chosen estimate, and any others."""

    impact: Impact
    estimate: Estimate
    others: dict[str, Estimate | str] = field(default_factory=dict)
    t: NDArray[np.float64] = field(default_factory=lambda: np.empty(0), repr=False)
    acceleration: NDArray[np.float64] = field(default_factory=lambda: np.empty(0), repr=False)
    start: int = 0


@dataclass(frozen=True)
class IdentificationResult(Result):
    """Identified parameters of the slave from one recording.

    Attributes
    ----------
    omega_n, omega_d, zeta, stiffness, damping, friction_force : float
        SI; combined over the hits (inverse-variance weighted where intervals exist).
    decay : {"viscous", "coulomb", "mixed"}
    method : str
        The estimator behind the headline numbers.
    reason : str
        Why that estimator.
    intervals : dict of str to (float, float)
        95 % confidence intervals.
    hits : list of HitResult
    warnings : list of str
    mass : float
    integration : Integration
    source : str
    covariance : ndarray or None
        Joint covariance of stiffness, damping and friction force (SI, rows in the order of
        :data:`~magclamp.identification.estimators.COVARIANCE_KEYS`), the hits' fits
        combined by their information (the inverse covariances summed); None where a hit's
        method gives none. ``as_dict()["covariance"]`` is it by name
        (``["stiffness"]["damping"]``).
    """

    omega_n: float
    omega_d: float
    zeta: float
    stiffness: float
    damping: float
    friction_force: float
    decay: str
    method: str
    reason: str
    intervals: dict[str, tuple[float, float]]
    hits: list[HitResult]
    warnings: list[str]
    mass: float
    integration: Integration | None
    source: str = ""
    covariance: NDArray[np.float64] | None = field(default=None, repr=False, compare=False)

    @property
    def r_squared(self) -> float:
        """R^2 of the decay fit of the first hit: how much of the measured decay it explains."""
        from .decay import decay_curves

        return decay_curves(self).r_squared

    def _columns(self) -> dict[str, Any]:
        """One row per hit: its time and estimate."""
        keys = ("omega_n", "omega_d", "zeta", "stiffness", "damping", "friction_force")
        cols: dict[str, Any] = {"time": [h.impact.time for h in self.hits]}
        for k in keys:
            cols[k] = [getattr(h.estimate, k) for h in self.hits]
        cols["decay"] = [h.estimate.decay for h in self.hits]
        cols["double_hit"] = [h.impact.double for h in self.hits]
        return cols

    def _draw(self, ax: Any) -> None:
        from .plotting import draw_identification

        draw_identification(self, ax)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready dict in SI (``magclamp identify --json``)."""

        def est(e: Estimate) -> dict[str, Any]:
            d: dict[str, Any] = {k: getattr(e, k) for k in QUANTITIES}
            d.update(
                method=e.method,
                decay=e.decay,
                confidence_intervals={k: list(v) for k, v in e.intervals.items()},
            )
            return d

        hits = []
        for h in self.hits:
            d = est(h.estimate)
            d.update(
                time=h.impact.time,
                peak_force=h.impact.peak_force,
                pulse_width=h.impact.width,
                double_hit=h.impact.double,
                overload=h.impact.overload,
            )
            if h.others:
                d["methods"] = {
                    k: (est(v) if isinstance(v, Estimate) else {"error": v})
                    for k, v in h.others.items()
                }
            hits.append(d)
        out: dict[str, Any] = {k: getattr(self, k) for k in QUANTITIES}
        out.update(
            decay=self.decay,
            method=self.method,
            reason=self.reason,
            r_squared=self.r_squared,
            confidence_intervals={k: list(v) for k, v in self.intervals.items()},
            hits=hits,
            warnings=list(self.warnings),
            mass=self.mass,
            integration=(
                self.integration.as_dict()
                if self.integration
                else {"method": "highpass", "cutoff": "decay frequency / 5", "order": 2}
            ),
            source=self.source,
            covariance=covariance_by_name(self.covariance),
        )
        return out


def covariance_by_name(cov: NDArray[np.float64] | None) -> dict[str, dict[str, float]] | None:
    """A 3 x 3 covariance of :data:`~.estimators.COVARIANCE_KEYS` as a dict of dicts."""
    if cov is None:
        return None
    keys = estimators.COVARIANCE_KEYS
    return {a: {b: float(cov[i, j]) for j, b in enumerate(keys)} for i, a in enumerate(keys)}


def combine_covariances(ests: list[Estimate]) -> NDArray[np.float64] | None:
    """The hits' joint covariances combined by information, or None if one has none.

    A quantity no hit estimates (a zero row in each) keeps a zero row.
    """
    covs = [e.covariance for e in ests]
    if not covs or any(c is None or not np.all(np.isfinite(c)) for c in covs):
        return None
    if len(covs) == 1:
        return np.array(covs[0])
    info = np.zeros((3, 3))
    for c in covs:
        info += np.linalg.pinv(np.asarray(c), hermitian=True)
    return np.asarray(np.linalg.pinv(info, hermitian=True))


def combine_estimates(
    ests: list[Estimate],
) -> tuple[dict[str, float], dict[str, tuple[float, float]]]:
    """The hits' estimates combined: inverse-variance weighted where each has an interval.

    Parameters
    ----------
    ests : list of Estimate
        One per hit.

    Returns
    -------
    dict, dict
        Each quantity's value, and its 95 % interval where every hit gave one.
    """
    vals: dict[str, float] = {}
    ivs: dict[str, tuple[float, float]] = {}
    for q in QUANTITIES:
        x = np.array([getattr(e, q) for e in ests])
        if all(q in e.intervals for e in ests):
            sd = np.array(
                [(e.intervals[q][1] - e.intervals[q][0]) / (2 * estimators.Z95) for e in ests]
            )
            if np.all(sd > 0):
                w = 1 / sd**2
                m = float(np.sum(w * x) / np.sum(w))
                s = float(1 / math.sqrt(np.sum(w)))
                vals[q] = m
                ivs[q] = (m - estimators.Z95 * s, m + estimators.Z95 * s)
                continue
        vals[q] = float(np.mean(x))
    return vals, ivs
