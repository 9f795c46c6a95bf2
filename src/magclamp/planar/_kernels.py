"""Compiled kernels of the planar slave: limit surfaces and Moreau-Jean time stepping.

Pure numba functions of floats and arrays, no Python objects inside; the classes in
:mod:`magclamp.planar.simulation` validate the inputs and assemble the results.

Friction of an isotropic pad (a uniform disc or annulus about the slave's centre, or the
ellipsoidal approximation) depends on the twist ``(v, omega)`` only through
``eps = |v| / (|omega| R)``: the force is ``-F(eps) v/|v|`` and the torque
``-M(eps) sign(omega)``. Each step solves the friction impulse exactly (Moreau-Jean;
Leine & Glocker 2003): the slave sticks exactly when the wrench needed to hold it lies in
the static limit surface, otherwise the post-step twist solves the maximum-dissipation
condition, reduced by isotropy to one monotone equation in ``eps`` (bisection).
"""

from __future__ import annotations

import math

import numba
import numpy as np

DISC = 0
ANNULUS = 1
ELLIPSOID = 2
PADS = -1

#: Event kinds written by :func:`planar_kernel`.
STOP = 0
RELEASE = 1
LOST = 2
SKIP = 3

#: Status codes.
OK = 0
EVENTS_FULL = 1
STEP_LIMIT = 2
NOT_CONVERGED = 3


@numba.njit(cache=True)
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


@numba.njit(cache=True)
def disc_ls(eps: float) -> tuple[float, float]:
    """Uniform disc: ``(F/(mu N), M/(mu N R))`` at ``eps = |v|/(|omega| R)`` (inf allowed).

    The closed form of the planar notes (section 2; Goyal, Ruina & Papadopoulos 1991) with
    ``E = K (1 - s)``, ``s = m/2 + s'``, rearranged so that nothing cancels:
    ``eps <= 1`` (``m = eps^2``): ``F = 4/(3 pi) K (3m/2 - s' - m s)/eps``,
    ``M = 4/(9 pi) K (3 - m - (4 - 2m) s)``;
    ``eps >= 1`` (``m = 1/eps^2``): ``F = 4/(3 pi) K (2 - s (1 + eps^2))``,
    ``M = 4/(9 pi) K eps (2 eps^2 s' - 4 s + 3m)``.
    """
    if eps >= 1e300:
        return 1.0, 0.0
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


