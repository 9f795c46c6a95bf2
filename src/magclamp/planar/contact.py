"""Limit surfaces of planar sliding with dry friction, for any rigid object on a plane.

Two questions of planar pushing and sliding (Goyal, Ruina & Papadopoulos, Wear 1991;
Howe & Cutkosky, IJRR 1996), answered for a uniform disc, an annulus, point supports
with their shares of the load, and the ellipsoidal approximation:

- :func:`friction_wrench`: the kinetic friction wrench ``(F_x, F_y, M_z)`` (N, N, N m,
  moment about the contact's centre) that opposes a sliding twist ``(v_x, v_y, omega)``;
- :func:`sliding_twist`: the twist direction a quasi-static applied wrench produces, the
  normal of the kinetic limit surface where the ray through the wrench meets it (zero
  strictly inside the static surface; on a flat facet of point supports, rotation about
  one support, the facet's normal).

Both take rows (shape (3,) or (n, 3)); :class:`~magclamp.planar.PlanarParameters` offers
them for its own contact as methods. The disc and the annulus use the closed forms of the
planar notes (section 2) in a form without cancellation; point supports the exact sum.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_scalar
from ..errors import InputError, ParameterError
from . import _limit

__all__ = ["friction_wrench", "sliding_twist"]

_KINDS = {"disc": _limit.DISC, "annulus": _limit.ANNULUS, "ellipsoid": _limit.ELLIPSOID}
#: Iterations of the point supports' smooth solve (Newton on the KKT conditions).
_MAX_NEWTON = 100


def _rows(name: str, a: ArrayLike) -> tuple[NDArray[np.float64], bool]:
    arr = np.asarray(a, dtype=float)
    single = arr.ndim == 1
    arr = np.atleast_2d(arr)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InputError(f"`{name}` must have shape (3,) or (n, 3); got {np.shape(a)}.")
    if not np.isfinite(arr).all():
        raise InputError(f"`{name}` must be finite.")
    return arr, single


def _supports(
    pads: Sequence[tuple[float, float]] | ArrayLike, pad_shares: ArrayLike | None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    xy = np.asarray(pads, dtype=float)
    if xy.ndim != 2 or xy.shape[1] != 2 or xy.shape[0] < 1 or not np.isfinite(xy).all():
        raise ParameterError(f"`pads` must be finite (x, y) positions in m; got {pads!r}.")
    if pad_shares is None:
        shares = np.full(xy.shape[0], 1.0 / xy.shape[0])
    else:
        shares = np.asarray(pad_shares, dtype=float)
        if shares.shape != (xy.shape[0],) or not np.isfinite(shares).all() or (shares <= 0).any():
            raise ParameterError("`pad_shares` must give one share > 0 per pad.")
        shares = shares / shares.sum()
    return xy, shares


def _check(
    contact: str,
    friction_force: float,
    contact_radius: float | None,
    inner_radius: float,
    pads: ArrayLike | None,
) -> float:
    check_scalar("friction_force", friction_force, "N", ge=0.0)
    if contact == "pads":
        if pads is None:
            raise ParameterError("contact='pads' needs `pads`: their (x, y) positions in m.")
        return 0.0
    if contact not in _KINDS:
        raise ParameterError(
            f"`contact` must be one of disc, annulus, pads, ellipsoid; got {contact!r}."
        )
    if contact_radius is None:
        raise ParameterError(f"contact={contact!r} needs `contact_radius` in m.")
    r = check_scalar("contact_radius", contact_radius, "m", gt=0.0)
    ri = check_scalar("inner_radius", inner_radius, "m", ge=0.0)
    if ri >= r:
        raise ParameterError(f"`inner_radius` must be < `contact_radius` ({r!r} m); got {ri!r}.")
    return ri / r


def friction_wrench(
    twist: ArrayLike,
    *,
    contact: str = "disc",
    friction_force: float = 1.0,
    contact_radius: float | None = None,
    inner_radius: float = 0.0,
    pads: ArrayLike | None = None,
    pad_shares: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """The kinetic friction wrench opposing a sliding twist.

    Parameters
    ----------
    twist : array_like, shape (3,) or (n, 3)
        ``(v_x, v_y, omega)`` of the contact's centre, m/s and rad/s.
    contact : {"disc", "annulus", "pads", "ellipsoid"}
        A uniform pressure disc or annulus, point supports, or the ellipsoid
        ``(F/(mu N))^2 + (M/M_max)^2 = 1`` with the disc's ``M_max``.
    friction_force : float
        ``mu N`` in N, >= 0.
    contact_radius : float, optional
        Outer radius in m (disc, annulus, ellipsoid).
    inner_radius : float
        The annulus's inner radius in m.
    pads : array_like, shape (p, 2), optional
        Support positions in m in the contact's frame (``contact="pads"``).
    pad_shares : array_like, shape (p,), optional
        Each support's share of the normal load (normalised; default equal).

    Returns
    -------
    ndarray, shape (3,) or (n, 3)
        ``(F_x, F_y, M_z)`` in N, N, N m, the moment about the contact's centre. Zero at
        rest (where friction is set-valued); a point support at rest contributes zero.

    Examples
    --------
    >>> w = friction_wrench([0.0, 0.0, 2.0], friction_force=10.0, contact_radius=0.05)
    >>> w.round(6).tolist()  # pure spin: M = 2/3 mu N R, against omega
    [0.0, 0.0, -0.333333]
    """
    tw, single = _rows("twist", twist)
    ratio = _check(contact, friction_force, contact_radius, inner_radius, pads)
    fn = float(friction_force)
    out = np.zeros_like(tw)
    big = np.abs(tw).max(axis=1, keepdims=True)
    tw = np.where(big > 0, tw / np.where(big > 0, big, 1.0), 0.0)  # degree 0 in the twist
    if contact == "pads":
        xy, shares = _supports(pads, pad_shares)  # type: ignore[arg-type]
        for i in range(xy.shape[0]):
            vx = tw[:, 0] - tw[:, 2] * xy[i, 1]
            vy = tw[:, 1] + tw[:, 2] * xy[i, 0]
            s = np.hypot(vx, vy)
            with np.errstate(invalid="ignore", divide="ignore"):
                fx = np.where(s > 0, -shares[i] * fn * vx / s, 0.0)
                fy = np.where(s > 0, -shares[i] * fn * vy / s, 0.0)
            out[:, 0] += fx
            out[:, 1] += fy
            out[:, 2] += xy[i, 0] * fy - xy[i, 1] * fx
        return out[0] if single else out
    r = float(contact_radius)  # type: ignore[arg-type]
    kind = _KINDS[contact]
    for k, (vx, vy, om) in enumerate(tw):
        v = math.hypot(vx, vy)
        w = abs(om) * r
        if v == 0.0 and w == 0.0:
            continue
        f, m = _limit.ls_point(kind, v / w if w > 1e-300 * v else 1e308, ratio, 2.0 / 3.0)
        if v > 0.0:
            out[k, 0], out[k, 1] = -fn * f * vx / v, -fn * f * vy / v
        out[k, 2] = -math.copysign(fn * r * m, om) if om != 0.0 else 0.0
    return out[0] if single else out


def sliding_twist(
    wrench: ArrayLike,
    *,
    contact: str = "disc",
    friction_force: float = 1.0,
    static_friction_force: float | None = None,
    contact_radius: float | None = None,
    inner_radius: float = 0.0,
    pads: ArrayLike | None = None,
    pad_shares: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """The sliding twist direction a quasi-static applied wrench produces.

    Parameters
    ----------
    wrench : array_like, shape (3,) or (n, 3)
        Applied ``(F_x, F_y, M_z)`` in N, N, N m, the moment about the contact's centre.
    contact, friction_force, contact_radius, inner_radius, pads, pad_shares
        As :func:`friction_wrench`.
    static_friction_force : float, optional
        ``mu_s N`` in N (default the kinetic one): wrenches strictly inside the static
        surface give no motion.

    Returns
    -------
    ndarray, shape (3,) or (n, 3)
        ``(v_x, v_y, omega)`` with ``v_x^2 + v_y^2 + (omega R)^2 = 1``, ``R`` the contact
        radius (for supports: the largest distance of a support from the centre); zeros
        for a wrench strictly inside the static surface.

    Notes
    -----
    The twist is the normal of the kinetic limit surface where the ray through the
    wrench meets it (maximum dissipation), so only the wrench's direction matters once
    it is on or outside the surface. Isotropic pads: force along the wrench's force,
    rotation with its moment, ``|v| / (|omega| R)`` where the ray meets the closed-form
    curve (bisection). Point supports: on a facet (rotation about support ``j``) the ray
    meets it where ``lam w = W_j + c_j B_j^T d``, ``|d| <= 1``; otherwise Newton on the
    conditions ``grad D(t) = mu w``, ``w . t = 1`` of ``D(t) = sum c_i |v_i(t)|``.

    Examples
    --------
    >>> t = sliding_twist([5.0, 0.0, 0.0], friction_force=4.0, contact_radius=0.05)
    >>> t.tolist()  # a pure force beyond mu N: pure translation along it
    [1.0, 0.0, 0.0]
    """
    wr, single = _rows("wrench", wrench)
    ratio = _check(contact, friction_force, contact_radius, inner_radius, pads)
    fk = float(friction_force)
    fs = fk if static_friction_force is None else float(static_friction_force)
    check_scalar("static_friction_force", fs, "N", ge=fk)
    if not 1e-150 < fk < 1e150:
        raise ParameterError(
            f"`friction_force` must be > 0 N (below 1e150) for a sliding direction; got {fk!r}."
        )
    # a wrench far beyond the surface shortened along its own ray, then in units of mu N
    big = np.abs(wr).max(axis=1, keepdims=True)
    far = big > 1e100 * fk
    shrink = np.where(far, (1e100 * fk) / np.where(far, big, 1.0), 1.0)
    wr = wr * shrink / fk
    fs, fk = fs / fk, 1.0
    if contact == "pads":
        xy, shares = _supports(pads, pad_shares)  # type: ignore[arg-type]
        out = np.array([_pads_twist(w, xy, shares * fk, fs / fk) for w in wr])
    else:
        r = float(contact_radius)  # type: ignore[arg-type]
        kind = _KINDS[contact]
        out = np.array([_isotropic_twist(w, kind, fk, fs, r, ratio) for w in wr])
    return out[0] if single else out


def _isotropic_twist(
    w: NDArray[np.float64], kind: int, fk: float, fs: float, r: float, ratio: float
) -> NDArray[np.float64]:
    f = math.hypot(w[0], w[1])
    mz = abs(w[2])
    if f == 0.0 and mz == 0.0:
        return np.zeros(3)
    if _limit.inside_ls(kind, f, mz, fs * (1.0 - 1e-12), r, ratio, 2.0 / 3.0):
        return np.zeros(3)  # strictly inside the static surface
    if mz == 0.0:
        return np.array([w[0] / f, w[1] / f, 0.0])
    if f == 0.0:
        return np.array([0.0, 0.0, math.copysign(1.0 / r, w[2])])
    s = _limit.exact_ray(kind, f, mz, r, ratio, 2.0 / 3.0)  # where the ray meets the curve
    nv, nw = s, 1.0 - s  # |v| : |omega| R = eps : 1 = s : (1 - s)
    norm = math.hypot(nv, nw)
    return np.array(
        [nv / norm * w[0] / f, nv / norm * w[1] / f, math.copysign(nw / norm / r, w[2])]
    )


def _kkt(
    t: NDArray[np.float64],
    xy: NDArray[np.float64],
    c: NDArray[np.float64],
    wn: NDArray[np.float64],
) -> tuple[NDArray[np.float64] | None, NDArray[np.float64]]:
    """Residual ``grad D(t) - mu wn`` (``mu`` its best fit) and ``D``'s Hessian at ``t``."""
    g = np.zeros(3)
    h = np.zeros((3, 3))
    for i in range(xy.shape[0]):
        b = np.array([[1.0, 0.0, -xy[i, 1]], [0.0, 1.0, xy[i, 0]]])
        v = b @ t
        s = float(np.linalg.norm(v))
        if s == 0.0:
            return None, h  # a support at rest: a facet, not the smooth part
        nv = v / s
        g += c[i] * b.T @ nv
        h += c[i] / s * b.T @ (np.eye(2) - np.outer(nv, nv)) @ b
    mu = (g @ wn) / (wn @ wn)
    return g - mu * wn, h


