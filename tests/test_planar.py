"""The planar slave against independent oracles (planar notes, section 4).

Every reference is computed here by another method: quadrature of the pad's pressure for
the limit surface, the exact 1-D kernel and the event-driven solve_ivp reference for the
1-D and rotation-only reductions, the closed-form circle, Farkas et al.'s terminal ratio.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from magclamp import ClampParameters, simulate
from magclamp.errors import MagclampError, ParameterError
from magclamp.planar import PlanarParameters, simulate_planar
from magclamp.planar import _kernels as K
from magclamp.planar import _limit as L
from magclamp.planar import simulation as S
from magclamp.slave.reference import simulate_reference

# the paper's clamp at the 5 mm gap (physics notes, section 2) with a 40 mm pad
M, KR, C, FK = 0.67, 14967.0, 0.909, 11.3
INERTIA, KT, R = 1.2e-3, 30.0, 0.04


def clamp(**kw):
    base = dict(
        mass=M,
        inertia=INERTIA,
        stiffness=KR,
        rotational_stiffness=KT,
        damping=C,
        friction_force=FK,
        contact_radius=R,
    )
    base.update(kw)
    return PlanarParameters(**base)


def quad_ls(eps, ro=1.0, ri=0.0):
    """(F/(mu N), M/(mu N ro)) by direct quadrature of a uniform pad (independent)."""
    # twist: omega = 1 about the centre, v = eps * ro along x; element velocity
    # (v - w y, w x); friction force per unit normal load opposes it
    v = eps * ro
    area = math.pi * (ro**2 - ri**2)

    def comp(which):
        def f(r, phi):
            x, y = r * math.cos(phi), r * math.sin(phi)
            vx, vy = v - y, x
            s = math.hypot(vx, vy)
            if s == 0.0:
                return 0.0
            fx, fy = -vx / s, -vy / s
            val = fx if which == "fx" else x * fy - y * fx
            return val * r / area

        return integrate.dblquad(f, 0.0, 2 * math.pi, ri, ro, epsabs=1e-12, epsrel=1e-11)[0]

    return abs(comp("fx")), abs(comp("m")) / ro


@pytest.mark.parametrize("eps", [0.05, 0.3, 0.6530, 0.999, 1.0, 1.7, 4.0, 30.0, 2e4])
def test_disc_limit_surface_closed_form_against_quadrature(eps):
    f, m = L.disc_ls(eps)
    fq, mq = quad_ls(eps)
    assert f == pytest.approx(fq, rel=1e-7, abs=1e-9)
    assert m == pytest.approx(mq, rel=1e-7, abs=1e-12)


def test_disc_limit_surface_stays_finite_and_monotone_to_the_ends():
    eps = np.logspace(-300, 300, 601)
    fm = np.array([L.disc_ls(e) for e in eps])
    assert np.isfinite(fm).all()
    assert (np.diff(fm[:, 0]) >= 0).all() and (np.diff(fm[:, 1]) <= 0).all()


@pytest.mark.parametrize("eps", [0.2, 1.5])
def test_annulus_limit_surface_against_quadrature(eps):
    ratio = 0.5
    f, m = L.ls_point(L.ANNULUS, eps, ratio, 0.0)
    fq, mq = quad_ls(eps, 1.0, ratio)
    assert f == pytest.approx(fq, rel=1e-7)
    assert m == pytest.approx(mq, rel=1e-7)
    # pure spin: 2/3 (Ro^3 - Ri^3)/(Ro^2 - Ri^2) / Ro (the notes' annulus M_max)
    assert L.ls_point(L.ANNULUS, 0.0, ratio, 0.0)[1] == pytest.approx(
        2 / 3 * (1 - ratio**3) / (1 - ratio**2), rel=1e-14
    )


def _held(force_fraction, torque_fraction, seconds=10.0, fs=1000.0, **kw):
    p = clamp(static_friction_force=1.2 * FK, **kw)
    t = np.arange(int(seconds * fs) + 1) / fs
    master = np.zeros((t.size, 3))
    # the slave offset so that the magnets pull with the given share of the static surface
    fs_n = p.static_friction
    mmax_s = 2 / 3 * fs_n * R
    q0 = [force_fraction * fs_n / KR, 0.0, torque_fraction * mmax_s / KT]
    return q0, simulate_planar(p, t, master, initial_pose=q0)


def test_held_load_inside_the_static_surface_gives_exactly_zero_drift():
    # (0.6, 0.5) of (mu_s N, M_max,s): inside the disc's surface (0.6^2 + 0.5^2 < 1 and
    # below the disc curve); 10 s at 1 kHz
    q0, r = _held(0.6, 0.5)
    assert r.converged
    assert np.array_equal(r.pose, np.tile(q0, (r.t.size, 1)))  # not a nanometre of creep
    assert r.stuck.all() and len(r.events) == 0


def test_box_limits_are_wrong_the_combined_load_slips():
    # 0.9 mu_s N and 0.5 M_max,s are each within their own limit, but not together
    # (planar notes, section 2): the slave must move
    assert not L.inside_ls(L.DISC, 0.9, 0.5 * 2 / 3, 1.0, 1.0, 0.0, 0.0)
    q0, r = _held(0.9, 0.5, seconds=0.5)
    assert np.abs(r.pose[-1] - q0).max() > 1e-5
    assert r.events.names()[0] == "release"


def _sine_x(f=2.0, y=2e-3, seconds=2.0, fs=1e4, direction=0.0):
    t = np.arange(int(seconds * fs) + 1) / fs
    s = y * np.sin(2 * np.pi * f * t)
    return (
        t,
        s,
        np.column_stack([s * math.cos(direction), s * math.sin(direction), np.zeros_like(t)]),
    )


def test_one_dimensional_reduction_matches_the_exact_kernel_and_solve_ivp():
    t, s, master = _sine_x()
    r = simulate_planar(clamp(), t, master)
    one = simulate(ClampParameters(M, KR, C, FK), t, s, model="coulomb")
    ref = simulate_reference(ClampParameters(M, KR, C, FK), t, s)
    amp = 0.5 * (one.r2.max() - one.r2.min())
    # y and theta stay exactly zero (symmetric contact)
    assert np.abs(r.pose[:, 1:]).max() == 0.0
    # at the default step (1e-4 s): within 2e-4 of the amplitude of both oracles
    assert np.abs(r.pose[:, 0] - one.r2).max() < 2e-4 * amp
    assert np.abs(r.pose[:, 0] - ref.r2).max() < 2e-4 * amp


def test_one_dimensional_reduction_converges_at_second_order():
    # events located in the step, slips by the midpoint rule: the error falls 4x per
    # halving of the step (the exact 1-D kernel as the reference)
    t, s, master = _sine_x(seconds=1.0)
    one = simulate(ClampParameters(M, KR, C, FK), t, s, model="coulomb")
    errs = [
        np.abs(simulate_planar(clamp(), t, master, substeps=n).pose[:, 0] - one.r2).max()
        for n in (1, 2, 4)
    ]
    order = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert all(1.8 < o < 2.2 for o in order), (errs, order)


def test_rotation_only_reduction_is_the_1d_kernel_with_inertia_and_max_torque():
    t = np.arange(20001) / 1e4
    th = 0.08 * np.sin(2 * np.pi * 3.0 * t)
    p = clamp(rotational_damping=2e-3)
    r = simulate_planar(p, t, np.column_stack([np.zeros_like(t), np.zeros_like(t), th]))
    one = simulate(ClampParameters(INERTIA, KT, 2e-3, p.max_torque), t, th, model="coulomb")
    amp = 0.5 * (one.r2.max() - one.r2.min())
    assert np.abs(r.pose[:, :2]).max() == 0.0
    assert np.abs(r.pose[:, 2] - one.r2).max() < 2e-4 * amp


def test_circle_closed_form():
    # master on a circle rho at rate Omega, no damping, continuous slip: the slave runs
    # a circle rho_s lagging by phi with K rho sin(phi) = mu N,
    # rho_s (K - m Omega^2) = K rho cos(phi)  (planar notes, section 4)
    rho, om = 5e-3, 2 * np.pi * 3.0
    phi = math.asin(FK / (KR * rho))
    rho_s = KR * rho * math.cos(phi) / (KR - M * om**2)
    t = np.arange(int(0.5 * 1e5) + 1) / 1e5
    master = np.column_stack([rho * np.cos(om * t), rho * np.sin(om * t), np.zeros_like(t)])
    q0 = [rho_s * math.cos(-phi), rho_s * math.sin(-phi), 0.0]
    u0 = [-rho_s * om * math.sin(-phi), rho_s * om * math.cos(-phi), 0.0]
    r = simulate_planar(
        clamp(damping=0.0, rotational_damping=0.0), t, master, initial_pose=q0, initial_velocity=u0
    )
    radius = np.hypot(r.pose[:, 0], r.pose[:, 1])
    assert radius == pytest.approx(rho_s, rel=1e-4)
    err = math.sqrt(rho**2 + rho_s**2 - 2 * rho * rho_s * math.cos(phi))
    assert r.max_error == pytest.approx(err, rel=1e-4)
    assert not r.stuck.any()


def _free_disc(eps0, n=600001, dt=1e-6):
    w0 = 10.0
    t = np.arange(n) * dt
    args = S.pack(
        t,
        np.zeros((n, 3)),
        stiffness=np.zeros((3, 3)),
        damping=(0.0, 0.0, 0.0),
        relative=True,
        mass=1.0,
        inertia=0.5 * R**2,
        gravity=(0.0, 0.0),
        kind=K.DISC,
        friction=(1.0, 1.0),
        radius=R,
        ratio=0.0,
        pads=None,
        magnets=S._NO_MAGNETS,
        substeps=1,
        lost_at=(0.0, 0.0),
        q0=np.zeros(3),
        u0=np.array([eps0 * w0 * R, 0.0, w0]),
    )
    out = K.planar_kernel(*args)
    vel = out[1]
    v, w = np.hypot(vel[:, 0], vel[:, 1]), np.abs(vel[:, 2])
    moving = np.flatnonzero((v > 0) & (w > 0))
    return out[2][-1], moving, v / np.where(w > 0, w * R, 1.0)


@pytest.mark.parametrize("eps0", [0.5, 0.8])
def test_free_disc_stops_sliding_and_spinning_together_at_farkas_ratio(eps0):
    # Farkas, Bartels, Unger & Wolf, PRL 90 (2003): a free uniform disc sliding and
    # spinning stops both at once, v/(omega R) -> 0.6530 from either side
    stopped, moving, ratio = _free_disc(eps0)
    assert stopped and moving.size > 0
    before = [ratio[moving[-1] - k] for k in (30000, 3000, 300, 30)]
    dist = [abs(b - 0.6530) for b in before]
    assert dist == sorted(dist, reverse=True)  # drawn towards the fixed point
    assert dist[-1] < 1.5e-3


def test_farkas_ratio_is_a_fixed_point():
    _, moving, ratio = _free_disc(0.6530)
    assert np.abs(ratio[moving[:-30]] - 0.6530).max() < 1e-4


def test_energy_balance_and_dissipation_never_negative():
    t, _, master = _sine_x(f=5.0, seconds=1.0)
    master[:, 1] = 1e-3 * np.sin(2 * np.pi * 3.0 * t)
    master[:, 2] = 0.02 * np.sin(2 * np.pi * 4.0 * t)
    r = simulate_planar(clamp(gravity=(0.0, -9.81)), t, master)
    assert abs(r.energy_residual) < 1e-4 * r.work_in.max()
    assert (np.diff(r.friction_dissipation) >= -1e-15).all()
    assert (np.diff(r.damping_dissipation) >= -1e-15).all()


def test_mirrored_master_gives_mirrored_slave():
    t, _, master = _sine_x(seconds=0.5, direction=0.3)
    master[:, 2] = 0.03 * np.sin(2 * np.pi * 5 * t)
    a = simulate_planar(clamp(), t, master)
    mirrored = master * [1.0, -1.0, -1.0]
    b = simulate_planar(clamp(), t, mirrored)
    np.testing.assert_allclose(b.pose, a.pose * [1.0, -1.0, -1.0], rtol=0, atol=1e-15)


def test_lag_at_constant_feed_and_rest_within_the_dead_band():
    # straight line at constant feed: steady lag mu_k N / K with relative damping,
    # then at rest within mu_s N / K after the master stops (planar notes, section 4)
    fs = 1e4
    t = np.arange(int(3.0 * fs) + 1) / fs
    x = np.minimum(0.02 * t, 0.02 * 2.0)
    r = simulate_planar(clamp(damping=20.0), t, np.column_stack([x, 0 * x, 0 * x]))
    i = np.searchsorted(t, 1.9)
    assert -r.error[i, 0] == pytest.approx(FK / KR, rel=1e-4)
    assert r.stuck[-1] and r.residual_offset <= FK / KR * (1 + 1e-12)


@pytest.mark.parametrize(
    "kw,match",
    [
        ({"mass": 0.0}, "mass"),
        ({"inertia": -1.0}, "inertia"),
        ({"damping": -0.1}, "damping"),
        ({"static_friction_force": 5.0}, "static_friction_force"),
        ({"contact_radius": 0.0}, "contact_radius"),
        ({"stiffness_matrix": [[1, 2, 0], [0, 1, 0], [0, 0, 1]]}, "symmetric"),
        ({"stiffness_matrix": np.diag([1.0, -1.0, 1.0])}, "positive definite"),
        ({"contact": "sphere"}, "contact"),
    ],
)
def test_bad_parameters_are_refused_by_name(kw, match):
    with pytest.raises(ParameterError, match=match):
        clamp(**kw)


@pytest.mark.parametrize(
    "t,master,match",
    [
        (np.arange(5.0), np.zeros((4, 3)), "shape"),
        (np.arange(5.0), np.zeros((5, 4)), "shape"),
        (np.array([0, 1, 1, 2, 3.0]), np.zeros((5, 3)), "increasing"),
        (np.arange(5.0), np.array([[0, 0, 0]] * 4 + [[np.nan, 0, 0]]), "finite"),
    ],
)
def test_bad_master_is_refused(t, master, match):
    with pytest.raises(MagclampError, match=match):
        simulate_planar(clamp(), t, master)


def test_batch_is_bitwise_the_single_runs():
    t, _, master = _sine_x(seconds=0.3)
    masters = np.stack([master, master[:, [1, 0, 2]], 0.5 * master])
    plist = [clamp(), clamp(contact="annulus", inner_radius=0.02), clamp(contact="ellipsoid")]
    batch = S.simulate_planar_batch(plist, t, masters, workers=2)
    assert len(batch) == 3
    for p, m, r in zip(plist, masters, batch.results, strict=True):
        one = simulate_planar(p, t, m)
        assert np.array_equal(r.pose, one.pose) and np.array_equal(r.stuck, one.stuck)
    np.testing.assert_array_equal(batch.max_error, [r.max_error for r in batch.results])
    assert batch.converged.all()


def test_batch_refuses_mismatched_counts():
    t, _, master = _sine_x(seconds=0.01)
    with pytest.raises(MagclampError, match="equally many"):
        S.simulate_planar_batch([clamp(), clamp()], t, np.stack([master] * 3))
