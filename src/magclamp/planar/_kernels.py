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

#: Event kinds written by :func:`planar_kernel`.
STOP = 0
RELEASE = 1
LOST = 2
SKIP = 3

#: Status codes.
OK = 0
EVENTS_FULL = 1
STEP_LIMIT = 2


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
    kmat : (3, 3) magnetic stiffness; cdiag : (3,) damping ``c, c, c_theta``;
    relative : bool, damping relative to the master (Eq. 7) or grounded.
    mass, inertia : slave mass (kg) and inertia about the cutter axis (kg m^2).
    fk, fs : kinetic and static friction force ``mu N`` (N).
    kind, radius, ratio, ell_m : the contact (see :func:`ls_point`).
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
    pose = np.empty((n, 3))
    vel = np.empty((n, 3))
    stuck = np.zeros(n, dtype=np.bool_)
    energy = np.zeros((n, 4))
    ev_t = np.empty(max_events)
    ev_k = np.empty(max_events, dtype=np.int64)
    n_ev = 0
    status = OK
    q = q0.copy()
    u = u0.copy()
    is_stuck = u[0] == 0.0 and u[1] == 0.0 and u[2] == 0.0
    lost = False
    skipped = False
    w_in = 0.0
    d_f = 0.0
    d_c = 0.0
    e0 = q - master[0]
    pot0 = 0.5 * (e0 @ (kmat @ e0)) - mass * (grav[0] * q[0] + grav[1] * q[1])
    kin0 = 0.5 * (mass * (u[0] ** 2 + u[1] ** 2) + inertia * u[2] ** 2)
    pose[0] = q
    vel[0] = u
    stuck[0] = is_stuck
    energy[0, 1] = pot0 + kin0
    steps = 0
    mvec = np.array([mass, mass, inertia])
    for k in range(n - 1):
        dt = t[k + 1] - t[k]
        h = dt / nsub
        vm = (master[k + 1] - master[k]) / dt
        vrel = vm if relative else np.zeros(3)
        # implicit damping: (M + hC) u+ = M u- + h F + P
        mt = mass + h * cdiag[0]
        it = inertia + h * cdiag[2]
        for j in range(nsub):
            steps += 1
            if steps > max_steps:
                status = STEP_LIMIT
                break
            tm = t[k] + (j + 0.5) * h
            qm = q + 0.5 * h * u
            pm = master[k] + (tm - t[k]) * vm
            e = qm - pm
            fsp = -(kmat @ e)
            fx = fsp[0] + cdiag[0] * vrel[0] + mass * grav[0]
            fy = fsp[1] + cdiag[1] * vrel[1] + mass * grav[1]
            mz = fsp[2] + cdiag[2] * vrel[2]
            ufx = (mass * u[0] + h * fx) / mt
            ufy = (mass * u[1] + h * fy) / mt
            ufw = (inertia * u[2] + h * mz) / it
            vf = math.sqrt(ufx * ufx + ufy * ufy)
            wf = abs(ufw)
            fn = fs if is_stuck else fk
            held = inside_ls(kind, mt * vf / h, it * wf / h, fn, radius, ratio, ell_m)
            if held:
                un = np.zeros(3)
            else:
                a, b = slip_twist(
                    kind, vf, wf, h * fk / mt, h * fk * radius / it, radius, ratio, ell_m
                )
                un = np.empty(3)
                if vf > 0.0:
                    un[0] = a * ufx / vf
                    un[1] = a * ufy / vf
                else:
                    un[0] = 0.0
                    un[1] = 0.0
                un[2] = b if ufw > 0.0 else -b
            now_stuck = un[0] == 0.0 and un[1] == 0.0 and un[2] == 0.0
            # energy account over the step, dotting the update with ua = (u- + u+)/2:
            # master work through spring and damper, friction -P.ua (P = Mt (u+ - u_f)),
            # damper h c (vrel - u+)(vrel - ua); exact but for the spring's midpoint
            ua0 = 0.5 * (u[0] + un[0])
            ua1 = 0.5 * (u[1] + un[1])
            ua2 = 0.5 * (u[2] + un[2])
            d_f -= mt * (un[0] - ufx) * ua0 + mt * (un[1] - ufy) * ua1 + it * (un[2] - ufw) * ua2
            w_in += h * (fsp[0] * vm[0] + fsp[1] * vm[1] + fsp[2] * vm[2])
            d_c += h * (
                cdiag[0] * (vrel[0] - un[0]) * (vrel[0] - ua0)
                + cdiag[1] * (vrel[1] - un[1]) * (vrel[1] - ua1)
                + cdiag[2] * (vrel[2] - un[2]) * (vrel[2] - ua2)
            )
            if relative:
                w_in += h * (
                    cdiag[0] * (vm[0] - un[0]) * vm[0]
                    + cdiag[1] * (vm[1] - un[1]) * vm[1]
                    + cdiag[2] * (vm[2] - un[2]) * vm[2]
                )
            if now_stuck != is_stuck and n_ev < max_events:
                ev_t[n_ev] = tm
                ev_k[n_ev] = STOP if now_stuck else RELEASE
                n_ev += 1
            elif now_stuck != is_stuck:
                status = EVENTS_FULL
            is_stuck = now_stuck
            u = un
            q = qm + 0.5 * h * u
            e = q - (master[k] + (t[k] + (j + 1) * h - t[k]) * vm)
            if pull_out > 0.0 and not lost and math.hypot(e[0], e[1]) > pull_out:
                lost = True
                if n_ev < max_events:
                    ev_t[n_ev] = tm
                    ev_k[n_ev] = LOST
                    n_ev += 1
            if skip_angle > 0.0 and not skipped and abs(e[2]) > skip_angle:
                skipped = True
                if n_ev < max_events:
                    ev_t[n_ev] = tm
                    ev_k[n_ev] = SKIP
                    n_ev += 1
        if status == STEP_LIMIT:
            pose[k + 1 :] = np.nan
            vel[k + 1 :] = np.nan
            break
        pose[k + 1] = q
        vel[k + 1] = u
        stuck[k + 1] = is_stuck
        e = q - master[k + 1]
        pot = 0.5 * (e @ (kmat @ e)) - mass * (grav[0] * q[0] + grav[1] * q[1])
        kin = 0.5 * (mvec[0] * (u[0] ** 2 + u[1] ** 2) + mvec[2] * u[2] ** 2)
        energy[k + 1, 0] = w_in
        energy[k + 1, 1] = pot + kin
        energy[k + 1, 2] = d_f
        energy[k + 1, 3] = d_c
    return pose, vel, stuck, energy, ev_t[:n_ev], ev_k[:n_ev], n_ev, status
