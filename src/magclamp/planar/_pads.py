"""Compiled friction step of a slave on point pads: the exact impulse, warm started.

Pure numba functions. Each pad is a Coulomb point contact carrying its share of the
normal load; the limit surface is the Minkowski sum of the pads' discs, with flat facets
where the slave turns about one pad. The step's friction impulse minimises a convex
function (:func:`pads_step`); a slave that slid in the last step is tried first by Newton
from that step's twist, which converges in a few iterations when every pad keeps sliding.
"""

from __future__ import annotations

import math

import numba

#: Rounds of load redistribution that try to prove rest before the full solve decides
#: (each costs a few ns a pad; the full solve near the surface costs microseconds).
REST_ROUNDS = 32


@numba.njit(cache=True, inline="always", error_model="numpy")
def _pads_phi(ux, uy, uw, ufx, ufy, ufw, mt, it, h, pads, delta):
    """The step's convex objective ``1/2 |u - u_f|_W^2 + h sum c_i |v_i(u)|_delta``.

    ``|v|_delta = sqrt(|v|^2 + delta^2)``: the pads' speeds smoothed by ``delta`` (m/s).
    """
    val = 0.5 * (mt * ((ux - ufx) ** 2 + (uy - ufy) ** 2) + it * (uw - ufw) ** 2)
    for i in range(pads.shape[0]):
        vx, vy = ux - uw * pads[i, 4], uy + uw * pads[i, 3]
        val += h * pads[i, 5] * math.sqrt(vx * vx + vy * vy + delta * delta)
    return val


@numba.njit(cache=True, error_model="numpy")
def _pads_newton(ux, uy, uw, ufx, ufy, ufw, mt, it, h, pads, delta, tol, max_iter):
    """Newton with backtracking on :func:`_pads_phi`; returns ``(u, converged, phi)``.

    Converged when the gradient's ``W^-1`` norm squared is below ``tol``, or the Newton
    decrement below the objective's rounding (within ``1e4 tol`` when rounding leaves no
    descent).
    """
    n = pads.shape[0]
    phi = _pads_phi(ux, uy, uw, ufx, ufy, ufw, mt, it, h, pads, delta)
    for _ in range(max_iter):
        g0 = mt * (ux - ufx)
        g1 = mt * (uy - ufy)
        g2 = it * (uw - ufw)
        h00, h01, h02, h11, h12, h22 = mt, 0.0, 0.0, mt, 0.0, it
        for i in range(n):
            vx, vy = ux - uw * pads[i, 4], uy + uw * pads[i, 3]
            s = math.sqrt(vx * vx + vy * vy + delta * delta)
            if s == 0.0:
                return ux, uy, uw, False, phi
            hc = h * pads[i, 5]
            nx, ny = vx / s, vy / s
            g0 += hc * nx
            g1 += hc * ny
            g2 += hc * (-pads[i, 4] * nx + pads[i, 3] * ny)
            # Hessian of |B u|_delta: B^T (I - n n^T) B / s, n = B u / s (|n| < 1)
            q = hc / s
            b2x, b2y = -pads[i, 4], pads[i, 3]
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
                pads,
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


@numba.njit(cache=True, inline="always", error_model="numpy")
def _grad_scale(mt, it, h, pads):
    """Squared scale of the step's gradients (sums of friction impulses): the tolerances."""
    g = 0.0
    for i in range(pads.shape[0]):
        g += h * pads[i, 5] * (1.0 + math.hypot(pads[i, 3], pads[i, 4]) * math.sqrt(mt / it))
    return g * g / mt


