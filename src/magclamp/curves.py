"""Smooth curves through measurements versus gap, with parameter uncertainty."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize

from .errors import InputError

__all__ = ["CurveFit", "fit_exponential", "fit_offset_exponential"]


@dataclass(frozen=True)
class CurveFit:
    """A least-squares curve ``y(g)`` with parameter covariance.

    Attributes
    ----------
    model : str
        ``"A exp(-g/L)"`` or ``"A + B exp(-g/L)"``.
    params : ndarray
        Fitted parameters in SI, in the order of ``model``.
    covariance : ndarray
        Their covariance matrix.
    names : tuple of str
    """

    model: str
    params: NDArray[np.float64]
    covariance: NDArray[np.float64]
    names: tuple[str, ...]

    @property
    def stderr(self) -> NDArray[np.float64]:
        """One-sigma uncertainty of each parameter."""
        return np.sqrt(np.diag(self.covariance))

    def _f(self, g: NDArray[np.float64], p: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.model == "A exp(-g/L)":
            return p[0] * np.exp(-g / p[1])
        return p[0] + p[1] * np.exp(-g / p[2])

    def __call__(self, gap: ArrayLike) -> NDArray[np.float64]:
        """Evaluate the curve at gaps in m."""
        return self._f(np.asarray(gap, dtype=float), self.params)

    def uncertainty(self, gap: ArrayLike) -> NDArray[np.float64]:
        """One-sigma uncertainty of the curve at ``gap`` (delta method)."""
        g = np.asarray(gap, dtype=float)
        jac = np.empty((*g.shape, self.params.size))
        for i in range(self.params.size):
            dp = np.zeros_like(self.params)
            dp[i] = 1e-7 * max(abs(self.params[i]), 1e-12)
            jac[..., i] = (self._f(g, self.params + dp) - self._f(g, self.params - dp)) / (
                2 * dp[i]
            )
        return np.sqrt(np.einsum("...i,ij,...j->...", jac, self.covariance, jac))


def _samples(g: ArrayLike, y: ArrayLike, n: int, model: str) -> tuple[np.ndarray, np.ndarray]:
    ga = np.asarray(g, dtype=float)
    ya = np.asarray(y, dtype=float)
    if ga.ndim != 1 or ga.shape != ya.shape or ga.size < n + 1:
        raise InputError(
            f"fitting {model} needs at least {n + 1} equally long gap and "
            f"value samples; got {ga.size} and {ya.size}."
        )
    if not (np.isfinite(ga).all() and np.isfinite(ya).all()):
        raise InputError(f"fitting {model}: gaps and values must be finite.")
    return ga, ya


def fit_exponential(gaps: ArrayLike, values: ArrayLike) -> CurveFit:
    """Fit ``y = A exp(-g/L)`` (e.g. the axial force of Table 2).

    Parameters
    ----------
    gaps : array_like
        Gaps in m.
    values : array_like
        Measured values (N for a force).

    Returns
    -------
    CurveFit
        Parameters ``A`` (unit of the values) and ``L`` (m).

    Notes
    -----
    Least squares on ``ln y`` (equal weight to equal relative errors), so the fit is a
    straight line; the covariance is that of the line, carried to ``(A, L)``.

    Examples
    --------
    >>> fit = fit_exponential([5.04e-3, 7.55e-3, 8.72e-3, 9.2e-3], [66.64, 50.96, 41.16, 38.24])
    >>> round(float(fit.params[0]), 1), round(float(fit.params[1]) * 1e3, 2)
    (132.6, 7.52)
    """
    g, y = _samples(gaps, values, 2, "A exp(-g/L)")
    if (y <= 0).all():
        y, sign = -y, -1.0
    elif (y > 0).all():
        sign = 1.0
    else:
        raise InputError("fitting A exp(-g/L): the values must all have one sign.")
    (slope, icpt), cov = np.polyfit(g, np.log(y), 1, cov="unscaled" if g.size == 2 else True)
    a, ln = sign * math.exp(icpt), -1.0 / slope
    jac = np.array([[0.0, a], [1.0 / slope**2, 0.0]])  # d(A, L) / d(slope, icpt)
    return CurveFit("A exp(-g/L)", np.array([a, ln]), jac @ cov @ jac.T, ("A", "L"))


def fit_offset_exponential(gaps: ArrayLike, values: ArrayLike) -> CurveFit:
    """Fit ``y = A + B exp(-g/L)`` (e.g. the stiffness of Table 1, which flattens).

    Parameters
    ----------
    gaps : array_like
        Gaps in m.
    values : array_like
        Measured values (N/m for a stiffness).

    Returns
    -------
    CurveFit
        Parameters ``A``, ``B`` (unit of the values) and ``L`` (m).
    """
    g, y = _samples(gaps, values, 3, "A + B exp(-g/L)")
    popt, pcov = optimize.curve_fit(
        lambda g, a, b, ln: a + b * np.exp(-g / ln),
        g,
        y,
        p0=[float(y.min()) * 0.8, float(y.max()) * 10, float(np.ptp(g)) / 3],
        maxfev=20000,
    )
    return CurveFit("A + B exp(-g/L)", np.asarray(popt), np.asarray(pcov), ("A", "B", "L"))