@numba.njit(cache=True)
def ls_point(kind: int, eps: float, ratio: float, ell_m: float) -> tuple[float, float]:
    """Kinetic limit-surface point ``(F/(mu N), M/(mu N R))`` of a contact at ``eps``.

    ``R`` is the outer radius; ``ratio = R_i / R`` for the annulus; ``ell_m`` is
    ``M_max / (mu N R)`` of the ellipsoid.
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


@numba.njit(cache=True)
def _eps_of(s: float) -> float:
    return s / (1.0 - s) if s < 1.0 else 1e308


@numba.njit(cache=True)
def inside_ls(
    kind: int, zf: float, zm: float, fn: float, radius: float, ratio: float, ell_m: float
) -> bool:
    """Whether a wrench (force ``zf`` N, torque ``zm`` N m) lies in a limit surface.

    The surface of friction force ``fn = mu N`` and outer radius ``radius``: the ray
    through the wrench meets the boundary curve ``(fn F(eps), fn R M(eps))`` where the
    torque ratios agree (monotone in ``eps``, bisection); inside when not beyond it.
    """
    zm = abs(zm)
    if zf <= 0.0:
        return zm <= fn * radius * ls_point(kind, 0.0, ratio, ell_m)[1]
    if zm <= 0.0:
        return zf <= fn * ls_point(kind, 1e308, ratio, ell_m)[0]
    # the boundary point on the ray: zm F(eps) R = zf M(eps) R ... monotone in eps
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        f, m = ls_point(kind, _eps_of(mid), ratio, ell_m)
        if zm * f - zf * m * radius > 0.0:  # the curve's torque ratio is below the ray's
            hi = mid
        else:
            lo = mid
        if hi - lo < 1e-16:
            break
    f, _ = ls_point(kind, _eps_of(0.5 * (lo + hi)), ratio, ell_m)
    return zf <= fn * f


@numba.njit(cache=True)
def slip_twist(
    kind: int,
    vf: float,
    wf: float,
    ht: float,
    hr: float,
    radius: float,
    ratio: float,
    ell_m: float,
) -> tuple[float, float]:
    """Post-step speeds ``(|v|, |omega|)`` when the slave slips.

    Solves ``|v| = vf - ht F(eps)``, ``|omega| = wf - hr M(eps)`` with
    ``eps = |v|/(|omega| R)``: ``vf, wf`` are the friction-free speeds, ``ht = h mu N / m``,
    ``hr = h mu N R / I``. ``g(eps) = |v| - eps R |omega|`` falls monotonically from ``vf``
    to ``-R wf``; bisection on ``s = eps / (1 + eps)``.
    """
    if wf <= 0.0:
        return max(vf - ht * ls_point(kind, 1e308, ratio, ell_m)[0], 0.0), 0.0
    if vf <= 0.0:
        return 0.0, max(wf - hr * ls_point(kind, 0.0, ratio, ell_m)[1], 0.0)
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        f, m = ls_point(kind, _eps_of(mid), ratio, ell_m)
        a = vf - ht * f
        b = wf - hr * m
        if a * (1.0 - mid) - mid * radius * b > 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-16:
            break
    f, m = ls_point(kind, _eps_of(0.5 * (lo + hi)), ratio, ell_m)
    return max(vf - ht * f, 0.0), max(wf - hr * m, 0.0)


@numba.njit(cache=True)
def _pads_phi(ux, uy, uw, ufx, ufy, ufw, mt, it, h, c, rx, ry, delta):
    """The step's convex objective ``1/2 |u - u_f|_W^2 + h sum c_i |v_i(u)|_delta``.

    ``|v|_delta = sqrt(|v|^2 + delta^2)``: the pads' speeds smoothed by ``delta`` (m/s).
    """
    val = 0.5 * (mt * ((ux - ufx) ** 2 + (uy - ufy) ** 2) + it * (uw - ufw) ** 2)
    for i in range(c.size):
        vx, vy = ux - uw * ry[i], uy + uw * rx[i]
        val += h * c[i] * math.sqrt(vx * vx + vy * vy + delta * delta)
    return val


@numba.njit(cache=True)
def _pads_newton(ux, uy, uw, ufx, ufy, ufw, mt, it, h, c, rx, ry, delta, tol, max_iter):
    """Newton with backtracking on :func:`_pads_phi`; returns ``(u, converged, phi)``.

    Converged when the gradient's ``W^-1`` norm squared is below ``tol``, or the Newton
    decrement below the objective's rounding (within ``1e4 tol`` when rounding leaves no
    descent).
    """
    n = c.size
    phi = _pads_phi(ux, uy, uw, ufx, ufy, ufw, mt, it, h, c, rx, ry, delta)
    for _ in range(max_iter):
        g0 = mt * (ux - ufx)
        g1 = mt * (uy - ufy)
        g2 = it * (uw - ufw)
        h00, h01, h02, h11, h12, h22 = mt, 0.0, 0.0, mt, 0.0, it
        for i in range(n):
            vx, vy = ux - uw * ry[i], uy + uw * rx[i]
            s = math.sqrt(vx * vx + vy * vy + delta * delta)
            if s == 0.0:
                return ux, uy, uw, False, phi
            hc = h * c[i]
            nx, ny = vx / s, vy / s
            g0 += hc * nx
            g1 += hc * ny
            g2 += hc * (-ry[i] * nx + rx[i] * ny)
            # Hessian of |B u|_delta: B^T (I - n n^T) B / s, n = B u / s (|n| < 1)
            q = hc / s
            b2x, b2y = -ry[i], rx[i]
            m00, m01, m11 = 1.0 - nx * nx, -nx * ny, 1.0 - ny * ny
            h00 += q * m00
            h01 += q * m01
            h11 += q * m11
            h02 += q * (m00 * b2x + m01 * b2y)
            h12 += q * (m01 * b2x + m11 * b2y)
            h22 += q * (b2x * (m00 * b2x + m01 * b2y) + b2y * (m01 * b2x + m11 * b2y))
        gnorm = g0 * g0 / mt + g1 * g1 / mt + g2 * g2 / it
        if gnorm <= tol:
            return ux, uy, uw, True, phi
        c00 = h11 * h22 - h12 * h12
        c01 = h02 * h12 - h01 * h22
        c02 = h01 * h12 - h02 * h11
        det = h00 * c00 + h01 * c01 + h02 * c02
        if not det > 0.0:  # a pad all but at rest: the Hessian's 1/|v| swamps the rest
            return ux, uy, uw, False, phi
        d0 = -(c00 * g0 + c01 * g1 + c02 * g2) / det
        d1 = -(c01 * g0 + (h00 * h22 - h02 * h02) * g1 + (h01 * h02 - h00 * h12) * g2) / det
        d2 = -(c02 * g0 + (h01 * h02 - h00 * h12) * g1 + (h00 * h11 - h01 * h01) * g2) / det
        slope = g0 * d0 + g1 * d1 + g2 * d2
        if -slope <= 1e-15 * phi:  # Newton decrement below phi's rounding: at precision
            return ux + d0, uy + d1, uw + d2, True, phi
        step = 1.0
        cand = phi
        for _ in range(60):
            cand = _pads_phi(
                ux + step * d0,
                uy + step * d1,
                uw + step * d2,
                ufx,
                ufy,
                ufw,
                mt,
                it,
                h,
                c,
                rx,
                ry,
                delta,
            )
            if cand <= phi + 1e-4 * step * slope:
                break
            step *= 0.5
        else:
            return ux, uy, uw, gnorm <= 1e4 * tol, phi  # no descent left: precision
        ux += step * d0
        uy += step * d1
        uw += step * d2
        phi = cand
    return ux, uy, uw, False, phi


@numba.njit(cache=True)
def pads_step(ufx, ufy, ufw, mt, it, h, c, rx, ry, max_iter):
    """Post-step twist of a slave on point pads: the exact friction impulse.

    The twist ``u`` after the step minimises ``1/2 |u - u_f|_W^2 + h D(u)`` with
    ``W = diag(m, m, I)`` (damping included), ``u_f`` the friction-free twist and
    ``D(u) = sum c_i |v_i(u)|`` the dissipation of pads of friction force ``c_i`` at arms
    ``(rx_i, ry_i)`` from the slave's centre (pad velocity
    ``v_i = (u_x - omega ry_i, u_y + omega rx_i)``). Its limit surface is the Minkowski
    sum of the pads' discs; the minimiser is unique and is one of: rest (the wrench
    ``W u_f / h`` lies in the limit surface), a rotation about one pad (a facet), or all
    pads sliding (smooth: Newton). Rest is proved by a load distribution within every
    pad's disc, a pivot by the pivot pad's force within its disc, sliding by a vanishing
    gradient.

    Returns ``(u_x, u_y, omega, ok)``; ``ok`` is False when Newton did not converge in
    ``max_iter`` iterations (the best iterate is returned).
    """
    n = c.size
    # 1. rest: the load distribution of a rigid plate on springs of stiffness c_i,
    # re-weighted a few times toward equal utilisation; within every disc proves rest
    zx, zy, zw = mt * ufx / h, mt * ufy / h, it * ufw / h
    wgt = c.copy()
    fx = np.empty(n)
    fy = np.empty(n)
    for _ in range(8):
        a00 = a01 = a02 = a11 = a12 = a22 = 0.0
        for i in range(n):
            a00 += wgt[i]
            a11 += wgt[i]
            a02 -= wgt[i] * ry[i]
            a12 += wgt[i] * rx[i]
            a22 += wgt[i] * (rx[i] ** 2 + ry[i] ** 2)
        det = (
            a00 * (a11 * a22 - a12 * a12)
            - a01 * (a01 * a22 - a12 * a02)
            + a02 * (a01 * a12 - a11 * a02)
        )
        if det <= 0.0:
            break
        # lam = A^-1 z (symmetric 3x3 by cofactors)
        l0 = (
            (a11 * a22 - a12 * a12) * zx
            + (a02 * a12 - a01 * a22) * zy
            + (a01 * a12 - a02 * a11) * zw
        ) / det
        l1 = (
            (a02 * a12 - a01 * a22) * zx
            + (a00 * a22 - a02 * a02) * zy
            + (a01 * a02 - a00 * a12) * zw
        ) / det
        l2 = (
            (a01 * a12 - a02 * a11) * zx
            + (a01 * a02 - a00 * a12) * zy
            + (a00 * a11 - a01 * a01) * zw
        ) / det
        held = True
        worst = 0.0
        for i in range(n):
            fx[i] = wgt[i] * (l0 - ry[i] * l2)
            fy[i] = wgt[i] * (l1 + rx[i] * l2)
            ratio = math.hypot(fx[i], fy[i]) / c[i] if c[i] > 0.0 else math.inf
            if ratio > 1.0:
                held = False
            worst = max(worst, ratio)
        if held:
            return 0.0, 0.0, 0.0, True
        for i in range(n):  # shift load toward the pads with capacity to spare
            r = math.hypot(fx[i], fy[i])
            if r > 0.0:
                wgt[i] *= c[i] / r
    # 2. rotation about pad i: u = w (ry_i, -rx_i, 1)
    for i in range(n):
        gx, gy = ry[i], -rx[i]
        a = mt * (gx * gx + gy * gy) + it
        b = mt * (gx * ufx + gy * ufy) + it * ufw
        cc = 0.0
        for j in range(n):
            if j != i:
                cc += c[j] * math.hypot(gx - ry[j], gy + rx[j])
        if abs(b) <= h * cc:
            continue
        w = (b - math.copysign(h * cc, b)) / a
        ux, uy, uw = w * gx, w * gy, w
        r0 = -mt * (ux - ufx)
        r1 = -mt * (uy - ufy)
        for j in range(n):
            if j != i:
                vx, vy = ux - uw * ry[j], uy + uw * rx[j]
                s = math.hypot(vx, vy)
                if s > 0.0:
                    r0 -= h * c[j] * vx / s
                    r1 -= h * c[j] * vy / s
        if math.hypot(r0, r1) <= h * c[i] * (1.0 + 1e-12):
            return ux, uy, uw, True
    # 3. all pads sliding: the pads' speeds smoothed by delta, delta cut tenfold from
    # the friction-free speeds down to 1e-10 of them (Newton, warm started), then Newton
    # on the exact objective from there
    phi0 = 0.5 * (mt * (ufx * ufx + ufy * ufy) + it * ufw * ufw)  # the value at rest
    # gradients are sums of friction impulses: their scale sets the tolerance
    gsc = 0.0
    for i in range(n):
        gsc += h * c[i] * (1.0 + math.hypot(rx[i], ry[i]) * math.sqrt(mt / it))
    gsc = gsc * gsc / mt
    vmax = 0.0
    for i in range(n):
        vmax = max(vmax, math.hypot(ufx - ufw * ry[i], ufy + ufw * rx[i]))
    ux, uy, uw = ufx, ufy, ufw
    delta = vmax
    while delta > 1e-10 * vmax:
        ux, uy, uw, _, _ = _pads_newton(
            ux, uy, uw, ufx, ufy, ufw, mt, it, h, c, rx, ry, delta, 1e-12 * gsc, 30
        )
        delta *= 0.1
    ux, uy, uw, ok, phi = _pads_newton(
        ux, uy, uw, ufx, ufy, ufw, mt, it, h, c, rx, ry, 0.0, 1e-20 * gsc, max_iter
    )
    if ok:
        return ux, uy, uw, True
    # no smooth minimiser: rest if nothing found beats it, else the best iterate, flagged
    if phi >= phi0 * (1.0 - 1e-12):  # rest is optimal to rounding (|u| < 1.5e-6 |u_f|)
        return 0.0, 0.0, 0.0, True
    return ux, uy, uw, False


@numba.njit(cache=True)
def _pair_table(tf, tdf, tfz, tdz, tu, ds, k, s):
    """Lateral force, potential and attraction of pair type ``k`` at axis distance ``s``.

    Cubic Hermite in the force and the attraction (their slopes tabulated too), the
    potential the force's exact integral, so that work and stored energy agree. Zero
    force beyond the table.
    """
    nt = tf.shape[1]
    x = s / ds
    i = int(x)
    if i >= nt - 1:
        return 0.0, tu[k, nt - 1], 0.0
    t = x - i
    f0, f1 = tf[k, i], tf[k, i + 1]
    d0, d1 = tdf[k, i] * ds, tdf[k, i + 1] * ds
    t2 = t * t
    t3 = t2 * t
    t4 = t3 * t
    f = (2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * d0 + (3 * t2 - 2 * t3) * f1
    f += (t3 - t2) * d1
    u = tu[k, i] + ds * (
        f0 * (0.5 * t4 - t3 + t)
        + d0 * (0.25 * t4 - 2.0 * t3 / 3.0 + 0.5 * t2)
        + f1 * (t3 - 0.5 * t4)
        + d1 * (0.25 * t4 - t3 / 3.0)
    )
    a00, a10, a01, a11 = 2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, 3 * t2 - 2 * t3, t3 - t2
    fz = a00 * tfz[k, i] + a10 * ds * tdz[k, i] + a01 * tfz[k, i + 1] + a11 * ds * tdz[k, i + 1]
    return f, u, fz


@numba.njit(cache=True)
def magnet_wrench(qx, qy, qt, px, py, pt, wm, ws, ptype, ds, tf, tdf, tfz, tdz, tu):
    """The magnets' wrench at the actual offsets of every master-slave pair.

    Slave at pose ``(qx, qy, qt)``, master at ``(px, py, pt)``; ``wm``, ``ws`` the magnet
    positions in each module's frame, ``ptype`` the table of each pair. Returns the force
    and torque (about the slave's centre) on the slave, the force and torque (about the
    master's centre) on the master, the attraction (N) and the potential energy (J).
    """
    cq, sq = math.cos(qt), math.sin(qt)
    cp, sp = math.cos(pt), math.sin(pt)
    fx = fy = mz = gx = gy = gm = fz = u = 0.0
    for j in range(ws.shape[0]):
        ax = cq * ws[j, 0] - sq * ws[j, 1]
        ay = sq * ws[j, 0] + cq * ws[j, 1]
        for i in range(wm.shape[0]):
            bx = cp * wm[i, 0] - sp * wm[i, 1]
            by = sp * wm[i, 0] + cp * wm[i, 1]
            dx = qx + ax - px - bx
            dy = qy + ay - py - by
            s = math.hypot(dx, dy)
            f, up, fzp = _pair_table(tf, tdf, tfz, tdz, tu, ds, ptype[i, j], s)
            u += up
            fz += fzp
            if s > 0.0:
                ex, ey = -f * dx / s, -f * dy / s  # on the slave magnet
                fx += ex
                fy += ey
                mz += ax * ey - ay * ex
                gx -= ex
                gy -= ey
                gm -= bx * ey - by * ex
    return fx, fy, mz, gx, gy, gm, fz, u


@numba.njit(cache=True)
def _wrench(qx, qy, qt, px, py, pt, kmat, wm, ws, ptype, ds, tf, tdf, tfz, tdz, tu):
    """Magnetic force/torque on slave and master, attraction, potential: linear or not."""
    if wm.shape[0] > 0:
        return magnet_wrench(qx, qy, qt, px, py, pt, wm, ws, ptype, ds, tf, tdf, tfz, tdz, tu)
    e0, e1, e2 = qx - px, qy - py, qt - pt
    fx = -(kmat[0, 0] * e0 + kmat[0, 1] * e1 + kmat[0, 2] * e2)
    fy = -(kmat[1, 0] * e0 + kmat[1, 1] * e1 + kmat[1, 2] * e2)
    mz = -(kmat[2, 0] * e0 + kmat[2, 1] * e1 + kmat[2, 2] * e2)
    u = -0.5 * (fx * e0 + fy * e1 + mz * e2)
    return fx, fy, mz, -fx, -fy, -mz, 1.0, u


@numba.njit(cache=True, nogil=True)
def planar_kernel(
    t,
    master,
    kmat,
    cdiag,
    relative,
    mass,
    inertia,
    fk,
    fs,
    kind,
    radius,
    ratio,
    ell_m,
    pads,
    shares,
    wm,
    ws,
    ptype,
    ds,
    tf,
    tdf,
    tfz,
    tdz,
    tu,
    grav,
    q0,
    u0,
    nsub,
    pull_out,
    skip_angle,
    max_events,
    max_steps,
):
    """Moreau-Jean time stepping of the planar slave on a sampled master pose.

    Parameters (arrays float64 unless said)
    ----------
    t : (n,) sample times; master : (n, 3) master pose, linear between samples.
    kmat : (3, 3) magnetic stiffness (the linear wrench); cdiag : (3,) damping
    ``c, c, c_theta``; relative : bool, damping relative to the master (Eq. 7) or grounded.
    mass, inertia : slave mass (kg) and inertia about the cutter axis (kg m^2).
    fk, fs : kinetic and static friction force ``mu N`` (N) at the nominal attraction.
    kind, radius, ratio, ell_m : an isotropic contact (see :func:`ls_point`); kind < 0
    with ``pads`` (p, 2) positions in the slave's frame and ``shares`` (p,) of the load:
    point pads.
    wm, ws, ptype, ds, tf, tdf, tfz, tdz, tu : the nonlinear wrench (:func:`magnet_wrench`);
    ``wm`` with no rows: the linear wrench. With it, friction follows the attraction.
    grav : (2,) in-plane acceleration of gravity (m/s^2).
    q0, u0 : (3,) initial pose and twist.
    nsub : substeps per sample interval. pull_out, skip_angle : offset (m) and rotation
    (rad) past which coupling counts as lost (<= 0: not checked).
    max_events, max_steps : capacity of the event arrays and limit of steps.

    Returns
    -------
    pose, vel : (n, 3); stuck : (n,) bool; energy : (n, 4) work in, stored, friction and
    damping dissipation (J); ev_t, ev_kind : event times and kinds; n_ev; status.
    """
    n = t.shape[0]
    npad = pads.shape[0]
    pose = np.empty((n, 3))
    vel = np.empty((n, 3))
    stuck = np.zeros(n, dtype=np.bool_)
    energy = np.zeros((n, 4))
    ev_t = np.empty(max_events)
    ev_k = np.empty(max_events, dtype=np.int64)
    cpad = np.empty(npad)
    rx = np.empty(npad)
    ry = np.empty(npad)
    n_ev = 0
    status = OK
    qx, qy, qt = q0[0], q0[1], q0[2]
    ux, uy, uw = u0[0], u0[1], u0[2]
    is_stuck = ux == 0.0 and uy == 0.0 and uw == 0.0
    lost = False
    skipped = False
    w_in = 0.0
    d_f = 0.0
    d_c = 0.0
    gvx, gvy = mass * grav[0], mass * grav[1]
    p0 = master[0]
    # the attraction and potential at alignment: the reference of normal load and energy
    ref = _wrench(
        p0[0], p0[1], p0[2], p0[0], p0[1], p0[2], kmat, wm, ws, ptype, ds, tf, tdf, tfz, tdz, tu
    )
    fz_ref, u_ref = ref[6], ref[7]
    w0 = _wrench(qx, qy, qt, p0[0], p0[1], p0[2], kmat, wm, ws, ptype, ds, tf, tdf, tfz, tdz, tu)
    pose[0, 0], pose[0, 1], pose[0, 2] = qx, qy, qt
    vel[0, 0], vel[0, 1], vel[0, 2] = ux, uy, uw
    stuck[0] = is_stuck
    energy[0, 1] = (
        w0[7]
        - u_ref
        - gvx * qx
        - gvy * qy
        + 0.5 * (mass * (ux * ux + uy * uy) + inertia * uw * uw)
    )
    steps = 0
    cx, cy, cw = cdiag[0], cdiag[1], cdiag[2]
    for k in range(n - 1):
        dt = t[k + 1] - t[k]
        h = dt / nsub
        vmx = (master[k + 1, 0] - master[k, 0]) / dt
        vmy = (master[k + 1, 1] - master[k, 1]) / dt
        vmw = (master[k + 1, 2] - master[k, 2]) / dt
        vrx, vry, vrw = (vmx, vmy, vmw) if relative else (0.0, 0.0, 0.0)
        # implicit damping: (M + hC) u+ = M u- + h F + P
        mt = mass + h * cx
        it = inertia + h * cw
        for j in range(nsub):
            steps += 1
            if steps > max_steps:
                status = STEP_LIMIT
                break
            tau = (j + 0.5) * h
            qmx, qmy, qmt = qx + 0.5 * h * ux, qy + 0.5 * h * uy, qt + 0.5 * h * uw
            pmx = master[k, 0] + tau * vmx
            pmy = master[k, 1] + tau * vmy
            pmt = master[k, 2] + tau * vmw
            sx, sy, sm, gx, gy, gm, fz, _ = _wrench(
                qmx, qmy, qmt, pmx, pmy, pmt, kmat, wm, ws, ptype, ds, tf, tdf, tfz, tdz, tu
            )
            scale = max(fz / fz_ref, 0.0)  # the normal load follows the attraction
            fke, fse = fk * scale, fs * scale
            ufx = (mass * ux + h * (sx + cx * vrx + gvx)) / mt
            ufy = (mass * uy + h * (sy + cy * vry + gvy)) / mt
            ufw = (inertia * uw + h * (sm + cw * vrw)) / it
            if npad > 0:
                cr, sr = math.cos(qmt), math.sin(qmt)
                for i in range(npad):
                    rx[i] = cr * pads[i, 0] - sr * pads[i, 1]
                    ry[i] = sr * pads[i, 0] + cr * pads[i, 1]
                    cpad[i] = shares[i] * fse
                vx = vy = vw = 0.0
                ok = True
                if is_stuck:
                    vx, vy, vw, ok = pads_step(ufx, ufy, ufw, mt, it, h, cpad, rx, ry, 100)
                if not is_stuck or vx != 0.0 or vy != 0.0 or vw != 0.0:
                    for i in range(npad):
                        cpad[i] = shares[i] * fke
                    vx, vy, vw, ok = pads_step(ufx, ufy, ufw, mt, it, h, cpad, rx, ry, 100)
                if not ok and status == OK:
                    status = NOT_CONVERGED
            else:
                vf = math.hypot(ufx, ufy)
                wf = abs(ufw)
                fn = fse if is_stuck else fke
                if inside_ls(kind, mt * vf / h, it * wf / h, fn, radius, ratio, ell_m):
                    vx = vy = vw = 0.0
                else:
                    a, b = slip_twist(
                        kind, vf, wf, h * fke / mt, h * fke * radius / it, radius, ratio, ell_m
                    )
                    vx = a * ufx / vf if vf > 0.0 else 0.0
                    vy = a * ufy / vf if vf > 0.0 else 0.0
                    vw = b if ufw > 0.0 else -b
            now_stuck = vx == 0.0 and vy == 0.0 and vw == 0.0
            # energy account over the step, dotting the update with ua = (u- + u+)/2:
            # master work through the magnets and the damper, friction -P.ua
            # (P = Mt (u+ - u_f)), damper h c (vrel - u+)(vrel - ua); exact but for the
            # magnets' midpoint rule
            ua0 = 0.5 * (ux + vx)
            ua1 = 0.5 * (uy + vy)
            ua2 = 0.5 * (uw + vw)
            d_f -= mt * (vx - ufx) * ua0 + mt * (vy - ufy) * ua1 + it * (vw - ufw) * ua2
            w_in -= h * (gx * vmx + gy * vmy + gm * vmw)
            d_c += h * (
                cx * (vrx - vx) * (vrx - ua0)
                + cy * (vry - vy) * (vry - ua1)
                + cw * (vrw - vw) * (vrw - ua2)
            )
            if relative:
                w_in += h * (cx * (vmx - vx) * vmx + cy * (vmy - vy) * vmy + cw * (vmw - vw) * vmw)
            if now_stuck != is_stuck:
                if n_ev < max_events:
                    ev_t[n_ev] = t[k] + tau
                    ev_k[n_ev] = STOP if now_stuck else RELEASE
                    n_ev += 1
                else:
                    status = EVENTS_FULL
            is_stuck = now_stuck
            ux, uy, uw = vx, vy, vw
            qx, qy, qt = qmx + 0.5 * h * ux, qmy + 0.5 * h * uy, qmt + 0.5 * h * uw
            ex = qx - (master[k, 0] + (j + 1) * h * vmx)
            ey = qy - (master[k, 1] + (j + 1) * h * vmy)
            et = qt - (master[k, 2] + (j + 1) * h * vmw)
            if pull_out > 0.0 and not lost and math.hypot(ex, ey) > pull_out:
                lost = True
                if n_ev < max_events:
                    ev_t[n_ev] = t[k] + tau
                    ev_k[n_ev] = LOST
                    n_ev += 1
            if skip_angle > 0.0 and not skipped and abs(et) > skip_angle:
                skipped = True
                if n_ev < max_events:
                    ev_t[n_ev] = t[k] + tau
                    ev_k[n_ev] = SKIP
                    n_ev += 1
        if status == STEP_LIMIT:
            pose[k + 1 :] = np.nan
            vel[k + 1 :] = np.nan
            break
        pose[k + 1, 0], pose[k + 1, 1], pose[k + 1, 2] = qx, qy, qt
        vel[k + 1, 0], vel[k + 1, 1], vel[k + 1, 2] = ux, uy, uw
        stuck[k + 1] = is_stuck
        pk = master[k + 1]
        wk = _wrench(
            qx, qy, qt, pk[0], pk[1], pk[2], kmat, wm, ws, ptype, ds, tf, tdf, tfz, tdz, tu
        )
        kin = 0.5 * (mass * (ux * ux + uy * uy) + inertia * uw * uw)
        energy[k + 1, 0] = w_in
        energy[k + 1, 1] = wk[7] - u_ref - gvx * qx - gvy * qy + kin
        energy[k + 1, 2] = d_f
        energy[k + 1, 3] = d_c
    return pose, vel, stuck, energy, ev_t[:n_ev], ev_k[:n_ev], n_ev, status
