"""Compiled kernels for simulating the slave (numba, cached on disk).

Within one sample interval the master moves linearly, ``u(tau) = u_k + s tau``. For
the base-excited oscillator with a constant extra force ``-f`` (Coulomb friction
``f = sigma F_k``) and a damper ``c_abs`` to ground,

    m x'' + c_rel (x' - u') + c_abs x' + k (x - u) = -f,

the particular solution is ``x_p = u(tau) - (c_abs s + f) / k`` and the deviation
``e = x - x_p`` is a free damped oscillator. Propagating ``(e, e')`` by the closed-form
matrix exponential makes every step exact (for input linear between samples, as in
``scipy.signal.lsim``) and independent of the step size.

Event codes: 0 stick, +1 slip forward, -1 slip backward.
"""

from __future__ import annotations

import math

import numba
import numpy as np

STICK = 0
SLIP_FORWARD = 1
SLIP_BACKWARD = -1
#: A slip's acceleration within this share of the positions' and velocities' terms it is
#: made of (16 ulp: e0 = x - u - d loses their digits) is taken as zero: ~1e-12 m/s^2
#: for a clamp, against 6.5e-15 m/s^2 of rounding in a refused noise draw.
ACCEL_ROUNDING = 16 * 2.220446049250313e-16


@numba.njit(cache=True, inline="always")
def _propagator(wn: float, zeta: float, tau: float) -> tuple[float, float]:
    """Return ``(Ec, Es)`` with ``exp(A tau) = Ec I + Es (A + zeta wn I)``.

    ``A = [[0, 1], [-wn^2, -2 zeta wn]]``; valid for every damping ratio.
    """
    a = zeta * wn
    if zeta < 1.0:
        wd = wn * math.sqrt(1.0 - zeta * zeta)
        em = math.exp(-a * tau)
        return em * math.cos(wd * tau), em * math.sin(wd * tau) / wd
    if zeta == 1.0:
        em = math.exp(-a * tau)
        return em, em * tau
    g = wn * math.sqrt(zeta * zeta - 1.0)
    if g * tau < 1.0:
        em = math.exp(-a * tau)
        return em * math.cosh(g * tau), em * math.sinh(g * tau) / g
    e1 = math.exp((-a + g) * tau)
    e2 = math.exp((-a - g) * tau)
    return 0.5 * (e1 + e2), 0.5 * (e1 - e2) / g


