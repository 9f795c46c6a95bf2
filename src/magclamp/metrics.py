"""Goodness of fit between a measured and a simulated signal."""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from ._validation import check_signal
from .errors import InputError

__all__ = ["nrmse", "r_squared"]


def _pair(measured: ArrayLike, simulated: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    m = check_signal("measured", measured)
    s = check_signal("simulated", simulated)
    if m.size != s.size:
        raise InputError(
            f"`measured` and `simulated` must have the same length; got {m.size} and {s.size}."
        )
    return m, s


def r_squared(measured: ArrayLike, simulated: ArrayLike) -> float:
    """Coefficient of determination ``1 - SS_res / SS_tot``, as the paper uses it.

    Parameters
    ----------
    measured, simulated : array_like
        Equally long signals (e.g. slave displacement in m).

    Returns
    -------
    float
        1 for a perfect fit; 0 for a fit no better than the measured mean; negative for
        worse. The paper reports 0.89 (5.04 mm gap) and 0.834 (7.55 mm).

    Examples
    --------
    >>> r_squared([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 2.0, 3.0])
    1.0
    >>> r_squared([0.0, 1.0, 2.0, 3.0], [1.5, 1.5, 1.5, 1.5])
    0.0
    """
    m, s = _pair(measured, simulated)
    ss_tot = float(np.sum((m - m.mean()) ** 2))
    if ss_tot == 0.0:
        raise InputError("`measured` is constant: R^2 is undefined.")
    return 1.0 - float(np.sum((m - s) ** 2)) / ss_tot


def nrmse(
    measured: ArrayLike,
    simulated: ArrayLike,
    *,
    normalization: Literal["range", "std", "rms"] = "range",
) -> float:
    """Root-mean-square error normalised by the measured signal.

    Parameters
    ----------
    measured, simulated : array_like
        Equally long signals.
    normalization : {"range", "std", "rms"}
        Divide the RMSE by the measured peak-to-peak range (default), standard
        deviation, or RMS value.

    Returns
    -------
    float

    Examples
    --------
    >>> nrmse([0.0, 2.0, 0.0, 2.0], [0.0, 1.0, 0.0, 1.0])
    0.3535...
    """
    m, s = _pair(measured, simulated)
    rmse = float(np.sqrt(np.mean((m - s) ** 2)))
    if normalization == "range":
        d = float(np.ptp(m))
    elif normalization == "std":
        d = float(np.std(m))
    elif normalization == "rms":
        d = float(np.sqrt(np.mean(m**2)))
    else:
        raise InputError(
            f"`normalization` must be 'range', 'std' or 'rms'; got {normalization!r}."
        )
    if d == 0.0:
        raise InputError(f"`measured` has zero {normalization}: NRMSE is undefined.")
    return rmse / d
