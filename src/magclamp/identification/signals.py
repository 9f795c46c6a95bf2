"""Signal tools of the measurements: impacts, baselines, drift-free integration."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError, RecordingError
from ..sampling import fft_highpass, sample_rate

__all__ = [
    "Impact",
    "Integration",
    "displacement_filter",
    "find_impacts",
    "integrate",
    "noise_sd",
    "remove_baseline",
]


def pulse_extent(
    x: NDArray[np.float64], lo: int, hi: int, fraction: float = 0.05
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


def noise_sd(x: NDArray[np.float64]) -> float:
    """The standard deviation of the white noise on a sampled signal, from its finest scale.

    Parameters
    ----------
    x : ndarray
        Uniformly sampled signal (at least 8 samples).

    Returns
    -------
    float
        ``1.4826 MAD(d) / sqrt(6)`` with ``d`` the second differences of ``x``: of white
        noise of variance ``s^2`` they have variance ``6 s^2``, while a signal sampled
        well above its bandwidth contributes little to them; the median absolute
        deviation leaves out the few samples where it does (a stick-slip transition's
        jump in acceleration). The finest-scale estimate of Donoho & Johnstone (1994)
        with a second difference in place of the Haar wavelet.

    Notes
    -----
    Noise that is not white (an anti-aliasing filter's roll-off, 1/f noise) is
    underestimated by it: its power sits below the finest scale.

    Examples
    --------
    >>> import numpy as np
    >>> from magclamp.identification import noise_sd
    >>> t = np.arange(20_000) / 5000.0
    >>> x = np.sin(2 * np.pi * 3 * t) + 0.01 * np.random.default_rng(1).normal(size=t.size)
    >>> bool(abs(noise_sd(x) - 0.01) < 0.0005)
    True
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 8:
        raise InputError(f"`x` must be 1-D with at least 8 samples; got shape {x.shape}.")
    d = x[2:] - 2.0 * x[1:-1] + x[:-2]
    return float(1.482602218505602 * np.median(np.abs(d - np.median(d))) / np.sqrt(6.0))


def remove_baseline(x: NDArray[np.float64], n_pre: int) -> NDArray[np.float64]:
    """Subtract the mean of the first ``n_pre`` samples (the pre-trigger) from ``x``.

    Without a pre-trigger (a release at the first sample) the baseline is the median of
    the last tenth of the record, where the decay has died down.
    """
    if n_pre < 1:
        return x - float(np.median(x[-max(8, x.size // 10) :]))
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
    t: NDArray[np.float64],
    force: NDArray[np.float64],
    *,
    threshold: float | None = None,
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
    peak_all = max(float(np.max(force)), -float(np.min(force)))  # no |force| copy of an hour
    level = threshold if threshold is not None else max(8 * sigma, 0.05 * peak_all)
    above = (force > level) | (force < -level)
    if peak_all == 0.0 or not above.any():
        raise RecordingError("no impact found on the hammer channel.")
    edges = np.flatnonzero(np.diff(np.r_[False, above, False].astype(np.int8)))
    starts, ends = edges[::2], edges[1::2]
    hits: list[Impact] = []
    clip = peak_all
    for a, b in zip(starts, ends, strict=True):
        if hits and t[a] - hits[-1].time < min_separation:
            last = hits[-1]  # a rebound inside the decay: the hit is a double hit
            hits[-1] = Impact(
                last.index,
                last.time,
                last.end_index,
                last.peak_force,
                last.width,
                True,
                last.overload,
            )
            continue
        lo, hi, pk = pulse_extent(force, int(a), int(b))
        flat = int(np.count_nonzero(np.abs(force[lo:hi]) == clip))
        hits.append(
            Impact(
                int(lo),
                float(t[lo]),
                int(hi),
                pk,
                float(t[min(hi, t.size - 1)] - t[lo]),
                False,
                flat >= 3,
            )
        )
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
        v, x = fft_highpass(a, fs, st.cutoff, integrations=(1, 2))
        return v, x
    raise InputError(f"integration method must be 'highpass' or 'fft'; got {st.method!r}.")


def displacement_filter(
    t: NDArray[np.float64], x: NDArray[np.float64], settings: Integration | None = None
) -> NDArray[np.float64]:
    """What :func:`integrate` does to a displacement: its high-pass, applied to ``x``.

    Parameters
    ----------
    t : ndarray
        Sample times in s.
    x : ndarray
        The signal to high-pass.
    settings : Integration
        The corner frequency and method.

    A displacement known directly (a simulation) filtered so that it compares like for
    like with one integrated from acceleration; the offsets that friction leaves when the
    motion stops are removed from both.
    """
    from scipy import signal

    st = settings or Integration()
    fs = sample_rate(t)
    if st.method == "fft":
        return fft_highpass(x, fs, st.cutoff)[0]
    if st.method == "highpass":
        sos = signal.butter(st.order, st.cutoff, btype="highpass", fs=fs, output="sos")
        y = x - x.mean()
        for _ in range(3):
            y = signal.sosfiltfilt(sos, y)
        return y
    raise InputError(f"integration method must be 'highpass' or 'fft'; got {st.method!r}.")
