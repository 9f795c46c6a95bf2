"""Forces and stiffness between axially magnetised cylinders, from magnet geometry.

For two coaxial-axis cylinders (polarisations ``J1, J2``, radii ``a, b``, heights
``h1, h2``, face gap ``g``, lateral offset ``s``) with
``E(k) = exp(-k g) (1 - exp(-k h1)) (1 - exp(-k h2))`` and ``c = pi J1 J2 a b / mu0``:

    F_z(s)  = c Int J1(ka) J1(kb) J0(ks) E(k) dk/k      (attraction)
    f(s)    = c Int J1(ka) J1(kb) J1(ks) E(k) dk/k      (lateral restoring force)
    K_r     = (c/2) Int J1(ka) J1(kb) E(k) dk           (lateral stiffness at s = 0)

(Vokoun et al. 2009, JMMM 321:3758, for equal magnets). Every pair of a layout is summed;
the integrals share one composite Gauss-Legendre grid in ``k``, so all gaps and pair
distances are matrix products.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from ..results import Result
from ._pair import MAX_PANELS, pair_integrals
from .layout import MU0, MagnetLayout

__all__ = ["MagnetForces", "magnet_forces"]


@dataclass(frozen=True)
class MagnetForces(Result):
    """Forces and stiffness on the slave at each gap, SI.

    Attributes
    ----------
    gaps : ndarray, shape (n,)
        Module-to-module gap (panel plus pads) in m.
    offset : ndarray, shape (2,)
        In-plane displacement of the slave from alignment, m.
    axial_force : ndarray
        Attraction ``F_z`` in N.
    lateral_force : ndarray, shape (n, 2)
        In-plane force on the slave in N (restoring: opposite to the offset).
    stiffness : ndarray, shape (n, 3, 3)
        In-plane stiffness matrix for (x, y, rotation about the slave's centre):
        N/m, N/rad and N m/rad.
    axial_stiffness : ndarray
        ``dF_z/dg`` in N/m (negative: the axial direction is unstable, Earnshaw).
    """

    gaps: NDArray[np.float64]
    offset: NDArray[np.float64]
    axial_force: NDArray[np.float64]
    lateral_force: NDArray[np.float64]
    stiffness: NDArray[np.float64]
    axial_stiffness: NDArray[np.float64]
    layout: MagnetLayout = field(repr=False)

    @property
    def lateral_stiffness(self) -> NDArray[np.float64]:
        """Lateral stiffness ``K_xx`` in N/m (along the offset, or x at no offset)."""
        u = self._direction()
        return np.einsum("i,nij,j->n", u, self.stiffness[:, :2, :2], u)

    @property
    def rotational_stiffness(self) -> NDArray[np.float64]:
        """Stiffness against rotation about the slave's centre (the cutter axis), N m/rad."""
        return self.stiffness[:, 2, 2]

    @property
    def restoring_force(self) -> NDArray[np.float64]:
        """Lateral force component back toward alignment, N (positive restores)."""
        return -self.lateral_force @ self._direction()

    def _direction(self) -> NDArray[np.float64]:
        n = float(np.hypot(*self.offset))
        return self.offset / n if n > 0 else np.array([1.0, 0.0])

    def _columns(self) -> dict[str, object]:
        return {
            "gap": self.gaps,
            "axial_force": self.axial_force,
            "lateral_force_x": self.lateral_force[:, 0],
            "lateral_force_y": self.lateral_force[:, 1],
            "lateral_stiffness": self.lateral_stiffness,
            "rotational_stiffness": self.rotational_stiffness,
            "axial_stiffness": self.axial_stiffness,
        }

    def _draw(self, ax: Any) -> None:
        from .plotting import draw_forces

        draw_forces(self, ax)

    def as_dict(self) -> dict[str, object]:
        """JSON-ready dict in SI (``magclamp magnets --json``)."""
        d: dict[str, object] = {
            "layout": self.layout.name,
            "gaps": self.gaps.tolist(),
            "axial_force": self.axial_force.tolist(),
            "lateral_stiffness": self.lateral_stiffness.tolist(),
        }
        if np.any(self.offset != 0):
            d["offset"] = self.offset.tolist()
            d["lateral_force"] = self.restoring_force.tolist()
        if self.layout.name != "pair":
            d["rotational_stiffness"] = self.rotational_stiffness.tolist()
        return d


def _check_offset_reach(
    layout: MagnetLayout, face: float, offset: float, reach: float, refine: float
) -> None:
    """Refuse an offset beyond what the pair integrals' quadrature resolves at this gap.

    The integrands oscillate with period ``2 pi / (a + b + s)`` in ``k`` up to ``40 / face``;
    past :data:`~magclamp.magnets._pair.MAX_PANELS` panels the offset, not the magnets, is
    what is out of range (the force there is nil, but it is not computed as such).
    """
    size = max(m.diameter for m in [*layout.master, *layout.slave])
    panels = 40.0 / face * (size + reach) / (2 * math.pi) * refine
    if offset > 0 and panels > MAX_PANELS:
        furthest = MAX_PANELS * 2 * math.pi * face / (40.0 * refine) - size - (reach - offset)
        raise InputError(
            f"`offset`: {offset:g} m is beyond the {max(furthest, 0.0):.3g} m that the force "
            f"integrals reach at a {face * 1e3:g} mm face gap (the slave would be far outside "
            "the master's field); check its unit."
        )


def magnet_forces(
    layout: MagnetLayout,
    gaps: ArrayLike,
    offset: Sequence[float] | float = 0.0,
    *,
    refine: float = 1.0,
) -> MagnetForces:
    """Axial and lateral forces and the in-plane stiffness of the slave at each gap.

    Parameters
    ----------
    layout : MagnetLayout
        Master and slave magnets.
    gaps : array_like
        Module-to-module gaps in m, > 0 (the magnet faces are ``gap + recess`` apart).
    offset : float or (float, float)
        In-plane displacement of the slave in m (a float is along x).
    refine : float
        Quadrature panels (16 nodes each) per shortest oscillation period; 1 is
        converged to ~1e-15 (4 changes the results by 2e-15).

    Returns
    -------
    MagnetForces

    Notes
    -----
    Each master-slave pair contributes ``F_z(s)``, the restoring force ``-f(s) d/s``
    and the stiffness tensor ``f'(s) dd^T/s^2 + (f(s)/s)(I - dd^T/s^2)`` at its axis
    offset ``d``; rotation about the slave's centre adds, per slave magnet at ``p``,
    ``(Jp)^T K (Jp) - f(s) d.p/s`` (``J`` the quarter turn). The integrals use one
    composite Gauss-Legendre grid up to ``k = 40 / g_min`` with panels of a tenth of the
    shortest oscillation period, accurate to ~1e-10.

    Examples
    --------
    >>> f = magnet_forces(MagnetLayout.pair(12.7e-3, 12.7e-3, 1.3), [5e-3, 7e-3])
    >>> [round(float(x), 2) for x in f.axial_force], [round(x) for x in f.lateral_stiffness]
    ([17.58, 11.59], [1922, 1153])
    """
    g = np.atleast_1d(np.asarray(gaps, dtype=float))
    if g.ndim != 1 or g.size == 0 or not np.isfinite(g).all() or (g <= 0).any():
        raise InputError("`gaps` must be one or more finite gaps > 0 m.")
    if isinstance(offset, int | float):
        off = np.array([float(offset), 0.0])
    else:
        off = np.asarray(offset, dtype=float)
    if off.shape != (2,) or not np.isfinite(off).all():
        raise InputError("`offset` must be a distance in m or an (x, y) pair.")
    faces = g + layout.recess
    pm = np.array([m.position for m in layout.master])
    ps = np.array([m.position for m in layout.slave]) + off
    d = ps[None, :, :] - pm[:, None, :]  # (master, slave, 2)
    s = np.hypot(d[..., 0], d[..., 1])
    _check_offset_reach(layout, float(faces.min()), float(np.hypot(*off)), float(s.max()), refine)
    # distinct magnet geometries and distances share their integrals
    keys: dict[tuple[float, ...], int] = {}
    idx = np.empty(s.shape, dtype=int)
    for i, mm in enumerate(layout.master):
        for j, ms in enumerate(layout.slave):
            sij = round(float(s[i, j]), 12)
            key = (mm.diameter / 2, ms.diameter / 2, mm.height, ms.height, sij)
            idx[i, j] = keys.setdefault(key, len(keys))
    geo = np.array(list(keys))  # (u, 5): radii, heights, distance
    a, b, h1, h2, su = (geo[:, i] for i in range(5))
    i_fz, i_f, i_fs, i_df, i_dz = pair_integrals(a, b, h1, h2, su, faces, refine=refine)
    jj = np.array(
        [
            [mm.polarization * mm.polarity * ms.polarization * ms.polarity for ms in layout.slave]
            for mm in layout.master
        ]
    )
    cpair = (
        math.pi
        * jj
        * np.array(
            [[mm.diameter * ms.diameter / 4 for ms in layout.slave] for mm in layout.master]
        )
        / MU0
    )  # (M, S)

    def per_pair(arr: np.ndarray) -> np.ndarray:
        return arr[:, idx] * cpair[None]  # (G, M, S)

    fz, fmag, fs_, df, dz = (per_pair(x) for x in (i_fz, i_f, i_fs, i_df, i_dz))
    with np.errstate(invalid="ignore", divide="ignore"):
        dhat = np.where(s[..., None] > 0, d / s[..., None], 0.0)  # (M, S, 2)
    lateral = -np.einsum("gms,msi->gi", fmag, dhat)
    eye = np.eye(2)
    dd = np.einsum("msi,msj->msij", dhat, dhat)
    kt = df[..., None, None] * dd[None] + fs_[..., None, None] * (eye - dd)[None]
    kt = np.where((s == 0)[None, :, :, None, None], df[..., None, None] * eye, kt)
    rot = np.array([[0.0, -1.0], [1.0, 0.0]])
    jp = (rot @ (ps - off).T).T  # (S, 2): d(offset of pair)/d(theta)
    k3 = np.zeros((g.size, 3, 3))
    k3[:, :2, :2] = kt.sum(axis=(1, 2))
    cross = np.einsum("gmsij,sj->gi", kt, jp)
    k3[:, :2, 2] = cross
    k3[:, 2, :2] = cross
    k3[:, 2, 2] = np.einsum("si,gmsij,sj->g", jp, kt, jp) - np.einsum(
        "gms,msi,si->g", fmag, dhat, ps - off
    )
    return MagnetForces(g, off, fz.sum(axis=(1, 2)), lateral, k3, dz.sum(axis=(1, 2)), layout)
