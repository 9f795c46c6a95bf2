"""Master poses in the plane: generators (line, circle, sine, rotation, polyline) and files."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_scalar
from ..errors import InputError, RecordingError
from ..grid import sample_grid

__all__ = [
    "PlanarMotion",
    "circle",
    "line",
    "polyline",
    "read_planar_motion",
    "rotation",
    "sine",
]


@dataclass(frozen=True)
class PlanarMotion:
    """A sampled master pose.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Times in s.
    pose : ndarray, shape (n, 3)
        x, y in m and theta in rad.
    description : str
        What generated it.
    frequency : float or None
        The motion's fundamental frequency in Hz, where it has one.
    """

    t: NDArray[np.float64]
    pose: NDArray[np.float64]
    description: str
    frequency: float | None = None


def _pose(t: NDArray[np.float64], x: ArrayLike, y: ArrayLike, th: ArrayLike = 0.0) -> NDArray:
    return np.column_stack([np.broadcast_to(v, t.shape) for v in (x, y, th)]).astype(float)


def line(
    length: float, speed: float, duration: float, fs: float, *, direction: float = 0.0
) -> PlanarMotion:
    """Constant feed ``speed`` (m/s) along ``direction`` (rad) for ``length`` m, then hold.

    Parameters
    ----------
    length : float
        Travel, m.
    speed : float
        Feed, m/s.
    duration, fs : float
        Length in s and sample rate in Hz.
    direction : float
        rad from the x axis.

    The master sets off at full speed at t = 0 (no acceleration limit: see the toolpath
    time laws for that) and stops dead after ``length / speed`` s.
    """
    s = check_scalar("length", length, "m", gt=0.0)
    v = check_scalar("speed", speed, "m/s", gt=0.0)
    a = check_scalar("direction", direction, "rad")
    t = sample_grid(duration, fs)
    d = np.minimum(v * t, s)
    return PlanarMotion(
        t,
        _pose(t, d * math.cos(a), d * math.sin(a)),
        f"line {s:g} m at {v:g} m/s, {math.degrees(a):g} deg",
    )


def circle(radius: float, frequency: float, duration: float, fs: float) -> PlanarMotion:
    """A circle of ``radius`` m about the origin, ``frequency`` turns per second, from (R, 0).

    Parameters
    ----------
    radius : float
        m.
    frequency : float
        Turns per second, Hz.
    duration, fs : float
        Length in s and sample rate in Hz.
    """
    r = check_scalar("radius", radius, "m", gt=0.0)
    f = check_scalar("frequency", frequency, "Hz", gt=0.0)
    t = sample_grid(duration, fs)
    w = 2.0 * math.pi * f * t
    return PlanarMotion(
        t,
        _pose(t, r * np.cos(w), r * np.sin(w)),
        f"circle radius {r:g} m at {f:g} Hz ({2 * math.pi * r * f:g} m/s)",
        f,
    )


def sine(
    amplitude: float, frequency: float, duration: float, fs: float, *, direction: float = 0.0
) -> PlanarMotion:
    """``Y sin(2 pi f t)`` along ``direction`` (rad): the 1-D motion in any direction.

    Parameters
    ----------
    amplitude : float
        m.
    frequency : float
        Hz.
    duration, fs : float
        Length in s and sample rate in Hz.
    direction : float
        rad from the x axis.
    """
    y = check_scalar("amplitude", amplitude, "m", ge=0.0)
    f = check_scalar("frequency", frequency, "Hz", gt=0.0)
    a = check_scalar("direction", direction, "rad")
    t = sample_grid(duration, fs)
    s = y * np.sin(2.0 * math.pi * f * t)
    return PlanarMotion(
        t,
        _pose(t, s * math.cos(a), s * math.sin(a)),
        f"sine {y:g} m at {f:g} Hz, {math.degrees(a):g} deg",
        f,
    )


def rotation(amplitude: float, frequency: float, duration: float, fs: float) -> PlanarMotion:
    """``theta = A sin(2 pi f t)`` about the cutter axis (amplitude in rad).

    Parameters
    ----------
    amplitude : float
        rad.
    frequency : float
        Hz.
    duration, fs : float
        Length in s and sample rate in Hz.
    """
    y = check_scalar("amplitude", amplitude, "rad", ge=0.0)
    f = check_scalar("frequency", frequency, "Hz", gt=0.0)
    t = sample_grid(duration, fs)
    return PlanarMotion(
        t,
        _pose(t, 0.0, 0.0, y * np.sin(2.0 * math.pi * f * t)),
        f"rotation {math.degrees(y):g} deg at {f:g} Hz",
        f,
    )


def polyline(points: ArrayLike, speed: float, fs: float, *, hold: float = 0.0) -> PlanarMotion:
    """Through ``points`` (m, shape (k, 2)) at constant ``speed``, then ``hold`` s at the end.

    Parameters
    ----------
    points : array_like, shape (k, 2)
        Corners, m.
    speed : float
        m/s.
    fs : float
        Sample rate, Hz.
    hold : float
        Time at the end, s.

    The direction changes at the corners at full speed (no acceleration limit).
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 2 or not np.isfinite(p).all():
        raise InputError("`points` must be two or more finite (x, y) points in m.")
    v = check_scalar("speed", speed, "m/s", gt=0.0)
    w = check_scalar("hold", hold, "s", ge=0.0)
    seg = np.hypot(*np.diff(p, axis=0).T)
    if (seg == 0).any():
        raise InputError("`points` repeats a point: every segment needs a length.")
    arc = np.r_[0.0, np.cumsum(seg)]
    t = sample_grid(arc[-1] / v + w, fs)
    s = np.minimum(v * t, arc[-1])
    return PlanarMotion(
        t,
        _pose(t, np.interp(s, arc, p[:, 0]), np.interp(s, arc, p[:, 1])),
        f"polyline of {len(seg)} segments, {arc[-1]:g} m at {v:g} m/s",
    )


def read_planar_motion(path: Path | str, *, fs: float | None = None) -> PlanarMotion:
    """A master pose from a recording with channels ``x``, ``y`` and optionally ``theta``.

    Parameters
    ----------
    path : Path or str
        A recording (any format of :mod:`magclamp.recordings`).
    fs : float, optional
        Sample rate for a file without a time base, Hz.

    Units in the header are converted (``x [mm]``, ``theta [deg]``); without one, SI.
    Channel names are matched without regard to case.
    """
    from ..recordings import channel_si, read_recording

    rec = read_recording(path, fs=fs)
    names = {k.lower(): k for k in rec.channels}
    missing = [c for c in ("x", "y") if c not in names]
    if missing:
        raise RecordingError(
            f"{rec.source}: a planar master needs channels x and y (and theta); it holds "
            f"{', '.join(rec.channels)}."
        )
    cols = [channel_si(rec, names[c], "displacement", check_clipping=False)[1] for c in "xy"]
    if "theta" in names:
        cols.append(channel_si(rec, names["theta"], "angle", check_clipping=False)[1])
    else:
        cols.append(np.zeros_like(rec.t))
    return PlanarMotion(rec.t, np.column_stack(cols), f"{rec.source}")