def _pads_twist(
    w: NDArray[np.float64], xy: NDArray[np.float64], c: NDArray[np.float64], static: float
) -> NDArray[np.float64]:
    """Point supports: the normal of the kinetic surface on the ray through ``w``."""
    from ._pads import pads_step

    reach = float(np.max(np.hypot(xy[:, 0], xy[:, 1]))) or 1e-3
    if not w.any():
        return np.zeros(3)
    pad = np.zeros((xy.shape[0], 9))
    pad[:, 3], pad[:, 4], pad[:, 5] = xy[:, 0], xy[:, 1], c * static
    held = pads_step(w[0], w[1], w[2], 1.0, 1.0, 1.0, pad, 200, np.zeros(4))
    if held[:3] == (0.0, 0.0, 0.0):  # inside the static surface (or on it: see below)
        wo = w * (1.0 + 1e-12)
        on = pads_step(wo[0], wo[1], wo[2], 1.0, 1.0, 1.0, pad, 200, np.zeros(4))
        if on[:3] == (0.0, 0.0, 0.0):
            return np.zeros(3)
    wn = w / np.linalg.norm(w)

    def unit(t: NDArray[np.float64]) -> NDArray[np.float64]:
        return t / math.sqrt(t[0] ** 2 + t[1] ** 2 + (t[2] * reach) ** 2)

    n = xy.shape[0]
    for j in range(n):  # facets: rotation about support j, either sense
        for sense in (1.0, -1.0):
            t = sense * np.array([xy[j, 1], -xy[j, 0], 1.0])
            w0 = np.zeros(3)
            for i in range(n):
                if i == j:
                    continue
                v = np.array([t[0] - t[2] * xy[i, 1], t[1] + t[2] * xy[i, 0]])
                u = c[i] * v / np.linalg.norm(v)
                w0 += [u[0], u[1], xy[i, 0] * u[1] - xy[i, 1] * u[0]]
            a = np.column_stack(
                [
                    wn,
                    -c[j] * np.array([1.0, 0.0, -xy[j, 1]]),
                    -c[j] * np.array([0.0, 1.0, xy[j, 0]]),
                ]
            )
            try:
                lam, dx, dy = np.linalg.solve(a, w0)
            except np.linalg.LinAlgError:
                continue
            if lam > 0.0 and math.hypot(dx, dy) <= 1.0 + 1e-12:
                return unit(t)
    # smooth part: grad D(t) = mu wn with wn . t = 1 (Newton on the KKT conditions,
    # backtracking on the residual, t kept on the constraint)
    t = np.array([wn[0], wn[1], wn[2] / reach**2])
    t /= wn @ t
    res_t, h = _kkt(t, xy, c, wn)
    for _ in range(_MAX_NEWTON):
        if res_t is None:
            break
        if np.linalg.norm(res_t) <= 1e-13 * c.sum():
            return unit(t)
        kkt = np.block([[h, -wn[:, None]], [wn[None, :], np.zeros((1, 1))]])
        try:
            step = np.linalg.solve(kkt, np.r_[-res_t, 0.0])[:3]
        except np.linalg.LinAlgError:
            break
        lam = 1.0
        for _ in range(40):
            cand = t + lam * step
            if wn @ cand > 0.0:
                cand = cand / (wn @ cand)
                r_c, h_c = _kkt(cand, xy, c, wn)
                if r_c is not None and np.linalg.norm(r_c) < np.linalg.norm(res_t):
                    t, res_t, h = cand, r_c, h_c
                    break
            lam *= 0.5
        else:
            break
    raise InputError(
        "the sliding twist of these supports did not converge for the wrench "
        f"{w.tolist()} (a support nearly at rest?)"
    )
