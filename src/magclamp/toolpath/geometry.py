"""The geometry of a toolpath: straight moves, arcs, dwells, in SI, with their source line.

Every reader (G-code, polylines, robot segment lists, pockets) produces a :class:`Toolpath`;
the time law (:mod:`magclamp.toolpath.timelaw`) turns it into a sampled master pose.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError

__all__ = ["MAX_EXTENT", "Arc", "Dwell", "Line", "Move", "Toolpath"]

#: Largest coordinate or move a path may have, m: beyond it the units are surely wrong.
MAX_EXTENT = 100.0


@dataclass(frozen=True)
class Line:
    """A straight move in the plane (``z`` may change too), m.

    ``feed`` in m/s, or None for a rapid (G0) at the rapid rate.
    """

    start: tuple[float, float]
    end: tuple[float, float]
    feed: float | None
    line: int = 0
    dz: float = 0.0

    @property
    def length(self) -> float:
        """In-plane length, m."""
        return math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1])

    def direction(self, at_end: bool = False) -> NDArray[np.float64]:
        """Unit tangent (the same at both ends).

        Parameters
        ----------
        at_end : bool
            Unused (a line's tangent is constant); as :meth:`Arc.direction`.
        """
        d = np.subtract(self.end, self.start)
        n = float(np.hypot(*d))
        return d / n if n > 0 else np.zeros(2)

    def point(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Points at arc lengths ``s`` from the start, shape (k, 2).

        Parameters
        ----------
        s : ndarray
            Distances from the start, m.
        """
        u = self.direction()
        return np.asarray(self.start) + s[:, None] * u[None, :]


@dataclass(frozen=True)
class Arc:
    """A circular arc in the plane: ``ccw`` for G3, clockwise for G2, m.

    ``sweep`` is the signed angle swept (rad, positive counter-clockwise), so full circles
    and arcs beyond 180 deg are unambiguous.
    """

    start: tuple[float, float]
    end: tuple[float, float]
    center: tuple[float, float]
    sweep: float
    feed: float | None
    line: int = 0
    dz: float = 0.0

    @property
    def radius(self) -> float:
        """Radius at the start, m (the smaller of the two where they differ)."""
        r0 = math.hypot(self.start[0] - self.center[0], self.start[1] - self.center[1])
        return min(r0, self.end_radius)

    @property
    def start_radius(self) -> float:
        """Distance of the start from the centre, m."""
        return math.hypot(self.start[0] - self.center[0], self.start[1] - self.center[1])

    @property
    def end_radius(self) -> float:
        """Distance of the end from the centre, m (within grbl's tolerance of the start's)."""
        return math.hypot(self.end[0] - self.center[0], self.end[1] - self.center[1])

    @property
    def length(self) -> float:
        """Arc length, m (the radius blended linearly from start to end, as LinuxCNC)."""
        return abs(self.sweep) * 0.5 * (self.start_radius + self.end_radius)

    def _angle0(self) -> float:
        return math.atan2(self.start[1] - self.center[1], self.start[0] - self.center[0])

    def direction(self, at_end: bool = False) -> NDArray[np.float64]:
        """Unit tangent at the start (or the end).

        Parameters
        ----------
        at_end : bool
            The tangent at the end instead of the start.
        """
        a = self._angle0() + (self.sweep if at_end else 0.0)
        sgn = 1.0 if self.sweep > 0 else -1.0
        return sgn * np.array([-math.sin(a), math.cos(a)])

    def point(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Points at arc lengths ``s`` from the start, shape (k, 2).

        Parameters
        ----------
        s : ndarray
            Arc lengths from the start, m.
        """
        r0, r1 = self.start_radius, self.end_radius
        length = self.length
        f = np.asarray(s, dtype=float) / length if length > 0 else np.zeros_like(s)
        a = self._angle0() + self.sweep * f
        r = r0 + (r1 - r0) * f  # ends where programmed, not on the start's circle
        return np.column_stack([self.center[0] + r * np.cos(a), self.center[1] + r * np.sin(a)])


@dataclass(frozen=True)
class Dwell:
    """Time spent in place: a G4 dwell, or a Z-only move (``dz`` at ``feed``)."""

    at: tuple[float, float]
    seconds: float = 0.0
    line: int = 0
    dz: float = 0.0
    feed: float | None = None

    @property
    def length(self) -> float:
        """No in-plane length."""
        return 0.0


Move = Line | Arc | Dwell


@dataclass(frozen=True)
class Toolpath:
    """A program's moves in order, SI, each with the source line it came from.

    Attributes
    ----------
    moves : tuple of Line, Arc, Dwell
    source : str
        File name (or ``<string>``) for messages.
    notes : tuple of str
        What the reader ignored or assumed (M codes, work offsets ...), with line numbers.
    dialect : str, optional
        The G-code dialect it was read in (None for other sources).
    """

    moves: tuple[Move, ...]
    source: str = "<path>"
    notes: tuple[str, ...] = ()
    dialect: str | None = None

    def __post_init__(self) -> None:
        if not any(isinstance(m, Line | Arc) and m.length > 0 for m in self.moves):
            raise InputError(f"{self.source}: the program has no move in the plane.")
        for m in self.moves:
            pts = [m.at] if isinstance(m, Dwell) else [m.start, m.end]
            if any(not math.isfinite(c) or abs(c) > MAX_EXTENT for p in pts for c in p):
                raise InputError(
                    f"{self.source}:{m.line}: a coordinate beyond {MAX_EXTENT:g} m; "
                    "check the units (G20/G21) and the values."
                )

    def __iter__(self) -> Iterator[Move]:
        return iter(self.moves)

    def __len__(self) -> int:
        return len(self.moves)

    @property
    def length(self) -> float:
        """In-plane path length, m."""
        return float(sum(m.length for m in self.moves))

    @property
    def cutting_length(self) -> float:
        """In-plane length of the feed moves (not rapids), m."""
        return float(sum(m.length for m in self.moves if not isinstance(m, Dwell) and m.feed))

    @property
    def start(self) -> tuple[float, float]:
        """Where the path begins."""
        m = self.moves[0]
        return m.at if isinstance(m, Dwell) else m.start

    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the sampled path, m."""
        pts = np.vstack([self.sample(m) for m in self.moves])
        return (
            float(pts[:, 0].min()),
            float(pts[:, 1].min()),
            float(pts[:, 0].max()),
            float(pts[:, 1].max()),
        )

    @staticmethod
    def sample(m: Move, n: int = 33) -> NDArray[np.float64]:
        """``n`` points along one move (its one point for a dwell).

        Parameters
        ----------
        m : Line, Arc or Dwell
            The move.
        n : int
            Points.
        """
        if isinstance(m, Dwell):
            return np.array([m.at])
        return m.point(np.linspace(0.0, m.length, n))

    def with_feed(self, feed: float, rapid: float | None = None) -> Toolpath:
        """The same path with every feed move at ``feed`` m/s (and rapids at ``rapid``).

        Parameters
        ----------
        feed : float
            m/s for every feed move.
        rapid : float, optional
            m/s for the rapids (default: keep them rapid).
        """
        out: list[Move] = []
        for m in self.moves:
            if isinstance(m, Line | Arc):
                f = feed if m.feed is not None else rapid
                out.append(_replace_feed(m, f))
            elif m.dz != 0.0:
                out.append(Dwell(m.at, m.seconds, m.line, m.dz, feed))
            else:
                out.append(m)
        return Toolpath(tuple(out), self.source, self.notes)

    @classmethod
    def polyline(
        cls,
        points: ArrayLike,
        feed: ArrayLike,
        *,
        source: str = "<polyline>",
    ) -> Toolpath:
        """Straight moves through ``points`` (m) at ``feed`` (m/s, one or one per move).

        Parameters
        ----------
        points : array_like, shape (k, 2)
            m.
        feed : float or array_like
            m/s, one or one per move.
        source : str
            Name for messages.
        """
        p = np.asarray(points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 2 or not np.isfinite(p).all():
            raise InputError(f"{source}: a polyline needs two or more finite (x, y) points.")
        feeds = np.broadcast_to(np.asarray(feed, dtype=float), (p.shape[0] - 1,))
        if not np.isfinite(feeds).all() or (feeds <= 0).any():
            raise InputError(f"{source}: every feed must be > 0 m/s.")
        moves: list[Move] = [
            Line((p[i, 0], p[i, 1]), (p[i + 1, 0], p[i + 1, 1]), float(feeds[i]), i + 2)
            for i in range(p.shape[0] - 1)
            if np.any(p[i + 1] != p[i])
        ]
        return cls(tuple(moves), source)


def _replace_feed(m: Line | Arc, feed: float | None) -> Line | Arc:
    if isinstance(m, Line):
        return Line(m.start, m.end, feed, m.line, m.dz)
    return Arc(m.start, m.end, m.center, m.sweep, feed, m.line, m.dz)