@numba.njit(cache=True, error_model="numpy")
def pads_step(ufx, ufy, ufw, mt, it, h, pads, max_iter, warm):
    """Post-step twist of a slave on point pads: the exact friction impulse.

    The twist ``u`` after the step minimises ``1/2 |u - u_f|_W^2 + h D(u)`` with
    ``W = diag(m, m, I)`` (damping included), ``u_f`` the friction-free twist and
    ``D(u) = sum c_i |v_i(u)|`` the dissipation of pads of friction force ``c_i`` at arms
    ``(rx_i, ry_i)`` from the slave's centre (``pads`` columns 5, 3, 4; columns 6-8 are
    scratch) (pad velocity
    ``v_i = (u_x - omega ry_i, u_y + omega rx_i)``). Its limit surface is the Minkowski
    sum of the pads' discs; the minimiser is unique and is one of: rest (the wrench
    ``W u_f / h`` lies in the limit surface), a rotation about one pad (a facet), or all
    pads sliding (smooth: Newton). Rest is proved by a load distribution within every
    pad's disc, a pivot by the pivot pad's force within its disc, sliding by a vanishing
    gradient.

    ``warm`` (4,): a twist to try first by Newton on the exact objective, used when
    ``warm[3]`` is nonzero (the last step's, with every pad sliding): a converged point
    there is the unique minimiser. A solution with every pad sliding is written back.

    Returns ``(u_x, u_y, omega, ok)``; ``ok`` is False when Newton did not converge in
    ``max_iter`` iterations (the best iterate is returned).
    """
    n = pads.shape[0]
    if warm[3] != 0.0:
        gsc = _grad_scale(mt, it, h, pads)
        ux, uy, uw, ok, _ = _pads_newton(
            warm[0], warm[1], warm[2], ufx, ufy, ufw, mt, it, h, pads, 0.0, 1e-20 * gsc, 8
        )
        # accepted only away from the kinks (a pad at rest, or rest): there the smooth
        # stationary point is the minimiser; near them the full search decides
        vmin, vfree = math.inf, 0.0
        for i in range(n):
            vmin = min(vmin, math.hypot(ux - uw * pads[i, 4], uy + uw * pads[i, 3]))
            vfree = max(vfree, math.hypot(ufx - ufw * pads[i, 4], ufy + ufw * pads[i, 3]))
        if ok and vmin > 1e-6 * vfree:
            warm[0], warm[1], warm[2] = ux, uy, uw
            return ux, uy, uw, True
    warm[3] = 0.0
    # 1. rest: the load distribution of a rigid plate on springs of stiffness c_i,
    # re-weighted toward equal utilisation; within every disc proves rest
    zx, zy, zw = mt * ufx / h, mt * ufy / h, it * ufw / h
    for i in range(n):
        pads[i, 6] = pads[i, 5]
    for _ in range(REST_ROUNDS):
        a00 = a01 = a02 = a11 = a12 = a22 = 0.0
        for i in range(n):
            a00 += pads[i, 6]
            a11 += pads[i, 6]
            a02 -= pads[i, 6] * pads[i, 4]
            a12 += pads[i, 6] * pads[i, 3]
            a22 += pads[i, 6] * (pads[i, 3] ** 2 + pads[i, 4] ** 2)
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
        rx_, ry_, rm_, cap = -zx, -zy, -zw, 0.0
        for i in range(n):
            pads[i, 7] = pads[i, 6] * (l0 - pads[i, 4] * l2)
            pads[i, 8] = pads[i, 6] * (l1 + pads[i, 3] * l2)
            ratio = (
                math.hypot(pads[i, 7], pads[i, 8]) / pads[i, 5] if pads[i, 5] > 0.0 else math.inf
            )
            if ratio > 1.0:
                held = False
            worst = max(worst, ratio)
            rx_ += pads[i, 7]
            ry_ += pads[i, 8]
            rm_ += pads[i, 3] * pads[i, 8] - pads[i, 4] * pads[i, 7]
            cap += pads[i, 5] * (1.0 + math.hypot(pads[i, 3], pads[i, 4]))
        # a proof only if the forces balance the wrench (a badly scaled solve may not)
        if held and math.sqrt(rx_ * rx_ + ry_ * ry_ + rm_ * rm_) > 1e-12 * cap:
            held = False
            worst = math.inf
        if held:
            return 0.0, 0.0, 0.0, True
        if worst == math.inf:
            break
        wmax = 0.0
        for i in range(n):  # shift load toward the pads with capacity to spare
            r = math.hypot(pads[i, 7], pads[i, 8])
            if r > 0.0:
                pads[i, 6] *= pads[i, 5] / r
            wmax = max(wmax, pads[i, 6])
        for i in range(n):  # normalised, and no weight below 1e-9 of the largest
            pads[i, 6] = max(pads[i, 6] / wmax, 1e-9)
    # 2. rotation about pad i: u = w (ry_i, -rx_i, 1)
    for i in range(n):
        gx, gy = pads[i, 4], -pads[i, 3]
        a = mt * (gx * gx + gy * gy) + it
        b = mt * (gx * ufx + gy * ufy) + it * ufw
        cc = 0.0
        for j in range(n):
            if j != i:
                cc += pads[j, 5] * math.hypot(gx - pads[j, 4], gy + pads[j, 3])
        if abs(b) <= h * cc:
            continue
        w = (b - math.copysign(h * cc, b)) / a
        ux, uy, uw = w * gx, w * gy, w
        r0 = -mt * (ux - ufx)
        r1 = -mt * (uy - ufy)
        for j in range(n):
            if j != i:
                vx, vy = ux - uw * pads[j, 4], uy + uw * pads[j, 3]
                s = math.hypot(vx, vy)
                if s > 0.0:
                    r0 -= h * pads[j, 5] * vx / s
                    r1 -= h * pads[j, 5] * vy / s
        if math.hypot(r0, r1) <= h * pads[i, 5] * (1.0 + 1e-12):
            return ux, uy, uw, True
    # 3. all pads sliding: the pads' speeds smoothed by delta, delta cut tenfold from
    # the friction-free speeds down to 1e-10 of them (Newton, warm started), then Newton
    # on the exact objective from there
    phi0 = 0.5 * (mt * (ufx * ufx + ufy * ufy) + it * ufw * ufw)  # the value at rest
    gsc = _grad_scale(mt, it, h, pads)
    vmax = 0.0
    for i in range(n):
        vmax = max(vmax, math.hypot(ufx - ufw * pads[i, 4], ufy + ufw * pads[i, 3]))
    ux, uy, uw = ufx, ufy, ufw
    delta = vmax
    while delta > 1e-10 * vmax:
        ux, uy, uw, _, _ = _pads_newton(
            ux, uy, uw, ufx, ufy, ufw, mt, it, h, pads, delta, 1e-12 * gsc, 30
        )
        delta *= 0.1
    ux, uy, uw, ok, phi = _pads_newton(
        ux, uy, uw, ufx, ufy, ufw, mt, it, h, pads, 0.0, 1e-20 * gsc, max_iter
    )
    if ok:
        warm[0], warm[1], warm[2], warm[3] = ux, uy, uw, 1.0
        return ux, uy, uw, True
    # no smooth minimiser: rest if nothing found beats it, else the best iterate, flagged
    if phi >= phi0 * (1.0 - 1e-12):  # rest is optimal to rounding (|u| < 1.5e-6 |u_f|)
        return 0.0, 0.0, 0.0, True
    return ux, uy, uw, False
