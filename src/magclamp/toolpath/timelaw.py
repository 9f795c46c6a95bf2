"""The time law: a toolpath at its feeds under an acceleration limit, sampled into a pose.

Per piece (a straight move or an arc) a trapezoidal speed profile along the path: accelerate
at the limit, cruise at the feed, decelerate, with the junction speeds from a forward and a
backward pass (the planners of grbl and LinuxCNC work so). Corners:

- ``"exact"`` (G61): the master stops at every corner;
- ``"junction"`` (grbl): the corner is rounded by the arc tangent to both moves that passes
  ``junction_deviation`` from it, radius ``d sin(t/2) / (1 - sin(t/2))``, and taken at
  the speed that arc allows;
- ``"blend"`` (a robot's zone, ABB zonedata or KUKA C_DIS): rounded by an arc of
  ``blend_radius``, shrunk where the moves are too short for it.

Arcs (programmed or inserted) are limited so that the total acceleration stays within the
limit: normal ``v^2 / r <= a / sqrt 2`` and tangential ``a / sqrt 2``. The master never
exceeds the feed or the acceleration it was given (tests check the sampled pose). A corner
between an arc and another move that are not tangent is taken by exact stop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from .._validation import check_scalar
from ..errors import InputError
from ..slave.motions import MAX_SAMPLES
from .geometry import Arc, Dwell, Line, Toolpath

__all__ = ["CORNERS", "Trajectory", "plan"]

CORNERS = ("exact", "junction", "blend")
#: Directions closer than this (rad) count as tangent: no corner.
TANGENT = 1e-6
_SQRT_HALF = math.sqrt(0.5)


@dataclass(frozen=True)
class Trajectory:
    """A sampled master pose with where each sample came from, SI.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Times, s.
    pose : ndarray, shape (n, 3)
        x, y (m) and theta (rad, 0 for a machine tool's master).
    speed : ndarray, shape (n,)
        Path speed, m/s.
    line : ndarray of int, shape (n,)
        Source line of the move each sample lies on (0: the settling hold at the end).
    cutting : ndarray of bool, shape (n,)
        Samples on feed moves (not rapids, dwells or the final hold).
    path_length : float
        In-plane length travelled, m (blended corners shorten it).
    duration : float
        Time to the end of the last move, s (the settling hold not counted).
    source : str
    """

    t: NDArray[np.float64]
    pose: NDArray[np.float64]
    speed: NDArray[np.float64]
    line: NDArray[np.int64]
    cutting: NDArray[np.bool_]
    path_length: float
    duration: float
    source: str = "<path>"
    notes: tuple[str, ...] = field(default=())

    @property
    def stopped(self) -> NDArray[np.bool_]:
        """Samples at which the master is at rest."""
        return self.speed == 0.0


@dataclass
class _Piece:
    geom: Line | Arc | None  # None: time in place
    length: float
    vmax: float
    accel: float
    line: int
    cutting: bool
    hold: float = 0.0  # seconds in place (dwell, Z move)
    v0: float = 0.0
    v1: float = 0.0


def _trapezoid_time(length: float, vmax: float, a: float) -> float:
    """Rest to rest over ``length`` at ``vmax``, ``a``."""
    if length <= 0:
        return 0.0
    if vmax * vmax / a >= length:
        return 2.0 * math.sqrt(length / a)
    return length / vmax + vmax / a


def _corner_angle(u: NDArray[np.float64], w: NDArray[np.float64]) -> float:
    """Angle between the incoming and outgoing directions (0: straight on)."""
    c = float(np.clip(np.dot(u, w), -1.0, 1.0))
    return math.acos(c)


def plan(
    path: Toolpath,
    *,
    acceleration: float,
    feed: float | None = None,
    rapid: float | None = None,
    corner: Literal["exact", "junction", "blend"] = "junction",
    junction_deviation: float = 0.01e-3,
    blend_radius: float = 1e-3,
    fs: float = 1e4,
    settle: float = 0.5,
) -> Trajectory:
    """Time law of a toolpath, sampled at ``fs``.

    Parameters
    ----------
    path : Toolpath
    acceleration : float
        Path acceleration limit, m/s^2 (> 0).
    feed : float, optional
        Feed for every feed move, m/s (default: the program's own F words).
    rapid : float, optional
        Speed of rapid (G0) moves, m/s; default the (largest) feed: a machine carrying a
        clamp should not rapid faster than it cuts.
    corner : {"exact", "junction", "blend"}
        How corners are taken (see the module docstring).
    junction_deviation : float
        grbl's junction deviation, m (default 0.010 mm).
    blend_radius : float
        Corner radius of ``"blend"``, m.
    fs : float
        Sample rate, Hz (10 kHz default).
    settle : float
        Hold at the last point after the program ends, s, so the slave comes to rest.

    Returns
    -------
    Trajectory
    """
    a = check_scalar("acceleration", acceleration, "m/s^2", gt=0.0)
    f = check_scalar("fs", fs, "Hz", gt=0.0)
    hold_end = check_scalar("settle", settle, "s", ge=0.0)
    if corner not in CORNERS:
        raise InputError(f"`corner` must be one of {', '.join(CORNERS)}; got {corner!r}.")
    if feed is not None:
        check_scalar("feed", feed, "m/s", gt=0.0)
        path = path.with_feed(feed, rapid)
    feeds = [m.feed for m in path if not isinstance(m, Dwell) and m.feed]
    if rapid is None:
        rapid = max(feeds) if feeds else None
    else:
        check_scalar("rapid", rapid, "m/s", gt=0.0)
    if rapid is None:
        raise InputError(f"{path.source}: no feed for the rapid moves; give `rapid`.")
    pieces = _pieces(path, a, rapid)
    pieces = _round_corners(pieces, corner, junction_deviation, blend_radius, a)
    _junction_speeds(pieces, a)
    return _sample(pieces, f, hold_end, path)


def _pieces(path: Toolpath, a: float, rapid: float) -> list[_Piece]:
    out: list[_Piece] = []
    for m in path:
        if isinstance(m, Dwell):
            hold = m.seconds
            if m.dz:
                hold += _trapezoid_time(abs(m.dz), m.feed or rapid, a)
            out.append(_Piece(None, 0.0, 0.0, a, m.line, False, hold))
            continue
        v = m.feed if m.feed is not None else rapid
        if m.length == 0.0:
            continue
        if isinstance(m, Arc):
            v = min(v, math.sqrt(a * _SQRT_HALF * m.radius))
            out.append(_Piece(m, m.length, v, a * _SQRT_HALF, m.line, m.feed is not None))
        else:
            out.append(_Piece(m, m.length, v, a, m.line, m.feed is not None))
    return out


def _round_corners(
    pieces: list[_Piece], corner: str, deviation: float, blend: float, a: float
) -> list[_Piece]:
    """Insert the rounding arcs of the ``junction`` and ``blend`` corners between lines."""
    if corner == "exact":
        return pieces
    out: list[_Piece] = []
    for i, p in enumerate(pieces):
        nxt = pieces[i + 1] if i + 1 < len(pieces) else None
        out.append(p)
        if not (nxt is not None and isinstance(p.geom, Line) and isinstance(nxt.geom, Line)):
            continue
        u, w = p.geom.direction(), nxt.geom.direction()
        turn = _corner_angle(u, w)
        if turn < TANGENT or turn > math.pi - 1e-9:
            continue  # straight on, or a reversal: no arc fits (exact stop)
        half = (math.pi - turn) / 2  # half the interior angle
        if corner == "junction":
            r = deviation * math.sin(half) / (1.0 - math.sin(half))
        else:
            r = blend
        # tangent points at r / tan(half) from the corner, within half of each move
        room = min(out[-1].length, nxt.length) / 2
        cut = r / math.tan(half)
        if cut > room:
            cut = room
            r = cut * math.tan(half)
        if r <= 0.0:
            continue
        corner_pt = np.asarray(p.geom.end)
        t0 = corner_pt - cut * u
        t1 = corner_pt + cut * w
        prev = out[-1].geom
        assert isinstance(prev, Line)
        out[-1] = _Piece(
            Line(prev.start, (float(t0[0]), float(t0[1])), prev.feed, prev.line),
            out[-1].length - cut,
            out[-1].vmax,
            a,
            out[-1].line,
            out[-1].cutting,
        )
        side = 1.0 if u[0] * w[1] - u[1] * w[0] > 0 else -1.0  # left turn: CCW arc
        normal = side * np.array([-u[1], u[0]])
        centre = t0 + r * normal
        arc = Arc(
            (float(t0[0]), float(t0[1])),
            (float(t1[0]), float(t1[1])),
            (float(centre[0]), float(centre[1])),
            side * turn,
            nxt.geom.feed,
            nxt.line,
        )
        vmax = min(p.vmax, nxt.vmax, math.sqrt(a * _SQRT_HALF * r))
        out.append(_Piece(arc, arc.length, vmax, a * _SQRT_HALF, nxt.line, nxt.cutting))
        nl = nxt.geom
        pieces[i + 1] = _Piece(
            Line((float(t1[0]), float(t1[1])), nl.end, nl.feed, nl.line),
            nxt.length - cut,
            nxt.vmax,
            a,
            nxt.line,
            nxt.cutting,
        )
    return out


def _junction_speeds(pieces: list[_Piece], a: float) -> None:
    """Entry and exit speeds: limits at the joints, then forward and backward passes."""
    n = len(pieces)
    vj = np.zeros(n + 1)  # speed at the joint before piece i (vj[n]: the end)
    for i in range(1, n):
        p, q = pieces[i - 1], pieces[i]
        if p.geom is None or q.geom is None:
            continue
        u = p.geom.direction(at_end=True)
        w = q.geom.direction()
        if _corner_angle(u, w) < TANGENT:
            vj[i] = min(p.vmax, q.vmax)
    for i in range(n):  # forward: what each piece can reach
        p = pieces[i]
        vj[i + 1] = min(vj[i + 1], math.sqrt(vj[i] ** 2 + 2 * p.accel * p.length))
    for i in range(n - 1, -1, -1):  # backward: what each piece can stop from
        p = pieces[i]
        vj[i] = min(vj[i], math.sqrt(vj[i + 1] ** 2 + 2 * p.accel * p.length))
    for i, p in enumerate(pieces):
        p.v0, p.v1 = float(vj[i]), float(vj[i + 1])


def _profile(p: _Piece) -> tuple[float, float, float, float]:
    """``(peak speed, t_accel, t_cruise, t_decel)`` of a piece's trapezoid."""
    if p.geom is None:
        return 0.0, 0.0, p.hold, 0.0
    a, v0, v1, vm, length = p.accel, p.v0, p.v1, p.vmax, p.length
    d_acc = (vm * vm - v0 * v0) / (2 * a)
    d_dec = (vm * vm - v1 * v1) / (2 * a)
    if d_acc + d_dec <= length:
        return vm, (vm - v0) / a, (length - d_acc - d_dec) / vm, (vm - v1) / a
    vp = math.sqrt(max((2 * a * length + v0 * v0 + v1 * v1) / 2, max(v0, v1) ** 2))
    return vp, (vp - v0) / a, 0.0, (vp - v1) / a


def _sample(pieces: list[_Piece], fs: float, settle: float, path: Toolpath) -> Trajectory:
    profiles = [_profile(p) for p in pieces]
    durations = np.array([ta + tc + td for _, ta, tc, td in profiles])
    starts = np.r_[0.0, np.cumsum(durations)]
    total = float(starts[-1])
    n = math.ceil((total + settle) * fs - 1e-9) + 1  # the last sample at or after the end
    if n > MAX_SAMPLES:
        raise InputError(
            f"{path.source}: {total:.4g} s of motion at {fs:g} Hz is {n:.3g} samples, more "
            f"than {MAX_SAMPLES:.3g}; lower the sample rate or shorten the program."
        )
    t = np.arange(n) / fs
    pose = np.zeros((n, 3))
    speed = np.zeros(n)
    line = np.zeros(n, dtype=np.int64)
    cutting = np.zeros(n, dtype=np.bool_)
    last = np.asarray(path.start, dtype=float)
    pose[:, :2] = last
    idx = np.searchsorted(starts, t, side="right") - 1  # sorted: each piece a slice
    bounds = np.searchsorted(idx, np.arange(len(pieces) + 1))
    for i, (p, (vp, ta, tc, _)) in enumerate(zip(pieces, profiles, strict=True)):
        sel = slice(int(bounds[i]), int(bounds[i + 1]))
        if p.geom is None:
            pose[sel, :2] = last
            line[sel] = p.line
            continue
        tau = t[sel] - starts[i]
        a = p.accel
        s = np.where(
            tau < ta,
            p.v0 * tau + 0.5 * a * tau**2,
            np.where(
                tau < ta + tc,
                p.v0 * ta + 0.5 * a * ta**2 + vp * (tau - ta),
                0.0,
            ),
        )
        dec = tau >= ta + tc
        s0 = p.v0 * ta + 0.5 * a * ta**2 + vp * tc
        td_ = tau[dec] - ta - tc
        s[dec] = s0 + vp * td_ - 0.5 * a * td_**2
        v = np.where(tau < ta, p.v0 + a * tau, np.where(tau < ta + tc, vp, 0.0))
        v[dec] = vp - a * td_
        s = np.clip(s, 0.0, p.length)
        pose[sel, :2] = p.geom.point(s)
        speed[sel] = np.maximum(v, 0.0)
        line[sel] = p.line
        cutting[sel] = p.cutting
        last = np.asarray(p.geom.end, dtype=float)
    after = t >= total
    pose[after, :2] = last
    speed[after] = 0.0
    line[after] = 0
    cutting[after] = False
    length = float(sum(p.length for p in pieces))
    return Trajectory(t, pose, speed, line, cutting, length, total, path.source, path.notes)
