"""Sampled-signal helpers that every floor uses: rates, peaks, spectra, FFT filters.

Pure functions on arrays; one parabolic peak interpolation and one FFT high-pass serve
the simulator, the identification, the validation and the steady-state shooting.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InputError

__all__ = [
    "DominantComponent",
    "dominant_component",
    "fft_highpass",
    "parabolic_peak",
    "sample_rate",
]


def sample_rate(t: NDArray[np.float64]) -> float:
    """Mean sample rate of a time vector, Hz."""
    return float((t.size - 1) / (t[-1] - t[0]))


def parabolic_peak(
    a: ArrayLike, b: ArrayLike, c: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Vertex of the parabola through three equally spaced samples around a maximum.

    Parameters
    ----------
    a, b, c : array_like
        Samples before, at and after the largest one (``b >= a, c``).

    Returns
    -------
    delta, value : ndarray
        Offset of the vertex from ``b`` in samples (within +-0.5) and its height; where
        the three are collinear (no curvature) ``delta = 0`` and ``value = b``.

    Examples
    --------
    >>> d, v = parabolic_peak(3.0, 4.0, 1.0)  # y = 4 - x - 2 x^2 through the three
    >>> round(float(d), 6), round(float(v), 6)
    (-0.25, 4.125)
    """
    a, b, c = (np.asarray(x, dtype=float) for x in (a, b, c))
    den = a - 2.0 * b + c
    curved = den < 0.0
    delta = np.where(curved, 0.5 * (a - c) / np.where(curved, den, -1.0), 0.0)
    return delta, b - 0.25 * (a - c) * delta


def fft_highpass(
    x: NDArray[np.float64], fs: float, cutoff: float, *, integrations: tuple[int, ...] = (0,)
) -> tuple[NDArray[np.float64], ...]:
    """Ideal (brick-wall) high-pass of ``x`` by FFT, optionally integrated in frequency.

    Parameters
    ----------
    x : ndarray
        Uniformly sampled signal; its mean is removed first.
    fs : float
        Sample rate in Hz.
    cutoff : float
        Components below ``cutoff`` Hz are removed.
    integrations : tuple of int
        For each entry ``p``, one output: the high-passed signal integrated ``p`` times
        (divided by ``(i omega)^p``); ``0`` is the plain high-pass.

    Returns
    -------
    tuple of ndarray
        One array per entry of ``integrations``, each of ``x.size`` samples. The record
        is zero-padded to twice its length (at least) so that the circular convolution
        does not wrap around.
    """
    n = x.size
    nfft = 1 << math.ceil(math.log2(2 * n))
    spec = np.fft.rfft(x - x.mean(), nfft)
    freq = np.fft.rfftfreq(nfft, 1.0 / fs)
    keep = freq >= cutoff
    iw = np.where(keep, 2j * math.pi * freq, 1.0)
    return tuple(np.fft.irfft(np.where(keep, spec / iw**p, 0.0), nfft)[:n] for p in integrations)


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
    from scipy import optimize

    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    n = t.size
    if n < 8:
        raise InputError(f"need at least 8 samples to find a dominant component; got {n}.")
    if x.shape != t.shape or not (np.isfinite(t).all() and np.isfinite(x).all()):
        raise InputError("`t` and `x` must be finite samples of the same length.")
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
    delta = (
        float(parabolic_peak(spec[i - 1], spec[i], spec[i + 1])[0])
        if 0 < i < spec.size - 1
        else 0.0
    )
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
    opt = optimize.minimize_scalar(
        lambda f: fit(f)[1],
        bounds=(max(f_peak - df, 0.25 * df), f_peak + df),
        method="bounded",
        options={"xatol": 1e-10 * f_peak},
    )
    f = float(opt.x)
    coef, _ = fit(f)
    return DominantComponent(float(math.hypot(coef[0], coef[1])), f, float(coef[2]))
