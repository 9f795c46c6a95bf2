"""Master motions along a line: the sampled motion and its generators (sine, chirp, ramp, hand).

The 1-D simulator, the sweeps and the synthetic recordings drive the slave with these;
the readers of recorded motions are in :mod:`magclamp.recordings`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ._validation import check_scalar
from .grid import sample_grid

__all__ = [
    "MasterMotion",
    "chirp",
    "hand_motion",
    "ramp",
    "sine",
]


@dataclass(frozen=True)
class MasterMotion:
    """A sampled master displacement.

    Attributes
    ----------
    t : ndarray
        Times in s.
    r1 : ndarray
        Master displacement in m.
    description : str
        What generated it.
    frequency : float or None
        The motion's fundamental frequency in Hz, where it has one.
    """

    t: NDArray[np.float64]
    r1: NDArray[np.float64]
    description: str
    frequency: float | None = None


def sine(amplitude: float, frequency: float, duration: float, fs: float) -> MasterMotion:
    """``r1 = Y sin(2 pi f t)``.

    Parameters
    ----------
    amplitude : float
        ``Y`` in m, >= 0.
    frequency : float
        ``f`` in Hz, > 0.
    duration, fs : float
        Length in s and sample rate in Hz.
    """
    y = check_scalar("amplitude", amplitude, "m", ge=0.0)
    f = check_scalar("frequency", frequency, "Hz", gt=0.0)
    t = sample_grid(duration, fs)
    return MasterMotion(t, y * np.sin(2.0 * math.pi * f * t), f"sine {y:g} m at {f:g} Hz", f)


def chirp(amplitude: float, f0: float, f1: float, duration: float, fs: float) -> MasterMotion:
    """Linear sweep from ``f0`` to ``f1`` over the duration.

    Parameters
    ----------
    amplitude : float
        In m, >= 0.
    f0, f1 : float
        Start and end frequencies in Hz, > 0.
    duration, fs : float
        Length in s and sample rate in Hz.
    """
    y = check_scalar("amplitude", amplitude, "m", ge=0.0)
    a = check_scalar("f0", f0, "Hz", gt=0.0)
    b = check_scalar("f1", f1, "Hz", gt=0.0)
    t = sample_grid(duration, fs)
    from scipy import signal

    r1 = y * signal.chirp(t, f0=a, t1=t[-1], f1=b, method="linear", phi=-90.0)
    return MasterMotion(t, r1, f"chirp {y:g} m, {a:g}-{b:g} Hz")


def ramp(rate: float, duration: float, fs: float) -> MasterMotion:
    """Constant-velocity feed ``r1 = rate t``, starting from rest at t = 0.

    Parameters
    ----------
    rate : float
        Velocity in m/s.
    duration, fs : float
        Length in s and sample rate in Hz.
    """
    v = check_scalar("rate", rate, "m/s")
    t = sample_grid(duration, fs)
    return MasterMotion(t, v * t, f"ramp at {v:g} m/s")


def hand_motion(
    amplitude: float, bandwidth: float, duration: float, fs: float, *, seed: int = 0
) -> MasterMotion:
    """Smooth random push-pull motion like a hand-driven master (paper, Section 4).

    White noise low-passed (4th-order Butterworth, zero phase) at ``bandwidth`` Hz and
    scaled to peak ``amplitude`` m; faded in and out over 0.1 s so it starts and ends at rest.

    Parameters
    ----------
    amplitude : float
        Peak displacement in m, >= 0.
    bandwidth : float
        Low-pass corner in Hz, below half the sample rate.
    duration, fs : float
        Length in s and sample rate in Hz.
    seed : int
        Seed of the noise.
    """
    y = check_scalar("amplitude", amplitude, "m", ge=0.0)
    bw = check_scalar("bandwidth", bandwidth, "Hz", gt=0.0)
    t = sample_grid(duration, fs)
    f = check_scalar("fs", fs, "Hz", gt=2.0 * bw)
    rng = np.random.default_rng(seed)
    from scipy import signal

    sos = signal.butter(4, bw, fs=f, output="sos")
    pad = int(3 * f / bw)
    x = signal.sosfiltfilt(sos, rng.standard_normal(t.size + 2 * pad))[pad:-pad]
    fade = np.clip(np.minimum(t - t[0], t[-1] - t) / 0.1, 0.0, 1.0)
    x = x * (0.5 - 0.5 * np.cos(math.pi * fade))
    peak = np.max(np.abs(x))
    r1 = y * x / peak if peak > 0 else x
    return MasterMotion(t, r1, f"hand-driven {y:g} m peak, {bw:g} Hz bandwidth, seed {seed}")
