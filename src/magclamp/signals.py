"""Signal tools shared by simulation, identification and validation."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import optimize

from .errors import InputError

__all__ = ["DominantComponent", "dominant_component"]


@dataclass(frozen=True)
class DominantComponent:
    """The strongest sinusoid in a signal.

    Attributes
    ----------
    amplitude : float
        Amplitude in the signal's unit (m for a displacement).
    frequency : float
        Frequency in Hz.
    offset : float
        Mean level removed before the fit.
    """

    amplitude: float
    frequency: float
    offset: float


def dominant_component(t: NDArray[np.float64], x: NDArray[np.float64]) -> DominantComponent:
    """Estimate amplitude and frequency of the dominant sinusoid of ``x(t)``.

    The frequency is first the peak of a Hann-windowed, 8x zero-padded spectrum
    (parabolic interpolation), then refined within one bin by a least-squares fit of
    ``a cos + b sin + offset`` over the frequency as well; the amplitude is
    ``hypot(a, b)``. This is how the equivalent-damping model takes ``Y`` and ``omega``
    from a general master motion.

    Parameters
    ----------
    t : ndarray
        Sample times in s, strictly increasing (resampled to uniform if needed).
    x : ndarray
        Signal samples.

    Returns
    -------
    DominantComponent

    Examples
    --------
    >>> t = np.arange(4000) / 1000.0
    >>> c = dominant_component(t, 0.003 * np.sin(2 * np.pi * 2.5 * t) + 0.01)
    >>> round(c.amplitude, 6), round(c.frequency, 4)
    (0.003, 2.5)
    """
    n = t.size
    if n < 8:
        raise InputError(f"need at least 8 samples to find a dominant component; got {n}.")
    dt = (t[-1] - t[0]) / (n - 1)
    tu = t[0] + dt * np.arange(n)
    xu = x if np.allclose(np.diff(t), dt, rtol=1e-9, atol=0) else np.interp(tu, t, x)
    xc = xu - xu.mean()
    if not np.any(xc):
        return DominantComponent(0.0, 0.0, float(xu.mean()))
    w = np.hanning(n)
    nfft = 8 * (1 << max(0, math.ceil(math.log2(n))))
    spec = np.abs(np.fft.rfft(xc * w, nfft))
    spec[0] = 0.0
    i = int(np.argmax(spec))
    delta = 0.0
    if 0 < i < spec.size - 1:
        a, b, c = spec[i - 1], spec[i], spec[i + 1]
        den = a - 2.0 * b + c
        delta = 0.5 * (a - c) / den if den != 0.0 else 0.0
    f_peak = (i + delta) / (nfft * dt)
    tt = tu - tu[0]

    def fit(f: float) -> tuple[np.ndarray, float]:
        om = 2.0 * math.pi * f
        basis = np.column_stack([np.cos(om * tt), np.sin(om * tt), np.ones(n)])
        coef, res, *_ = np.linalg.lstsq(basis, xu, rcond=None)
        resid = float(res[0]) if res.size else float(np.sum((basis @ coef - xu) ** 2))
        return coef, resid

    # refine within one spectral bin: least-squares sine fit over the frequency too
    df = 1.0 / (n * dt)
    opt = optimize.minimize_scalar(lambda f: fit(f)[1], bounds=(max(f_peak - df, 0.25 * df),
                                   f_peak + df), method="bounded",
                                   options={"xatol": 1e-10 * f_peak})
    f = float(opt.x)
    coef, _ = fit(f)
    return DominantComponent(float(math.hypot(coef[0], coef[1])), f, float(coef[2]))
