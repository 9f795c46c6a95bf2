"""Master motions to drive a simulation: generators and their text specifications."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .._validation import check_scalar
from ..errors import InputError

__all__ = [
    "MasterMotion",
    "chirp",
    "hand_motion",
    "ramp",
    "read_motion_channel",
    "sample_grid",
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


#: Samples a generated motion may have (a 60 s run at 10 kHz is 600 001).
MAX_SAMPLES = 50_000_000


def sample_grid(duration: float, fs: float) -> NDArray[np.float64]:
    """Sample times ``0, 1/fs, ...`` over ``duration`` s; refused past :data:`MAX_SAMPLES`."""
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


def sine(amplitude: float, frequency: float, duration: float, fs: float) -> MasterMotion:
    """``r1 = Y sin(2 pi f t)``: amplitude in m, frequency in Hz, duration in s, fs in Hz."""
    y = check_scalar("amplitude", amplitude, "m", ge=0.0)
    f = check_scalar("frequency", frequency, "Hz", gt=0.0)
    t = sample_grid(duration, fs)
    return MasterMotion(t, y * np.sin(2.0 * math.pi * f * t), f"sine {y:g} m at {f:g} Hz", f)


def chirp(amplitude: float, f0: float, f1: float, duration: float, fs: float) -> MasterMotion:
    """Linear sweep from ``f0`` to ``f1`` Hz over the duration, amplitude in m."""
    y = check_scalar("amplitude", amplitude, "m", ge=0.0)
    a = check_scalar("f0", f0, "Hz", gt=0.0)
    b = check_scalar("f1", f1, "Hz", gt=0.0)
    t = sample_grid(duration, fs)
    from scipy import signal

    r1 = y * signal.chirp(t, f0=a, t1=t[-1], f1=b, method="linear", phi=-90.0)
    return MasterMotion(t, r1, f"chirp {y:g} m, {a:g}-{b:g} Hz")


def ramp(rate: float, duration: float, fs: float) -> MasterMotion:
    """Constant-velocity feed ``r1 = rate t`` (rate in m/s), starting from rest at t = 0."""
    v = check_scalar("rate", rate, "m/s")
    t = sample_grid(duration, fs)
    return MasterMotion(t, v * t, f"ramp at {v:g} m/s")


def hand_motion(
    amplitude: float, bandwidth: float, duration: float, fs: float, *, seed: int = 0
) -> MasterMotion:
    """Smooth random push-pull motion like a hand-driven master (paper, Section 4).

    White noise low-passed (4th-order Butterworth, zero phase) at ``bandwidth`` Hz and
    scaled to peak ``amplitude`` m; faded in and out over 0.1 s so it starts and ends at rest.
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


def read_motion_channel(
    path: Path | str, channel: str | None, *, fs: float | None = None
) -> MasterMotion:
    """Read one channel of a recording as a master motion (displacement in m)."""
    from ..recordings import channel_si, read_recording

    rec = read_recording(path, fs=fs)
    name, x = channel_si(rec, channel, "displacement", check_clipping=False)
    return MasterMotion(rec.t, x, f"{rec.source}, channel {name}")
