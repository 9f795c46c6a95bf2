"""Signal tools shared by simulation, identification and validation."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .errors import InputError, RecordingError

__all__ = [
    "DominantComponent",
    "Impact",
    "Integration",
    "displacement_filter",
    "dominant_component",
    "find_impacts",
    "integrate",
    "remove_baseline",
]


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


def sample_rate(t: NDArray[np.float64]) -> float:
    """Mean sample rate of a time vector, Hz."""
    return float((t.size - 1) / (t[-1] - t[0]))


def pulse_extent(x: NDArray[np.float64], lo: int, hi: int, fraction: float = 0.05
                 ) -> tuple[int, int, float]:
    """Widen ``x[lo:hi]`` to where ``|x|`` falls below ``fraction`` of its peak there.

    Returns
    -------
    start, end, peak : int, int, float
        First sample of the pulse, first sample after it, and its peak ``|x|``.
    """
    pk = float(np.max(np.abs(x[lo:hi])))
    while lo > 0 and abs(x[lo - 1]) > fraction * pk:
        lo -= 1
    while hi < x.size and abs(x[hi]) > fraction * pk:
        hi += 1
    return lo, hi, pk


def remove_baseline(x: NDArray[np.float64], n_pre: int) -> NDArray[np.float64]:
    """Subtract the mean of the first ``n_pre`` samples (the pre-trigger) from ``x``."""
    if n_pre < 1:
        return x - x[0]
    return x - float(np.mean(x[:n_pre]))


@dataclass(frozen=True)
class Impact:
    """One hammer impact.

    Attributes
    ----------
    index : int
        Sample where the pulse starts.
    time : float
        Its time in s.
    end_index : int
        First sample after the pulse.
    peak_force : float
        Largest force of the pulse in N.
    width : float
        Pulse duration (above 5 % of its peak) in s.
    double : bool
        A second pulse followed within ``min_separation`` (a double hit).
    overload : bool
        The force channel was clipped during the pulse.
    """

    index: int
    time: float
    end_index: int
    peak_force: float
    width: float
    double: bool = False
    overload: bool = False


def find_impacts(
    t: NDArray[np.float64], force: NDArray[np.float64], *, threshold: float | None = None,
    min_separation: float = 0.5,
) -> list[Impact]:
    """Detect hammer impacts on a force channel (N).

    Parameters
    ----------
    t : ndarray
        Times in s.
    force : ndarray
        Hammer force in N, baseline removed.
    threshold : float, optional
        Detection level in N; default ``max(8 sigma_pre, 5 % of the largest peak)``,
        ``sigma_pre`` the noise of the first 5 % of the record.
    min_separation : float
        Pulses further apart than this (s) are separate hits; a pulse closer to the one
        before marks that hit as a double hit.

    Returns
    -------
    list of Impact

    Raises
    ------
    RecordingError
        If no pulse rises above the threshold.
    """
    n_pre = max(8, force.size // 20)
    sigma = float(np.std(force[:n_pre]))
    peak_all = float(np.max(np.abs(force)))
    level = threshold if threshold is not None else max(8 * sigma, 0.05 * peak_all)
    above = np.abs(force) > level
    if peak_all == 0.0 or not above.any():
        raise RecordingError("no impact found on the hammer channel.")
    edges = np.flatnonzero(np.diff(np.r_[False, above, False].astype(np.int8)))
    starts, ends = edges[::2], edges[1::2]
    hits: list[Impact] = []
    clip = peak_all
    for a, b in zip(starts, ends, strict=True):
        if hits and t[a] - hits[-1].time < min_separation:
            last = hits[-1]  # a rebound inside the decay: the hit is a double hit
            hits[-1] = Impact(last.index, last.time, last.end_index, last.peak_force,
                              last.width, True, last.overload)
            continue
        lo, hi, pk = pulse_extent(force, int(a), int(b))
        flat = int(np.count_nonzero(np.abs(force[lo:hi]) == clip))
        hits.append(Impact(int(lo), float(t[lo]), int(hi), pk, float(t[min(hi, t.size - 1)] -
                           t[lo]), False, flat >= 3))
    return hits


@dataclass(frozen=True)
class Integration:
    """How acceleration is integrated to velocity and displacement without drift.

    Attributes
    ----------
    method : {"highpass", "fft"}
        ``"highpass"``: cumulative trapezoid, each stage followed by a zero-phase
        Butterworth high-pass. ``"fft"``: division by ``(i omega)^n`` in the frequency
        domain, bins below the cut-off set to zero.
    cutoff : float
        High-pass corner in Hz.
    order : int
        Butterworth order (``"highpass"``).
    """

    method: str = "highpass"
    cutoff: float = 2.0
    order: int = 2

    def as_dict(self) -> dict[str, object]:
        """JSON-ready settings."""
        return {"method": self.method, "cutoff": self.cutoff, "order": self.order}


def integrate(
    t: NDArray[np.float64], a: NDArray[np.float64], settings: Integration | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Integrate acceleration to velocity and displacement without drift.

    Parameters
    ----------
    t : ndarray
        Uniform sample times in s.
    a : ndarray
        Acceleration in m/s^2.
    settings : Integration, optional
        Method and cut-off (default: zero-phase 2nd-order high-pass at 2 Hz).

    Returns
    -------
    velocity, displacement : ndarray
        In m/s and m.

    Notes
    -----
    Double integration amplifies low-frequency noise and offsets as ``1/omega^2``; the
    high-pass removes them, at the price of everything below the cut-off. Choose the
    cut-off well below the motion of interest (the clamp: ~24 Hz natural frequency).
    """
    from scipy import signal

    st = settings or Integration()
    if st.cutoff <= 0:
        raise InputError(f"integration cut-off must be > 0 Hz; got {st.cutoff!r}.")
    fs = sample_rate(t)
    if st.cutoff >= fs / 2:
        raise InputError(f"integration cut-off {st.cutoff:g} Hz must be below fs/2.")
    if st.method == "highpass":
        from scipy.integrate import cumulative_trapezoid

        sos = signal.butter(st.order, st.cutoff, btype="highpass", fs=fs, output="sos")
        # scipy's short odd-extension padding: padding over the whole record (tried) lets
        # the extension's own low-frequency content leak in (R^2 0.78 against 0.9996)
        a0 = signal.sosfiltfilt(sos, a - a.mean())
        v = signal.sosfiltfilt(sos, cumulative_trapezoid(a0, t, initial=0.0))
        x = signal.sosfiltfilt(sos, cumulative_trapezoid(v, t, initial=0.0))
        return v, x
    if st.method == "fft":
        n = a.size
        nfft = 1 << math.ceil(math.log2(2 * n))
        spec = np.fft.rfft(a - a.mean(), nfft)
        w = 2 * math.pi * np.fft.rfftfreq(nfft, 1.0 / fs)
        keep = w >= 2 * math.pi * st.cutoff
        iw = np.where(keep, 1j * w, 1.0)
        v = np.fft.irfft(np.where(keep, spec / iw, 0.0), nfft)[:n]
        x = np.fft.irfft(np.where(keep, spec / iw**2, 0.0), nfft)[:n]
        return v, x
    raise InputError(f"integration method must be 'highpass' or 'fft'; got {st.method!r}.")


def displacement_filter(
    t: NDArray[np.float64], x: NDArray[np.float64], settings: Integration | None = None
) -> NDArray[np.float64]:
    """What :func:`integrate` does to a displacement: its high-pass, applied to ``x``.

    A displacement known directly (a simulation) filtered so that it compares like for
    like with one integrated from acceleration; the offsets that friction leaves when the
    motion stops are removed from both.
    """
    from scipy import signal

    st = settings or Integration()
    fs = sample_rate(t)
    if st.method == "fft":
        n = x.size
        nfft = 1 << math.ceil(math.log2(2 * n))
        spec = np.fft.rfft(x - x.mean(), nfft)
        keep = np.fft.rfftfreq(nfft, 1.0 / fs) >= st.cutoff
        return np.fft.irfft(np.where(keep, spec, 0.0), nfft)[:n]
    if st.method == "highpass":
        sos = signal.butter(st.order, st.cutoff, btype="highpass", fs=fs, output="sos")
        y = x - x.mean()
        for _ in range(3):
            y = signal.sosfiltfilt(sos, y)
        return y
    raise InputError(f"integration method must be 'highpass' or 'fft'; got {st.method!r}.")
