"""Time grids: the check of a sampled input and the grid of a generated one.

Every simulator, generator and toolpath timing samples on these; the ground floor holds
them so that no floor leans on the 1-D slave for a time vector.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validation import check_scalar, real_samples
from .errors import InputError

__all__ = ["MAX_SAMPLES", "check_time", "sample_grid"]


def check_time(
    t: ArrayLike, r1: ArrayLike, *, name: str = "r1", copy: bool = True
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """Check a time vector and a signal sampled on it.

    Parameters
    ----------
    t, r1 : array_like
    name : str
        The signal's name in messages.
    copy : bool
        Return copies; with ``False``, float64 inputs come back as read-only views of
        themselves (no copy of the samples: a result holding them shares their memory).

    Returns
    -------
    t, r1 : ndarray
        Float64; ``t`` strictly increasing and as long as ``r1``, both finite.
    dt : float
        The step of a uniform grid, or 0.0 when the grid is not uniform. A grid counts
        as uniform when no step differs from ``(t[-1] - t[0]) / (n - 1)`` by more than
        the rounding of the times themselves (64 ulp of the largest time), as for
        ``numpy.arange(n) / fs``.
    """
    t, r1 = real_samples("t", t), real_samples(name, r1)
    if copy:
        ta = np.array(t, dtype=np.float64)
        ra = np.array(r1, dtype=np.float64)
    else:
        ta = np.asarray(t, dtype=np.float64).view()
        ra = np.asarray(r1, dtype=np.float64).view()
        ta.flags.writeable = False
        ra.flags.writeable = False
    for nm, a in (("t", ta), (name, ra)):
        if a.ndim != 1:
            raise InputError(f"`{nm}` must be one-dimensional; got shape {a.shape}.")
        if a.size < 2:
            raise InputError(f"`{nm}` needs at least 2 samples; got {a.size}.")
    if ta.size != ra.size:
        raise InputError(
            f"`t` and `{name}` must have the same length; got {ta.size} and {ra.size}."
        )
    from ._grid_kernels import scan_grid  # numba, loaded by the first check, not on import

    bad_t, bad_u, bad_inc, dev = scan_grid(ta, ra)
    if bad_t >= 0:
        raise InputError(f"`t` must be finite; sample {bad_t} is {ta[bad_t]!r}.")
    if bad_u >= 0:
        raise InputError(f"`{name}` must be finite; sample {bad_u} is {ra[bad_u]!r}.")
    if bad_inc >= 0:
        i = bad_inc
        raise InputError(
            f"`t` must be strictly increasing; t[{i}] = {ta[i]!r} s follows "
            f"t[{i - 1}] = {ta[i - 1]!r} s."
        )
    slack = 64.0 * np.spacing(max(abs(ta[0]), abs(ta[-1])))
    dt = float((ta[-1] - ta[0]) / (ta.size - 1)) if dev <= slack else 0.0
    return ta, ra, dt


#: Samples a generated motion may have (a 60 s run at 10 kHz is 600 001).
MAX_SAMPLES = 50_000_000


def sample_grid(duration: float, fs: float) -> NDArray[np.float64]:
    """Sample times ``0, 1/fs, ...`` over ``duration`` s; refused past :data:`MAX_SAMPLES`.

    Parameters
    ----------
    duration : float
        Length in s, > 0.
    fs : float
        Sample rate in Hz, > 0.
    """
    d = check_scalar("duration", duration, "s", gt=0.0)
    f = check_scalar("fs", fs, "Hz", gt=0.0)
    n = round(d * f) + 1
    if n < 2:
        raise InputError(f"`duration` x `fs` gives {n} sample; need at least 2.")
    if n > MAX_SAMPLES:
        raise InputError(
            f"`duration` x `fs` gives {n:.3g} samples, more than {MAX_SAMPLES:.3g}; "
            "shorten the run or lower the sample rate."
        )
    return np.arange(n) / f
