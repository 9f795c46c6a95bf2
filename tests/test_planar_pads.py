"""Point pads: the exact friction step against an independent convex solver (SLSQP).

The step's twist minimises ``1/2 |u - u_f|_W^2 + h sum c_i |v_i(u)|``; its dual is the
projection of the held wrench onto the Minkowski sum of the pads' discs. Both are solved
here by scipy's SLSQP on the pad forces, which shares no code with the kernel.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import optimize

from magclamp import ClampParameters, simulate
from magclamp.errors import ParameterError
from magclamp.planar import PlanarParameters, simulate_planar
from magclamp.planar import _pads as K

M, KR, C, FK = 0.67, 14967.0, 0.909, 11.3
INERTIA, KT, RP = 1.2e-3, 30.0, 0.04
ANGLES = np.radians([90.0, 210.0, 330.0])
PADS = tuple((RP * math.cos(a), RP * math.sin(a)) for a in ANGLES)


def clamp(**kw):
    base = dict(
        mass=M,
        inertia=INERTIA,
        stiffness=KR,
        rotational_stiffness=KT,
        damping=C,
        friction_force=FK,
        contact="pads",
        pads=PADS,
    )
    base.update(kw)
    return PlanarParameters(**base)


def _bt(f, rx, ry):
    return np.array([f[:, 0].sum(), f[:, 1].sum(), np.sum(rx * f[:, 1] - ry * f[:, 0])])


def kernel_step(uf, w0, w2, h, c, rx, ry, warm=None):
    """The kernel's pads step on its packed pad matrix (columns 3, 4, 5: arms, forces)."""
    pads = np.zeros((c.size, 9))
    pads[:, 3], pads[:, 4], pads[:, 5] = rx, ry, c
    return K.pads_step(*uf, w0, w2, h, pads, 100, np.zeros(4) if warm is None else warm)


def slsqp_step(uf, w, h, c, rx, ry):
    """The step by the dual: pad forces in their discs nearest the held wrench."""
    z = w * uf / h
    n = c.size

    def obj(x):
        r = z - _bt(x.reshape(n, 2), rx, ry)
        return float(np.sum(r * r / w))

    cons = [
        {"type": "ineq", "fun": lambda x, i=i: c[i] ** 2 - x[2 * i] ** 2 - x[2 * i + 1] ** 2}
        for i in range(n)
    ]
    sol = optimize.minimize(
        obj,
        np.zeros(2 * n),
        constraints=cons,
        method="SLSQP",
        options={"ftol": 1e-16, "maxiter": 500},
    )
    return uf - h * _bt(sol.x.reshape(n, 2), rx, ry) / w


def primal(u, uf, w, h, c, rx, ry):
    return 0.5 * np.sum(w * (u - uf) ** 2) + h * np.sum(
        c * np.hypot(u[0] - u[2] * ry, u[1] + u[2] * rx)
    )


def test_pads_step_is_the_minimiser_found_by_an_independent_solver():
    rng = np.random.default_rng(1)
    w = np.array([M, M, INERTIA])
    h = 1e-4
    rx, ry = np.array(PADS).T.copy()
    c = np.array([0.5, 0.3, 0.2]) * FK  # unequal shares
    for _ in range(150):
        uf = rng.normal(size=3) * [0.01, 0.01, 0.3] * rng.choice([0.05, 0.2, 1.0, 3.0])
        ux, uy, uw, ok = kernel_step(uf, w[0], w[2], h, c, rx, ry)
        u = np.array([ux, uy, uw])
        ref = slsqp_step(uf, w, h, c, rx, ry)
        assert ok
        # never worse than the independent solver's point (to rounding) ...
        assert primal(u, uf, w, h, c, rx, ry) <= primal(ref, uf, w, h, c, rx, ry) * (1 + 1e-12)
        # ... and the same twist, to SLSQP's own accuracy (~1e-7 of the trial twist)
        scale = math.sqrt(np.sum(w * uf**2))
        assert math.sqrt(np.sum(w * (u - ref) ** 2)) < 1e-6 * scale


def _capacity_kernel(fd):
    rx, ry = np.array(PADS).T / RP
    c = np.full(3, 1 / 3)
    lo, hi = 0.0, 2.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        u = kernel_step(mid * fd, 1.0, 1.0, 1.0, c, rx, ry)
        lo, hi = (mid, hi) if u[:3] == (0.0, 0.0, 0.0) else (lo, mid)
    return lo


