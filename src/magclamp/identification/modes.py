"""The modes of an impact recording: find them in the FRF (or spectrum), choose one.

A real structure rings in several modes at once (plate, fixture, sensor mount); a decay
fit of the raw acceleration then fits a mixture. The modes are the peaks of the FRF
``|A(f)/F(f)|`` (or of the response spectrum without a hammer); the one asked for is
isolated by a zero-phase band-pass between the midpoints to its neighbours before the
estimators see it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError, RecordingError

__all__ = ["Mode", "ModeChoice", "choose_mode", "find_modes", "isolate_mode"]

#: A peak counts as a mode when it reaches this share of the largest one, and stands out
#: from its surroundings by half its height (window leakage and noise do not).
RELATIVE_HEIGHT = 0.10
RELATIVE_PROMINENCE = 0.5
#: Peaks closer than this (relative) to a stronger one are its side lobes, not modes.
LOBE = 0.12
#: A mode rings at least this many cycles in the window; slower peaks are the drift and
#: rigid-body motion of a shock test (a measured PCB test showed one at 4 Hz in 0.9 s).
MIN_CYCLES = 10.0


@dataclass(frozen=True)
class Mode:
    """A peak of the FRF (or spectrum).

    Attributes
    ----------
    frequency : float
        Hz.
    height : float
        Its magnitude relative to the largest peak (1 for the largest).
    quality : float
        Its sharpness ``f / (half-power bandwidth)``, the Q factor ``1 / (2 zeta)`` of a
        lightly damped mode (a broad lobe of a short ring has a small one).
    """

    frequency: float
    height: float
    quality: float = math.inf


@dataclass(frozen=True)
class ModeChoice:
    """The mode to identify and the band that isolates it.

    Attributes
    ----------
    modes : tuple of Mode
        Every mode found, by frequency.
    index : int
        The chosen one (0-based).
    band : (float, float) or None
        Band-pass edges in Hz; None when the mode stands alone (no filtering).
    note : str
        What was found and chosen, for the result's warnings ("" for one mode).
    """

    modes: tuple[Mode, ...]
    index: int
    band: tuple[float, float] | None
    note: str

    @property
    def mode(self) -> Mode:
        """The chosen mode."""
        return self.modes[self.index]


def find_modes(
    t: NDArray[np.float64],
    acceleration: NDArray[np.float64],
    force: NDArray[np.float64] | None = None,
    *,
    start: int = 0,
    relative_height: float = RELATIVE_HEIGHT,
) -> tuple[Mode, ...]:
    """The peaks of the FRF ``|A/F|`` (or of ``|A|`` after ``start`` without a force).

    Parameters
    ----------
    t : ndarray
        Sample times of the hit's window, s (uniform).
    acceleration : ndarray
        The window's acceleration.
    force : ndarray, optional
        The window's hammer force.
    start : int
        First sample of the free decay (used without a force).
    relative_height : float
        Smallest peak kept, as a share of the largest.

    Returns
    -------
    tuple of Mode
        By frequency; peaks of at least ``relative_height`` of the largest whose
        prominence is at least half their height, between :data:`MIN_CYCLES` cycles of
        the window and 45 % of the sample rate, leaving out peaks within 12 % of a stronger one
        (side lobes; modes that close are not resolved) and integer multiples of a lower,
        stronger peak (within 1.5 %: the harmonics of a dry-friction decay; a true mode
        there is missed).
    """
    from scipy import signal

    fs = 1.0 / float(t[1] - t[0])
    a = acceleration if force is not None else acceleration[start:]
    n = 1 << math.ceil(math.log2(max(4 * a.size, 4096)))
    freq = np.fft.rfftfreq(n, 1.0 / fs)
    spec = np.abs(np.fft.rfft(a - a.mean(), n))
    if force is not None:
        fspec = np.abs(np.fft.rfft(force - np.median(force), n))
        usable = fspec > 0.05 * fspec.max()  # where the hammer put energy in
        mag = np.where(usable, spec / np.maximum(fspec, 1e-300), 0.0)
    else:
        mag = spec
    lo = MIN_CYCLES / (a.size / fs)
    ok = (freq > lo) & (freq < 0.45 * fs)
    mag = np.where(ok, mag, 0.0)
    if mag.max() <= 0:
        raise RecordingError("no resonance in the recording's band.")
    peaks, props = signal.find_peaks(mag, height=relative_height * mag.max(), prominence=0.0)
    top = mag.max()
    found = [
        Mode(float(freq[i]), float(mag[i] / top), _quality(np.asarray(freq, float), mag, int(i)))
        for i, prom in zip(peaks, props["prominences"], strict=True)
        if prom >= RELATIVE_PROMINENCE * mag[i]
    ]
    # side lobes of a short ring (a dry-friction decay stops within cycles) sit close to
    # their main peak: a weaker peak within LOBE of a stronger one is counted as its lobe
    found = _without_lobes(found)
    # a dry-friction decay rings at odd multiples of its frequency: harmonics, not modes;
    # a harmonic is weaker than its fundamental (in a band every clear peak is kept, and a
    # noise peak at 12 Hz had made the 23.8 Hz mode its "harmonic")
    out: list[Mode] = []
    for m in found:
        if out and any(
            b.height > m.height and abs(m.frequency / b.frequency - k) < 0.015 * k
            for b in out
            for k in range(2, 10)
        ):
            continue
        out.append(m)
    return tuple(out)


def _without_lobes(found: list[Mode]) -> list[Mode]:
    """The peaks with no stronger one within :data:`LOBE` of their frequency.

    A window of frequencies per peak (sorted, by bisection): thousands of noise peaks in a
    band (every clear peak kept) took 12 s as all pairs.
    """
    if not found:
        return found
    f = np.array([m.frequency for m in found])
    h = np.array([m.height for m in found])
    order = np.argsort(f, kind="stable")
    fs, hs = f[order], h[order]
    lo = np.searchsorted(fs, fs / (1 + LOBE), side="right")
    hi = np.searchsorted(fs, fs / (1 - LOBE), side="left")
    keep = np.array([hs[a:b].max() <= hs[i] for i, (a, b) in enumerate(zip(lo, hi, strict=True))])
    kept = set(order[keep].tolist())
    return [m for i, m in enumerate(found) if i in kept]


def _quality(freq: NDArray[np.float64], mag: NDArray[np.float64], i: int) -> float:
    """``f / bandwidth`` between the half-power points around peak ``i``."""
    half = mag[i] / math.sqrt(2.0)
    lo = i
    while lo > 0 and mag[lo - 1] >= half:
        lo -= 1
    hi = i
    while hi < mag.size - 1 and mag[hi + 1] >= half:
        hi += 1
    width = freq[min(hi + 1, freq.size - 1)] - freq[max(lo - 1, 0)]
    return float(freq[i] / width) if width > 0 else math.inf


def choose_mode(
    modes: tuple[Mode, ...],
    *,
    mode: int | None = None,
    band: tuple[float, float] | None = None,
) -> ModeChoice:
    """Choose the mode to identify: asked by number or band, else the lowest.

    Parameters
    ----------
    modes : tuple of Mode
        From :func:`find_modes`.
    mode : int, optional
        1-based, by frequency.
    band : (float, float), optional
        Hz: the largest peak inside it.

    Returns
    -------
    ModeChoice
    """
    if not modes:
        raise RecordingError("no resonance found in the recording.")
    if mode is not None and band is not None:
        raise InputError("give a mode number or a band, not both.")
    freqs = [m.frequency for m in modes]
    if band is not None:
        inside = [i for i, f in enumerate(freqs) if band[0] <= f <= band[1]]
        if not inside:
            raise RecordingError(
                f"no mode between {band[0]:g} and {band[1]:g} Hz; the modes are at "
                + ", ".join(f"{f:.0f}" for f in freqs)
                + " Hz."
            )
        k = max(inside, key=lambda i: modes[i].height)
    elif mode is not None:
        if not 1 <= mode <= len(modes):
            raise InputError(
                f"mode {mode} does not exist: {len(modes)} found, at "
                + ", ".join(f"{f:.0f}" for f in freqs)
                + " Hz."
            )
        k = mode - 1
    else:
        k = 0
    if len(modes) == 1:
        return ModeChoice(modes, 0, None, "")
    lo = 0.5 * (freqs[k - 1] + freqs[k]) if k > 0 else 0.5 * freqs[k]
    hi = 0.5 * (freqs[k] + freqs[k + 1]) if k + 1 < len(freqs) else 1.5 * freqs[k]
    if band is not None:  # the band the user chose (its neighbours may be noise peaks)
        lo, hi = band
    asked = mode is not None or band is not None
    how = "asked for" if asked else "the lowest; `mode` or `band` chooses another"
    # a band keeps every peak (it may be asked for a weak mode): the note names the clear
    # ones only, and the chosen one, not the noise peaks the band's low floor let in
    shown = [i for i, m in enumerate(modes) if m.height >= RELATIVE_HEIGHT or i == k]
    if len(shown) == 1:
        note = (
            f"identified the mode at {freqs[k]:.0f} Hz ({how}), isolated by a band-pass "
            f"{lo:.0f}-{hi:.0f} Hz."
        )
    else:
        note = (
            f"{len(shown)} modes, at "
            + ", ".join(f"{freqs[i]:.0f}" for i in shown)
            + f" Hz: identified mode {shown.index(k) + 1} at {freqs[k]:.0f} Hz ({how}), "
            f"isolated by a band-pass {lo:.0f}-{hi:.0f} Hz."
        )
    return ModeChoice(modes, k, (lo, hi), note)


def isolate_mode(
    t: NDArray[np.float64], acceleration: NDArray[np.float64], band: tuple[float, float]
) -> NDArray[np.float64]:
    """Zero-phase 4th-order Butterworth band-pass of the acceleration to ``band`` (Hz).

    Parameters
    ----------
    t : ndarray
        Uniform sample times, s.
    acceleration : ndarray
        The signal.
    band : (float, float)
        Edges in Hz, below the Nyquist frequency.

    Returns
    -------
    ndarray
    """
    from scipy import signal

    fs = 1.0 / float(t[1] - t[0])
    return np.asarray(signal.sosfiltfilt(_band_sos(fs, band), acceleration))


def _band_sos(fs: float, band: tuple[float, float]) -> NDArray[np.float64]:
    from scipy import signal

    lo, hi = band[0], min(band[1], 0.49 * fs)
    return np.asarray(signal.butter(4, [lo, hi], btype="bandpass", fs=fs, output="sos"))


@functools.lru_cache(maxsize=32)  # one per sample rate and band, not per hit
def band_settle(fs: float, band: tuple[float, float], level: float = 1e-4) -> float:
    """Time (s) after an impulse until :func:`isolate_mode`'s response stays below ``level``.

    The band-pass rings at its own poles after the hammer's pulse (and before the record's
    end: the filter runs both ways); a decay fitted inside that time fits the filter too.

    Parameters
    ----------
    fs : float
        Sample rate, Hz.
    band : (float, float)
        The band-pass's edges, Hz.
    level : float
        Share of the response's peak.
    """
    from scipy import signal

    sos = _band_sos(fs, band)
    n = int(min(fs * 400.0 / max(band[1] - band[0], 1e-3), 2e6))  # ~400 filter periods
    x = np.zeros(2 * n + 1)
    x[n] = 1.0
    h = np.abs(signal.sosfiltfilt(sos, x))[n:]
    above = np.flatnonzero(h > level * h.max())
    return float(above[-1] + 1) / fs if above.size else 0.0


@functools.lru_cache(maxsize=32)
def band_noise_factor(fs: float, band: tuple[float, float]) -> float:
    """White noise's variance over its variance at the mode after :func:`isolate_mode`.

    The band-pass passes ``B = int |H|^4 df`` of the ``fs / 2`` the noise had (``|H|^4``:
    the filter runs both ways): the residual variance of a fit then understates the noise
    at the mode by ``(fs / 2) / B``, and the intervals from it are too narrow by its root.

    Parameters
    ----------
    fs : float
        Sample rate, Hz.
    band : (float, float)
        The band-pass's edges, Hz.
    """
    from scipy import signal

    f, h = signal.sosfreqz(_band_sos(fs, band), worN=1 << 16, fs=fs)
    b = float(np.trapezoid(np.abs(h) ** 4, f))
    return 0.5 * fs / b if b > 0 else 1.0
