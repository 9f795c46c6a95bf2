"""Compiled limit surfaces of isotropic pads: exact closed forms, a table, and two solves.

Pure numba functions of floats and arrays. Friction of an isotropic pad (a uniform disc or
annulus about the slave's centre, or the ellipsoidal approximation) depends on the twist
``(v, omega)`` only through ``eps = |v| / (|omega| R)``, here through
``s = eps / (1 + eps)`` in ``[0, 1]``: the force is ``-mu N F(s) v/|v|`` and the torque
``-mu N R M(s) sign(omega)``.

The disc's closed form (elliptic integrals, :func:`disc_ls`) costs an AGM per call. The
kernel reads it from a cubic spline prepared once (:func:`disc_table`) in the variable
``u = cbrt(2 s - 1)``: the closed form's derivative is log-singular at ``eps = 1``
(``s = 1/2``) and the cube map makes it smooth, so 4096 intervals reproduce the closed
form to 1e-13. Both solves the step needs (where a wrench's ray meets the surface, and the
sliding twist of the maximum-dissipation condition) are monotone equations in ``s``,
solved by bracketed Newton from the previous step's root, falling back to bisection.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numba
import numpy as np
from numpy.typing import NDArray

DISC = 0
ANNULUS = 1
ELLIPSOID = 2
PADS = -1

#: Intervals of the disc table (its error against the closed form is below 1e-13).
TABLE_INTERVALS = 4096
#: Intervals of an annulus table: its inner disc's log-singular point is off the map's
#: cluster, so more of them (3e-9 of the closed form there, measured for R_i/R 0.2-0.8).
ANNULUS_INTERVALS = 16384
#: Iteration cap of the solves (bisection alone needs 53 to reach rounding).
MAX_ITER = 100


@numba.njit(cache=True, error_model="numpy")
def _ellip_ks(m: float) -> tuple[float, float]:
    """``K(m)`` and ``s' = (1 - E/K) - m/2`` for ``0 <= m < 1``, by the AGM.

    ``E = K (1 - m/2 - s')`` with ``s' = sum_{n>=1} 2^(n-1) c_n^2`` a sum of positive
    terms: the differences of ``E`` and ``K`` that the limit-surface formulas need come
    without cancellation.
    """
    a = 1.0
    b = math.sqrt(1.0 - m)
    c = math.sqrt(m)
    sp = 0.0
    p = 0.5
    for _ in range(60):
        an = 0.5 * (a + b)
        c = c * c / (4.0 * an)  # c_{n+1} = c_n^2 / (4 a_{n+1}): no difference of a, b
        b = math.sqrt(a * b)
        a = an
        p *= 2.0
        sp += p * c * c
        if c < 1e-17 * a:
            break
    return math.pi / (2.0 * a), sp


@numba.njit(cache=True, error_model="numpy")
def disc_ls(eps: float) -> tuple[float, float]:
    """Uniform disc: ``(F/(mu N), M/(mu N R))`` at ``eps = |v|/(|omega| R)`` (inf allowed).

    The closed form of the planar notes (section 2; Goyal, Ruina & Papadopoulos 1991) with
    ``E = K (1 - s)``, ``s = m/2 + s'``, rearranged so that nothing cancels:
    ``eps <= 1`` (``m = eps^2``): ``F = 4/(3 pi) K (3m/2 - s' - m s)/eps``,
    ``M = 4/(9 pi) K (3 - m - (4 - 2m) s)``;
    ``eps >= 1`` (``m = 1/eps^2``): ``F = 4/(3 pi) K (2 - s (1 + eps^2))``,
    ``M = 4/(9 pi) K eps (2 eps^2 s' - 4 s + 3m)``; from ``eps = 1e4`` the series
    ``F = 1 - 1/(8 eps^2)``, ``M = 1/(4 eps) + 5/(24 eps^3)`` (next terms below 1e-16).
    """
    if eps >= 1e300:
        return 1.0, 0.0
    if eps >= 1e4:  # the series at large eps (the AGM form loses M beyond ~1e50)
        e2 = 1.0 / (eps * eps)
        return 1.0 - 0.125 * e2, (0.25 + 5.0 / 24.0 * e2) / eps
    if eps == 1.0:
        return 8.0 / (3.0 * math.pi), 8.0 / (9.0 * math.pi)
    if eps <= 1.0:
        m = eps * eps
        k, sp = _ellip_ks(m)
        s = 0.5 * m + sp
        mm = 4.0 / (9.0 * math.pi) * k * (3.0 - m - (4.0 - 2.0 * m) * s)
        if eps == 0.0:
            return 0.0, mm
        return 4.0 / (3.0 * math.pi) * k * (1.5 * m - sp - m * s) / eps, mm
    m = 1.0 / (eps * eps)
    k, sp = _ellip_ks(m)
    s = 0.5 * m + sp
    f = 4.0 / (3.0 * math.pi) * k * (2.0 - s * (1.0 + eps * eps))
    mm = 4.0 / (9.0 * math.pi) * k * eps * (2.0 * eps * eps * sp - 4.0 * s + 3.0 * m)
    return f, mm


@numba.njit(cache=True, error_model="numpy")
def eps_of(s: float) -> float:
    """``eps = s / (1 - s)`` (1e308 at ``s = 1``)."""
    return s / (1.0 - s) if s < 1.0 else 1e308


@numba.njit(cache=True, error_model="numpy")
def ls_point(kind: int, eps: float, ratio: float, ell_m: float) -> tuple[float, float]:
    """Exact kinetic limit-surface point ``(F/(mu N), M/(mu N R))`` at ``eps``.

    ``R`` is the outer radius; ``ratio = R_i / R`` for the annulus; ``ell_m`` is
    ``M_max / (mu N R)`` of the ellipsoid. The closed forms, for tests and tables.
    """
    if kind == DISC:
        return disc_ls(eps)
    if kind == ANNULUS:
        fo, mo = disc_ls(eps)
        if ratio <= 0.0:
            return fo, mo
        fi, mi = disc_ls(eps / ratio if eps < 1e300 else eps)
        a = 1.0 / (1.0 - ratio * ratio)
        return a * (fo - ratio * ratio * fi), a * (mo - ratio**3 * mi)
    # ellipsoid (Howe & Cutkosky 1996): w = -(f^2 v, m^2 omega)/sqrt(f^2 v^2 + m^2 omega^2)
    if eps > 1e300:
        return 1.0, 0.0
    d = math.sqrt(eps * eps + ell_m * ell_m)
    return eps / d, ell_m * ell_m / d


def _table(kind: int, ratio: float, intervals: int) -> NDArray[np.float64]:
    from scipy.interpolate import CubicSpline

    u = np.linspace(-1.0, 1.0, intervals + 1)
    s = 0.5 * (1.0 + u**3)
    fm = np.array([ls_point(kind, float(eps_of(x)), ratio, 0.0) for x in s])
    tab = np.ascontiguousarray(np.vstack([CubicSpline(u, fm[:, 0]).c, CubicSpline(u, fm[:, 1]).c]))
    tab.setflags(write=False)
    return tab


@lru_cache(maxsize=1)
def disc_table() -> NDArray[np.float64]:
    """Cubic-spline coefficients of the disc's ``F`` (rows 0-3) and ``M`` (4-7) in ``u``.

    ``s = (1 + u^3) / 2`` on a uniform grid of ``u`` in ``[-1, 1]``; scipy's
    :class:`~scipy.interpolate.CubicSpline` coefficients (highest power first) of the
    closed form at the nodes, shape (8, n). Made once per process.
    """
    return _table(DISC, 0.0, TABLE_INTERVALS)


@lru_cache(maxsize=16)
def contact_table(kind: int, ratio: float) -> NDArray[np.float64]:
    """The table :func:`ls_eval` reads for a contact (the disc's, or an annulus's own)."""
    if kind == ANNULUS and ratio > 0.0:
        return _table(ANNULUS, ratio, ANNULUS_INTERVALS)
    return disc_table()


@numba.njit(cache=True, inline="always", error_model="numpy")
def _spline(c, r: int, u: float) -> tuple[float, float]:
    """Value and ``d/du`` of the uniform cubic spline in rows ``r..r+3`` of ``c``."""
    n = c.shape[1]
    du = 2.0 / n
    i = int((u + 1.0) / du)
    i = min(max(i, 0), n - 1)
    d = u - (-1.0 + i * du)
    val = ((c[r, i] * d + c[r + 1, i]) * d + c[r + 2, i]) * d + c[r + 3, i]
    der = (3.0 * c[r, i] * d + 2.0 * c[r + 1, i]) * d + c[r + 2, i]
    return val, der


@numba.njit(cache=True, inline="always", error_model="numpy")
def _disc_eval(s: float, tab) -> tuple[float, float, float, float]:
    """``F, M`` and their ``s`` derivatives from a table (inf at ``s = 1/2``)."""
    u = np.cbrt(2.0 * s - 1.0)
    f, fu = _spline(tab, 0, u)
    m, mu = _spline(tab, 4, u)
    dsdu = 1.5 * u * u
    if dsdu <= 0.0:
        return f, m, math.inf, -math.inf
    return f, m, fu / dsdu, mu / dsdu


@numba.njit(cache=True, inline="always", error_model="numpy")
def ls_eval(kind: int, s: float, ratio: float, ell_m: float, tab):
    """``(F, M, dF/ds, dM/ds)`` of an isotropic contact at ``s`` (the kernel's version).

    The disc and the annulus from their table ``tab`` (:func:`contact_table`), the
    ellipsoid in closed form.
    """
    if kind == ELLIPSOID:
        q = 1.0 - s
        e2 = ell_m * ell_m
        d = math.sqrt(s * s + e2 * q * q)
        dd = (s - e2 * q) / d
        f = s / d
        m = e2 * q / d
        return f, m, (d - s * dd) / (d * d), e2 * (-d - q * dd) / (d * d)
    return _disc_eval(s, tab)  # the contact's own table (:func:`contact_table`)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _newton_step(s, g, dg, lo, hi):
    """``(next, done)``: a Newton step kept inside the bracket ``(lo, hi)``.

    The bracket's midpoint when the step leaves it; done when the Newton step or the
    bracket is below rounding.
    """
    if math.isfinite(dg) and dg != 0.0:
        step = g / dg
        if abs(step) <= 2e-16:
            return s - step, True
        sn = s - step
        if lo < sn < hi:
            return sn, False
    return 0.5 * (lo + hi), hi - lo <= 2e-16


@numba.njit(cache=True, error_model="numpy")
def ray_point(kind, a, b, ratio, ell_m, tab, s0):
    """Where the ray through ``(a, b)`` meets the unit kinetic surface ``(F(s), M(s))``.

    ``a = F/(mu N) >= 0``, ``b = M/(mu N R) >= 0`` of a wrench, not both zero. Solves
    ``b F(s) - a M(s) = 0`` (increasing in ``s``). Returns ``(lam, s, ok)``: the wrench is
    ``lam`` times the surface point, so it lies inside the surface when ``lam <= 1``.
    """
    if a <= 0.0:
        return b / ls_eval(kind, 0.0, ratio, ell_m, tab)[1], 0.0, True
    if b <= 0.0:
        return a / ls_eval(kind, 1.0, ratio, ell_m, tab)[0], 1.0, True
    lo, hi = 0.0, 1.0
    s = min(max(s0, 1e-12), 1.0 - 1e-12)
    ok = False
    f = m = 0.0
    for _ in range(MAX_ITER):
        f, m, fs, ms = ls_eval(kind, s, ratio, ell_m, tab)
        h = b * f - a * m
        if h > 0.0:
            hi = s
        elif h < 0.0:
            lo = s
        else:
            ok = True
            break
        sn, done = _newton_step(s, h, b * fs - a * ms, lo, hi)
        if done:
            s = sn
            f, m, _, _ = ls_eval(kind, s, ratio, ell_m, tab)
            ok = True
            break
        s = sn
    return (a * f + b * m) / (f * f + m * m), s, ok


@numba.njit(cache=True, error_model="numpy")
def slip_solve(kind, vf, wf, ht, hr, radius, ratio, ell_m, tab, s0):
    """Post-step speeds ``(|v|, |omega|, s, ok)`` of a sliding isotropic pad.

    Solves ``|v| = vf - ht F(s)``, ``|omega| = wf - hr M(s)`` with ``eps = |v|/(|omega| R)``:
    ``vf, wf`` the friction-free speeds, ``ht = h mu N / m``, ``hr = h mu N R / I``.
    ``g(s) = |v| (1 - s) - s R |omega|`` falls monotonically from ``vf`` to ``-R wf``;
    Newton from ``s0`` inside the bracket. Returns ``(|v|, |omega|, s, ok, valid)``:
    ``valid`` when both speeds came out non-negative, which makes the root the unique
    maximum-dissipation slip (then the pad slides; otherwise the caller decides).
    """
    if wf <= 0.0:
        return max(vf - ht, 0.0), 0.0, 1.0, True, vf - ht > 0.0
    if vf <= 0.0:
        m0 = ls_eval(kind, 0.0, ratio, ell_m, tab)[1]
        return 0.0, max(wf - hr * m0, 0.0), 0.0, True, wf - hr * m0 > 0.0
    lo, hi = 0.0, 1.0
    s = min(max(s0, 1e-12), 1.0 - 1e-12)
    ok = False
    f = m = 0.0
    for _ in range(MAX_ITER):
        f, m, fs, ms = ls_eval(kind, s, ratio, ell_m, tab)
        a = vf - ht * f
        b = wf - hr * m
        g = a * (1.0 - s) - s * radius * b
        if g > 0.0:
            lo = s
        elif g < 0.0:
            hi = s
        else:
            ok = True
            break
        dg = -ht * fs * (1.0 - s) - a - radius * b + s * radius * hr * ms
        sn, done = _newton_step(s, g, dg, lo, hi)
        if done:
            s = sn
            f, m, _, _ = ls_eval(kind, s, ratio, ell_m, tab)
            ok = True
            break
        s = sn
    a, b = vf - ht * f, wf - hr * m
    return max(a, 0.0), max(b, 0.0), s, ok, a >= 0.0 and b >= 0.0 and a + b > 0.0


@numba.njit(cache=True, error_model="numpy")
def inside_ls(
    kind: int, zf: float, zm: float, fn: float, radius: float, ratio: float, ell_m: float
) -> bool:
    """Whether a wrench (force ``zf`` N, torque ``zm`` N m) lies in a limit surface.

    The exact surface (closed forms) of friction force ``fn = mu N`` and outer radius
    ``radius``, by bisection on the ray (:func:`exact_ray`): the public surface functions'
    version, and the kernel's tables' independent check; the kernel uses :func:`ray_point`.
    """
    zm = abs(zm)
    if zf <= 0.0:
        return zm <= fn * radius * ls_point(kind, 0.0, ratio, ell_m)[1]
    if zm <= 0.0:
        return zf <= fn * ls_point(kind, 1e308, ratio, ell_m)[0]
    f, _ = ls_point(kind, eps_of(exact_ray(kind, zf, zm, radius, ratio, ell_m)), ratio, ell_m)
    return zf <= fn * f


@numba.njit(cache=True, error_model="numpy")
def exact_ray(kind: int, zf: float, zm: float, radius: float, ratio: float, ell_m: float) -> float:
    """``s`` where the ray through a wrench meets the exact kinetic curve.

    Force ``zf`` and torque ``zm`` both > 0: ``zm F(s) = zf R M(s)``, increasing in ``s``
    (bisection to 1e-16 on the closed forms).
    """
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        f, m = ls_point(kind, eps_of(mid), ratio, ell_m)
        if zm * f - zf * m * radius > 0.0:
            hi = mid
        else:
            lo = mid
        if hi - lo < 1e-16:
            break
    return 0.5 * (lo + hi)