def _capacity_socp(fd):
    # the largest lam with lam * fd a sum of pad wrenches, |f_i| <= 1/3 (SLSQP)
    rx, ry = np.array(PADS).T / RP
    cons = [{"type": "eq", "fun": lambda x: _bt(x[:6].reshape(3, 2), rx, ry) - x[6] * fd}] + [
        {"type": "ineq", "fun": lambda x, i=i: 1 / 9 - x[2 * i] ** 2 - x[2 * i + 1] ** 2}
        for i in range(3)
    ]
    best = 0.0
    for seed in range(4):
        x0 = np.r_[np.random.default_rng(seed).normal(size=6) * 0.1, 0.1]
        sol = optimize.minimize(
            lambda x: -x[6], x0, constraints=cons, method="SLSQP", options={"ftol": 1e-14}
        )
        if sol.success:
            best = max(best, sol.x[6])
    return best


@pytest.mark.parametrize(("phi", "alpha"), [(0, 46), (0, 10), (30, 60), (90, 30), (60, 80)])
def test_limit_surface_of_three_pads_matches_a_conic_program(phi, alpha):
    # wrench direction: force at phi, (F, M/R_p) at alpha above the force axis
    p, a = math.radians(phi), math.radians(alpha)
    fd = np.array([math.cos(a) * math.cos(p), math.cos(a) * math.sin(p), math.sin(a)])
    assert _capacity_kernel(fd) == pytest.approx(_capacity_socp(fd), rel=1e-6)


def test_ellipsoid_overstates_three_pads_by_22_percent():
    # with the pads' own axes (mu N, mu N R_p) the ellipsoid's radius along
    # (F along x, M) at 46 deg is 1 where three pads hold 0.8166 (SLSQP: 0.81662)
    a = math.radians(46.0)
    lam = _capacity_kernel(np.array([math.cos(a), 0.0, math.sin(a)]))
    assert 1.0 / lam == pytest.approx(1.2246, abs=2e-4)


def test_held_load_on_pads_gives_exactly_zero_drift():
    p = clamp(static_friction_force=1.2 * FK)
    t = np.arange(10001) / 1e3  # 10 s at 1 kHz
    q0 = [0.5 * p.static_friction / KR, 0.1 * p.static_friction / KR, 0.4 * p.max_torque / KT]
    r = simulate_planar(p, t, np.zeros((t.size, 3)), initial_pose=q0)
    assert r.converged
    assert np.array_equal(r.pose, np.tile(q0, (t.size, 1)))
    assert r.stuck.all()


def test_pads_translating_are_the_exact_1d_kernel():
    # symmetric pads, master along x: every pad slides at the slave's speed, friction
    # mu N along -v; torques cancel: the 1-D stick-slip model
    t = np.arange(20001) / 1e4
    s = 2e-3 * np.sin(2 * np.pi * 2.0 * t)
    r = simulate_planar(clamp(), t, np.column_stack([s, 0 * s, 0 * s]))
    one = simulate(ClampParameters(M, KR, C, FK), t, s, model="coulomb")
    amp = 0.5 * (one.r2.max() - one.r2.min())
    assert r.converged
    assert np.abs(r.pose[:, 1:]).max() < 1e-12
    assert np.abs(r.pose[:, 0] - one.r2).max() < 2e-4 * amp


def test_pads_rotating_are_the_1d_kernel_with_torque_mu_n_r():
    t = np.arange(20001) / 1e4
    th = 0.08 * np.sin(2 * np.pi * 3.0 * t)
    p = clamp(rotational_damping=2e-3)
    assert p.max_torque == pytest.approx(FK * RP, rel=1e-15)  # sum mu N_i |p_i|
    r = simulate_planar(p, t, np.column_stack([0 * t, 0 * t, th]))
    one = simulate(ClampParameters(INERTIA, KT, 2e-3, FK * RP), t, th, model="coulomb")
    amp = 0.5 * (one.r2.max() - one.r2.min())
    assert r.converged
    assert np.abs(r.pose[:, :2]).max() < 1e-12
    assert np.abs(r.pose[:, 2] - one.r2).max() < 2e-4 * amp


def test_energy_balance_on_pads():
    t = np.arange(10001) / 1e4
    master = np.column_stack(
        [
            2e-3 * np.sin(2 * np.pi * 5 * t),
            1e-3 * np.sin(2 * np.pi * 3 * t),
            0.03 * np.sin(2 * np.pi * 4 * t),
        ]
    )
    r = simulate_planar(clamp(pad_shares=(2.0, 1.0, 1.0)), t, master)
    assert r.converged
    assert abs(r.energy_residual) < 1e-4 * r.work_in.max()
    assert (np.diff(r.friction_dissipation) >= -1e-15).all()


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"pads": None}, "needs `pads`"),
        ({"pads": ((0.0, 0.0), (0.0, 0.0))}, "distinct"),
        ({"pads": ((0.0, 0.0, 1.0),)}, "positions"),
        ({"pad_shares": (1.0, -1.0, 1.0)}, "> 0"),
        ({"pad_shares": (1.0, 1.0)}, "one finite share"),
        ({"contact": "disc"}, "need contact='pads'"),
    ],
)
def test_bad_pads_are_refused(kw, match):
    with pytest.raises(ParameterError, match=match):
        clamp(**kw)
