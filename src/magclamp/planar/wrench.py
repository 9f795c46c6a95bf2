"""The nonlinear magnetic wrench of a layout at one gap: tabulated once, used in the kernel.

Each master-slave pair of axially magnetised cylinders pulls laterally with the force
``f(s)`` of its axis distance ``s`` (Bessel integrals, :mod:`magclamp.magnets.forces`) and
attracts with ``F_z(s)``. The planar kernel sums every pair at its actual offset, so the
wrench saturates and falls as the slave lags and the attraction (and with it the friction
limit) shrinks. The pair profiles are tabulated once per layout and gap on a uniform grid
in ``s`` (force, attraction and their slopes, cubic Hermite; the potential the
force's exact integral).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize

from .._validation import check_scalar
from ..errors import InputError
from ..magnets import MagnetLayout, pair_profiles
from ..magnets.layout import MU0
from . import _magnet_kernels

__all__ = ["MagnetWrench", "WrenchValue"]

#: Largest table a layout may ask for (points per pair type).
MAX_TABLE = 200_000


@dataclass(frozen=True)
class WrenchValue:
    """The magnets' wrench on the slave at one relative pose, SI.

    Attributes
    ----------
    force : ndarray, shape (2,)
        In-plane force on the slave, N.
    torque : float
        Torque on the slave about its centre, N m.
    attraction : float
        Total attraction across the panel ``F_z``, N.
    potential : float
        Magnetic energy relative to alignment, J.
    """

    force: NDArray[np.float64]
    torque: float
    attraction: float
    potential: float


@dataclass(frozen=True)
class MagnetWrench:
    """Tabulated pair profiles of a magnet layout at one gap.

    Build with :meth:`tabulate`. The attributes are the kernel's inputs.

    Attributes
    ----------
    layout : MagnetLayout
    gap : float
        Module-to-module gap in m (the faces are ``gap + recess`` apart).
    spacing : float
        Table step in ``s``, m.
    force, slope, attraction, attraction_slope, potential : ndarray, shape (types, points)
        Per pair type: lateral restoring force ``f(s)`` (N), ``f'(s)`` (N/m), ``F_z(s)``
        (N), ``dF_z/ds`` (N/m) and ``int_0^s f`` (J), at ``s = i * spacing``.
    pair_type : ndarray of int, shape (master, slave)
        The table row of each pair.
    """

    layout: MagnetLayout = field(repr=False)
    gap: float
    spacing: float
    force: NDArray[np.float64] = field(repr=False)
    slope: NDArray[np.float64] = field(repr=False)
    attraction: NDArray[np.float64] = field(repr=False)
    attraction_slope: NDArray[np.float64] = field(repr=False)
    potential: NDArray[np.float64] = field(repr=False)
    pair_type: NDArray[np.int64] = field(repr=False)

    @classmethod
    def tabulate(
        cls, layout: MagnetLayout, gap: float, *, spacing: float | None = None
    ) -> MagnetWrench:
        """Tabulate the pair profiles of ``layout`` at ``gap``.

        Parameters
        ----------
        layout : MagnetLayout
        gap : float
            Module-to-module gap in m, > 0.
        spacing : float, optional
            Table step in m; default a fiftieth of the smallest magnet radius (the
            Hermite interpolant is then within ~1e-7 of the force's peak value).

        Returns
        -------
        MagnetWrench

        Notes
        -----
        The table reaches ``max|p_master| + max|p_slave| + 8 d_max``: every pair distance
        at any rotation and at offsets up to eight magnet diameters; beyond it a pair's
        lateral force is taken as zero.
        """
        g = check_scalar("gap", gap, "m", gt=0.0)
        face = g + layout.recess
        mags = layout.master + layout.slave
        rmin = min(m.diameter for m in mags) / 2
        ds = rmin / 50 if spacing is None else check_scalar("spacing", spacing, "m", gt=0.0)
        reach = (
            max(math.hypot(*m.position) for m in layout.master)
            + max(math.hypot(*m.position) for m in layout.slave)
            + 8 * max(m.diameter for m in mags)
        )
        npt = math.ceil(reach / ds) + 2
        if npt > MAX_TABLE:
            raise InputError(
                f"a wrench table of {npt} points exceeds {MAX_TABLE}; use a coarser `spacing`."
            )
        s = np.arange(npt) * ds
        keys: dict[tuple[float, float, float, float, float], int] = {}
        ptype = np.empty((len(layout.master), len(layout.slave)), dtype=np.int64)
        for i, mm in enumerate(layout.master):
            for j, ms in enumerate(layout.slave):
                c = (
                    math.pi
                    * mm.polarization
                    * mm.polarity
                    * ms.polarization
                    * ms.polarity
                    * mm.diameter
                    * ms.diameter
                    / 4
                    / MU0
                )
                key = (mm.diameter / 2, ms.diameter / 2, mm.height, ms.height, c)
                ptype[i, j] = keys.setdefault(key, len(keys))
        tabs = np.empty((5, len(keys), npt))
        for (a, b, h1, h2, c), row in keys.items():
            fz, dfz, f, df = pair_profiles(a, b, h1, h2, s, face)
            tabs[0, row], tabs[1, row], tabs[2, row], tabs[4, row] = c * f, c * df, c * fz, c * dfz
            cell = ds * (0.5 * (tabs[0, row, :-1] + tabs[0, row, 1:]))
            cell += ds * ds * (tabs[1, row, :-1] - tabs[1, row, 1:]) / 12
            tabs[3, row] = np.r_[0.0, np.cumsum(cell)]
        return cls(layout, g, ds, tabs[0], tabs[1], tabs[2], tabs[4], tabs[3], ptype)

    def attraction_at_alignment(self) -> float:
        """The total attraction across the panel with the modules aligned, N."""
        return float(self.evaluate((0.0, 0.0, 0.0)).attraction)

    def kernel_args(self) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
        """``(pairs, tabs, ds)`` for the compiled kernels (:mod:`._magnet_kernels`)."""
        return self._packed

    @cached_property
    def _packed(self) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
        wm = [m.position for m in self.layout.master]
        ws = [m.position for m in self.layout.slave]
        pairs = np.array(
            [
                (wm[i][0], wm[i][1], ws[j][0], ws[j][1], float(self.pair_type[i, j]))
                for j in range(len(ws))
                for i in range(len(wm))
            ],
            dtype=float,
        )
        tabs = np.ascontiguousarray(
            np.stack(
                [self.force, self.slope, self.attraction, self.attraction_slope, self.potential]
            )
        )
        return pairs, tabs, float(self.spacing)

    def evaluate(self, offset: ArrayLike) -> WrenchValue:
        """The wrench on the slave at ``offset = (x, y, theta)`` from the master (m, rad).

        Parameters
        ----------
        offset : array_like
            ``(x, y[, theta])`` of the slave from the master, m and rad.
        """
        q = np.asarray(offset, dtype=float).ravel()
        if q.size == 2:
            q = np.r_[q, 0.0]
        if q.shape != (3,) or not np.isfinite(q).all():
            raise InputError(f"`offset` must be finite (x, y[, theta]); got {offset!r}.")
        args = self.kernel_args()
        r = _magnet_kernels.magnet_wrench(q[0], q[1], q[2], 0.0, 0.0, 0.0, *args)
        r0 = _magnet_kernels.magnet_wrench(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, *args)
        return WrenchValue(np.array([r[0], r[1]]), float(r[2]), float(r[6]), float(r[7] - r0[7]))

    def restoring_force(self, offsets: ArrayLike, direction: float = 0.0) -> NDArray[np.float64]:
        """Force back toward alignment (N) at translations ``offsets`` (m) along ``direction``.

        Parameters
        ----------
        offsets : array_like
            Translations of the slave, m.
        direction : float
            Their direction in the plane, rad.
        """
        d = np.array([math.cos(direction), math.sin(direction)])
        return np.array([-(self.evaluate(o * d).force @ d) for o in np.atleast_1d(offsets)])

    def restoring_torque(self, angles: ArrayLike) -> NDArray[np.float64]:
        """Torque back toward alignment (N m) at rotations ``angles`` (rad).

        Parameters
        ----------
        angles : array_like
            Rotations of the slave, rad.
        """
        return np.array([-self.evaluate((0.0, 0.0, a)).torque for a in np.atleast_1d(angles)])

    def pull_out_offset(self, directions: int = 12) -> float:
        """The offset (m) of the lateral force's peak, the smallest over directions.

        Parameters
        ----------
        directions : int
            Directions of the offset searched in [0, 180) deg.

        Past it the restoring force falls as the lag grows: the slave is lost. The peak
        along each of ``directions`` directions in [0, 180) deg is bracketed on a grid of
        a tenth of the smallest magnet radius, then refined (bounded Brent).
        """
        step = min(m.diameter for m in self.layout.master + self.layout.slave) / 20
        best = math.inf
        for phi in np.arange(directions) * math.pi / directions:

            def along(o: float, phi: float = float(phi)) -> float:
                return float(self.restoring_force(o, phi)[0])

            best = min(best, self._first_peak(along, step))
        return best

    def skip_angle(self) -> float:
        """The rotation (rad) of the restoring torque's peak: past it the slave skips."""
        return self._first_peak(lambda a: float(self.restoring_torque(a)[0]), math.radians(0.25))

    @staticmethod
    def _first_peak(f: Callable[[float], float], step: float) -> float:
        x = np.arange(1, 4000) * step
        prev = f(x[0])
        for i in range(1, x.size):
            cur = f(x[i])
            if cur < prev:
                lo = x[i - 2] if i >= 2 else 0.0
                res = optimize.minimize_scalar(
                    lambda v: -f(v),
                    bounds=(lo, x[i]),
                    method="bounded",
                    options={"xatol": step * 1e-6},
                )
                return float(res.x)
            prev = cur
        raise InputError("the magnets' restoring force has no peak within reach of the table.")