@numba.njit(cache=True)
def propagator_array(wn: float, zeta: float, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_propagator` at many durations ``tau``."""
    ec = np.empty_like(tau)
    es = np.empty_like(tau)
    for i in range(tau.shape[0]):
        ec[i], es[i] = _propagator(wn, zeta, tau[i])
    return ec, es


@numba.njit(cache=True, inline="always")
def _advance(
    e0: float, de0: float, wn: float, zeta: float, ec: float, es: float
) -> tuple[float, float]:
    """Free response ``(e, e')`` after the step whose propagator is ``(ec, es)``."""
    a = zeta * wn
    e = ec * e0 + es * (de0 + a * e0)
    de = ec * de0 + es * (-wn * wn * e0 - a * de0)
    return e, de


@numba.njit(cache=True)
def linear_kernel(
    t: np.ndarray, u: np.ndarray, prm: np.ndarray, state: np.ndarray, dt: float, out: tuple
) -> None:
    """Exact response of the linear base-excited oscillator to piecewise-linear ``u``.

    ``prm`` is ``(m, K, C_rel, C_abs)``, ``state`` the initial ``(x0, v0)``, ``out`` the
    arrays ``(x, v)`` it fills. ``dt > 0`` declares the grid uniform (its steps differ
    from ``dt`` only by rounding of the times) and uses ``dt`` for every step; ``dt = 0``
    uses each step as given.
    """
    mass, stiffness, c_rel, c_abs = prm[0], prm[1], prm[2], prm[3]
    x0, v0 = state[0], state[1]
    x_out, v_out = out
    n = t.shape[0]
    wn = math.sqrt(stiffness / mass)
    zeta = (c_rel + c_abs) / (2.0 * math.sqrt(stiffness * mass))
    x = x0
    v = v0
    x_out[0] = x
    v_out[0] = v
    h_prev = -1.0
    ec = 0.0
    es = 0.0
    for k in range(n - 1):
        h = dt if dt > 0.0 else t[k + 1] - t[k]
        if h != h_prev:
            ec, es = _propagator(wn, zeta, h)
            h_prev = h
        s = (u[k + 1] - u[k]) / h
        d = -c_abs * s / stiffness
        e, de = _advance(x - u[k] - d, v - s, wn, zeta, ec, es)
        x = e + u[k + 1] + d
        v = de + s
        x_out[k + 1] = x
        v_out[k + 1] = v


@numba.njit(cache=True, inline="always")
def _slip_state(
    tau: float, e0: float, de0: float, wn: float, zeta: float, s: float, sigma: float
) -> tuple[float, float, float, float]:
    """Deviation, its rate, and the signed velocity and acceleration ``sigma v, sigma a``."""
    ec, es = _propagator(wn, zeta, tau)
    e, de = _advance(e0, de0, wn, zeta, ec, es)
    dde = -wn * wn * e - 2.0 * zeta * wn * de
    return e, de, sigma * (s + de), sigma * dde


@numba.njit(cache=True)
def _first_root(
    lo: float,
    hi: float,
    e0: float,
    de0: float,
    wn: float,
    zeta: float,
    s: float,
    sigma: float,
    tol: float,
) -> float:
    """Root of ``sigma v`` in ``(lo, hi]`` given ``sigma v(lo) >= 0 > sigma v(hi)``.

    Safeguarded Newton (Newton steps inside the bracket, bisection otherwise).
    """
    x = 0.5 * (lo + hi)
    for _ in range(200):
        _, _, f, g = _slip_state(x, e0, de0, wn, zeta, s, sigma)
        if f >= 0.0:
            lo = x
        else:
            hi = x
        if hi - lo <= tol:
            break
        xn = x - f / g if g != 0.0 else 0.5 * (lo + hi)
        if not (lo < xn < hi):
            xn = 0.5 * (lo + hi)
        x = xn
    return hi


@numba.njit(cache=True)
def _root_of_accel(
    lo: float,
    hi: float,
    e0: float,
    de0: float,
    wn: float,
    zeta: float,
    s: float,
    sigma: float,
    tol: float,
) -> float:
    """Root of ``sigma a`` in ``(lo, hi)`` given ``sigma a(lo) < 0 < sigma a(hi)`` (bisection)."""
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        _, _, _, g = _slip_state(mid, e0, de0, wn, zeta, s, sigma)
        if g < 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= tol:
            break
    return 0.5 * (lo + hi)


@numba.njit(cache=True, inline="always")
def _below_rounding(
    g: float, wn: float, zeta: float, x: float, u: float, d: float, v: float, vp: float
) -> bool:
    """Whether a negative acceleration ``g`` is more than its terms' rounding below zero.

    ``x``, ``u`` and ``d`` are the positions the deviation ``e0`` is the difference of
    (the slave, the master, the offset of the particular solution), ``v`` and ``vp`` the
    velocities; called only on the branch that needs it, so the loop builds nothing.
    """
    size = wn * wn * (abs(x) + abs(u) + abs(d)) + 2.0 * zeta * wn * (abs(v) + abs(vp))
    return -g > ACCEL_ROUNDING * size


@numba.njit(cache=True)
def coulomb_kernel(
    t: np.ndarray,
    u: np.ndarray,
    f_ext: np.ndarray,
    has_force: bool,
    prm: np.ndarray,
    state: np.ndarray,
    dt: float,
    out: tuple,
    events: tuple,
) -> int:
    """Exact stick-slip response; returns the number of events (may exceed capacity).

    Returns ``-(k + 1)`` when the solution stops advancing in the interval after sample
    ``k`` (more than ``64 n + 10 000`` stick and slip pieces in all: parameters far
    outside a clamp's, e.g. a slave of 1e-30 kg).

    Friction acts on the slave's absolute velocity: kinetic ``F_k`` while sliding,
    static ``F_s >= F_k`` to hold it while the force ``K (u - x) + C u' + F`` stays
    within ``F_s``. ``f_ext`` is an external force on the slave (an impact hammer),
    linear between samples like ``u``, read only when ``has_force``; with ``u`` and
    ``F`` linear in an interval the particular solution is ``u + (F - sigma F_k)/K -
    C F'/K^2``.

    ``prm`` is ``(m, K, C, F_k, F_s)`` (a row of :func:`coulomb_batch`'s), ``state`` the
    initial ``(x0, v0)``, ``out`` the arrays ``(x, v, stuck)`` it fills and ``events``
    ``(time, kind, x)`` the event store (its capacity their length).
    """
    mass, stiffness, damping, f_kinetic, f_static = prm[0], prm[1], prm[2], prm[3], prm[4]
    x0, v0 = state[0], state[1]
    x_out, v_out, stuck_out = out
    ev_t, ev_kind, ev_x = events
    n = t.shape[0]
    cap = ev_t.shape[0]
    wn = math.sqrt(stiffness / mass)
    zeta = damping / (2.0 * math.sqrt(stiffness * mass))
    if zeta < 1.0:
        h_sub = 0.5 * math.pi / (wn * math.sqrt(1.0 - zeta * zeta))
    else:
        h_sub = math.inf  # acceleration then has at most one zero on any interval
    x = x0
    v = v0
    if v > 0.0:
        mode = 1
    elif v < 0.0:
        mode = -1
    else:
        mode = 0
    n_ev = 0
    h_prev = -1.0
    ec_h = 0.0
    es_h = 0.0
    inv_k = 1.0 / stiffness  # products instead of divisions in the loop
    c_kk = damping * inv_k * inv_k
    inv_dt = 1.0 / dt if dt > 0.0 else 0.0
    x_out[0] = x
    v_out[0] = v
    stuck_out[0] = mode == 0
    pieces = 0
    max_pieces = 64 * n + 10_000
    for k in range(n - 1):
        if dt > 0.0:
            h = dt
            inv_h = inv_dt
        else:
            h = t[k + 1] - t[k]
            inv_h = 1.0 / h
        s = (u[k + 1] - u[k]) * inv_h
        if has_force:
            f0 = f_ext[k]
            phi = (f_ext[k + 1] - f0) * inv_h
        else:
            f0 = 0.0
            phi = 0.0
        tol = 4e-16 * (abs(t[k]) + h)
        tau = 0.0
        # the sample instant itself may hold a release (force jumps with the slope)
        while tau < h:
            pieces += 1
            if pieces > max_pieces:
                return -(k + 1)
            if mode == 0:
                force = stiffness * (u[k] + s * tau - x) + damping * s + f0 + phi * tau
                if abs(force) > f_static:
                    mode = 1 if force > 0.0 else -1
                else:
                    rate = stiffness * s + phi
                    if rate == 0.0:
                        tau = h
                        break
                    target = f_static if rate > 0.0 else -f_static
                    tr = tau + (target - force) / rate
                    if tr >= h:
                        tau = h
                        break
                    tau = max(tr, tau)
                    mode = 1 if rate > 0.0 else -1
                v = 0.0
                if n_ev < cap:
                    ev_t[n_ev] = t[k] + tau
                    ev_kind[n_ev] = mode
                    ev_x[n_ev] = x
                n_ev += 1
                continue
            # sliding in direction sigma from tau: deviation from the particular solution
            sigma = float(mode)
            d = (f0 - sigma * f_kinetic) * inv_k - c_kk * phi
            vp = s + phi * inv_k
            e0 = x - (u[k] + s * tau + phi * tau * inv_k) - d
            de0 = v - vp
            span = h - tau
            if tau == 0.0:
                if h != h_prev:
                    ec_h, es_h = _propagator(wn, zeta, h)
                    h_prev = h
                ec, es = ec_h, es_h
            else:
                ec, es = _propagator(wn, zeta, span)
            found = False
            troot = 0.0
            # an acceleration this close to zero is zero: a slip that starts where the force
            # meets F_s = F_k starts with none, and its rounding's sign once found a dip of
            # the velocity below zero at once (a stick and a slip at the same instant, again
            # and again, until the kernel gave up); its size is taken only when negative
            if span <= h_sub:
                eb, deb = _advance(e0, de0, wn, zeta, ec, es)
                fb = sigma * (vp + deb)
                gb = sigma * (-wn * wn * eb - 2.0 * zeta * wn * deb)
                ga = sigma * (-wn * wn * e0 - 2.0 * zeta * wn * de0)
                if fb < 0.0:
                    troot = _first_root(0.0, span, e0, de0, wn, zeta, vp, sigma, tol)
                    found = True
                elif ga < 0.0 < gb and _below_rounding(ga, wn, zeta, x, u[k] + s * tau, d, v, vp):
                    tm = _root_of_accel(0.0, span, e0, de0, wn, zeta, vp, sigma, tol)
                    _, _, fm, _ = _slip_state(tm, e0, de0, wn, zeta, vp, sigma)
                    if fm < 0.0:
                        troot = _first_root(0.0, tm, e0, de0, wn, zeta, vp, sigma, tol)
                        found = True
            else:
                a_sub = 0.0
                while a_sub < span:
                    b_sub = min(span, a_sub + h_sub)
                    _, _, fb, gb = _slip_state(b_sub, e0, de0, wn, zeta, vp, sigma)
                    if fb < 0.0:
                        troot = _first_root(a_sub, b_sub, e0, de0, wn, zeta, vp, sigma, tol)
                        found = True
                        break
                    _, _, _, ga = _slip_state(a_sub, e0, de0, wn, zeta, vp, sigma)
                    if ga < 0.0 < gb and _below_rounding(
                        ga, wn, zeta, x, u[k] + s * tau, d, v, vp
                    ):
                        tm = _root_of_accel(a_sub, b_sub, e0, de0, wn, zeta, vp, sigma, tol)
                        _, _, fm, _ = _slip_state(tm, e0, de0, wn, zeta, vp, sigma)
                        if fm < 0.0:
                            troot = _first_root(a_sub, tm, e0, de0, wn, zeta, vp, sigma, tol)
                            found = True
                            break
                    a_sub = b_sub
                eb, deb = _advance(e0, de0, wn, zeta, ec, es)
            if not found:
                x = eb + u[k + 1] + phi * h * inv_k + d
                v = deb + vp
                tau = h
                break
            e, _, _, _ = _slip_state(troot, e0, de0, wn, zeta, vp, sigma)
            tau = tau + troot
            x = e + u[k] + s * tau + phi * tau * inv_k + d
            v = 0.0
            force = stiffness * (u[k] + s * tau - x) + damping * s + f0 + phi * tau
            if abs(force) <= f_static and f_static > 0.0:
                mode = 0
            else:
                new = 1 if force > 0.0 else -1
                if new == mode:
                    # grazing touch of zero velocity: keep sliding past it
                    tau = min(h, tau + tol)
                    continue
                mode = new
            if n_ev < cap:
                ev_t[n_ev] = t[k] + tau
                ev_kind[n_ev] = mode
                ev_x[n_ev] = x
            n_ev += 1
        x_out[k + 1] = x
        v_out[k + 1] = v
        stuck_out[k + 1] = mode == 0
    return n_ev


@numba.njit(cache=True, parallel=True)
def coulomb_batch(
    t: np.ndarray,
    u: np.ndarray,
    prm: np.ndarray,
    init: np.ndarray,
    dt: float,
    x_out: np.ndarray,
    v_out: np.ndarray,
    stuck_out: np.ndarray,
    n_events: np.ndarray,
) -> None:
    """Run :func:`coulomb_kernel` for every row of ``prm`` (m, K, C, F_k, F_s) in parallel.

    ``u`` has one row per case; ``init`` holds (x0, v0) per case. Events are counted,
    not stored.
    """
    ev_t = np.empty(0)
    ev_k = np.empty(0, dtype=np.int8)
    f_ext = np.zeros(1)
    for i in numba.prange(prm.shape[0]):
        n_events[i] = coulomb_kernel(
            t, u[i], f_ext, False, prm[i], init[i], dt, (x_out[i], v_out[i], stuck_out[i]),
            (ev_t, ev_k, ev_t),
        )  # fmt: skip
