"""One input checker with one message pattern.

Messages read like "`stiffness` must be > 0 N/m; got -3.0." so that the command line
can print them verbatim as a one-line error.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InputError, ParameterError


def _fmt(value: float) -> str:
    return repr(float(value))


def check_scalar(
    name: str,
    value: float,
    unit: str,
    *,
    gt: float | None = None,
    ge: float | None = None,
    le: float | None = None,
) -> float:
    """Return ``value`` as a finite float, or raise :class:`ParameterError`.

    Parameters
    ----------
    name : str
        Parameter name used in the message.
    value : float
        The value to check.
    unit : str
        SI unit shown in the message ("" for dimensionless).
    gt, ge, le : float, optional
        Strict lower bound, inclusive lower bound, inclusive upper bound.
    """
    u = f" {unit}" if unit else ""
    try:
        x = float(value)
    except (TypeError, ValueError):
        msg = f"`{name}` must be a number in {unit or '1'}; got {value!r}."
        raise ParameterError(msg) from None
    if not math.isfinite(x):
        raise ParameterError(f"`{name}` must be finite; got {_fmt(x)}{u}.")
    if gt is not None and not x > gt:
        raise ParameterError(f"`{name}` must be > {gt:g}{u}; got {_fmt(x)}.")
    if ge is not None and not x >= ge:
        raise ParameterError(f"`{name}` must be >= {ge:g}{u}; got {_fmt(x)}.")
    if le is not None and not x <= le:
        raise ParameterError(f"`{name}` must be <= {le:g}{u}; got {_fmt(x)}.")
    return x


def check_signal(name: str, values: ArrayLike, *, min_length: int = 2) -> NDArray[np.float64]:
    """Return a finite 1-D float64 copy of ``values`` or raise :class:`InputError`."""
    a = np.array(values, dtype=np.float64)
    if a.ndim != 1:
        raise InputError(f"`{name}` must be one-dimensional; got shape {a.shape}.")
    if a.size < min_length:
        raise InputError(f"`{name}` needs at least {min_length} samples; got {a.size}.")
    bad = ~np.isfinite(a)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"`{name}` must be finite; sample {i} is {a[i]!r}.")
    return a


def check_time(
    t: ArrayLike, r1: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """Check a time vector and a signal sampled on it.

    Returns
    -------
    t, r1 : ndarray
        Float64 copies; ``t`` strictly increasing and as long as ``r1``, both finite.
    dt : float
        The step of a uniform grid, or 0.0 when the grid is not uniform. A grid counts
        as uniform when no step differs from ``(t[-1] - t[0]) / (n - 1)`` by more than
        the rounding of the times themselves (64 ulp of the largest time), as for
        ``numpy.arange(n) / fs``.
    """
    from ._kernels import scan_grid

    ta = np.array(t, dtype=np.float64)
    ra = np.array(r1, dtype=np.float64)
    for name, a in (("t", ta), ("r1", ra)):
        if a.ndim != 1:
            raise InputError(f"`{name}` must be one-dimensional; got shape {a.shape}.")
        if a.size < 2:
            raise InputError(f"`{name}` needs at least 2 samples; got {a.size}.")
    if ta.size != ra.size:
        raise InputError(f"`t` and `r1` must have the same length; got {ta.size} and {ra.size}.")
    bad_t, bad_u, bad_inc, dev = scan_grid(ta, ra)
    if bad_t >= 0:
        raise InputError(f"`t` must be finite; sample {bad_t} is {ta[bad_t]!r}.")
    if bad_u >= 0:
        raise InputError(f"`r1` must be finite; sample {bad_u} is {ra[bad_u]!r}.")
    if bad_inc >= 0:
        i = bad_inc
        raise InputError(
            f"`t` must be strictly increasing; t[{i}] = {ta[i]!r} s follows "
            f"t[{i - 1}] = {ta[i - 1]!r} s."
        )
    slack = 64.0 * np.spacing(max(abs(ta[0]), abs(ta[-1])))
    dt = float((ta[-1] - ta[0]) / (ta.size - 1)) if dev <= slack else 0.0
    return ta, ra, dt
