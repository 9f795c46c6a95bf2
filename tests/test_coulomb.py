"""Exact stick-slip simulation: against solve_ivp, Den Hartog, and its corner cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from magclamp import ClampParameters, simulate, simulate_batch
from magclamp.slave.reference import simulate_reference


def _compare(p, t, u):
    res = simulate(p, t, u, "coulomb")
    ref = simulate_reference(p, t, u)
    amp = 0.5 * np.ptp(ref.r2)
    return res, ref, float(np.max(np.abs(res.r2 - ref.r2)) / amp)


def _drive(t):
    return 3e-3 * np.sin(2 * np.pi * 2.0 * t) + 0.5e-3 * np.sin(2 * np.pi * 23.0 * t + 1.0)


@pytest.mark.parametrize("f_static", [11.3, 15.0, 25.0])
def test_matches_event_driven_solve_ivp(clamp, f_static):
    # issue 3: same trajectory as a tight-tolerance solve_ivp (rtol 1e-12) to 1e-6 of the
    # amplitude, with stick-slip, static > kinetic friction and a sampled (500 Hz) input
    p = clamp.with_(static_friction_force=f_static)
    t = np.arange(1001) / 500.0
    res, ref, err = _compare(p, t, _drive(t))
    assert err < 1e-6
    assert res.events.n_stops > 5
    np.testing.assert_array_equal(res.events.kind, ref.event_kinds)
    np.testing.assert_allclose(res.events.time, ref.event_times, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(res.stuck, ref.stuck)


def test_the_reference_acceleration_is_the_kernels(clamp):
    # the synthetic recordings read the slave's acceleration off whichever simulator moved
    # it: the reference's integrated right-hand side and the kernel's result must agree
    # (independent methods, same trajectory to 1e-6 of the amplitude) where the master's
    # velocity is the one both integrate, each interval's slope
    p = clamp.with_(static_friction_force=15.0)
    t = np.arange(1001) / 500.0
    u = _drive(t)
    res, ref, _ = _compare(p, t, u)
    slope = np.concatenate([[0.0], np.diff(u) / np.diff(t)])
    a = res.acceleration(slope)
    assert ref.a2 is not None and np.count_nonzero(ref.a2) > 100
    np.testing.assert_allclose(ref.a2, a, rtol=0, atol=1e-5 * np.max(np.abs(a)))


@pytest.mark.parametrize(
    ("params", "fs", "duration", "drive"),
    [
        # very soft spring: omega_n = 1.2 rad/s, master far above resonance
        (
            ClampParameters(
                mass=0.67,
                stiffness=1.0,
                damping=0.05,
                friction_force=1e-4,
                static_friction_force=2e-4,
            ),
            500.0,
            2.0,
            _drive,
        ),
        # very stiff spring: omega_n h ~ 1.9 rad per sample, sub-stepping inside intervals
        (
            ClampParameters(
                mass=0.67,
                stiffness=1e9,
                damping=0.0,
                friction_force=11.3,
                static_friction_force=12.0,
            ),
            20_000.0,
            0.02,
            lambda t: 1e-6 * np.sin(2 * np.pi * 200.0 * t),
        ),
        # overdamped
        (
            ClampParameters(mass=0.67, stiffness=14967.0, damping=500.0, friction_force=5.0),
            1000.0,
            1.0,
            _drive,
        ),
    ],
    ids=["soft", "stiff", "overdamped"],
)
def test_extreme_springs_match_solve_ivp(params, fs, duration, drive):
    t = np.arange(round(duration * fs) + 1) / fs
    _, _, err = _compare(params, t, drive(t))
    assert err < 1e-6


@pytest.mark.parametrize(("y", "f"), [(2e-3, 20.0), (2e-3, 50.0), (5e-3, 30.0)])
def test_long_harmonic_run_reaches_den_hartog(clamp, y, f):
    # brute force, no shooting: 2500 cycles from rest (zeta = 0.0045 needs ~1000 to settle);
    # the last cycle's amplitude against the exact continuous solution (physics notes
    # section 2). 400 samples per cycle: the linear interpolation of the sine costs about
    # (2 pi/400)^2/12 = 2e-5 relative, so the tolerance here is 1e-4.
    n = 400
    t = np.arange(2500 * n + 1) / (n * f)
    res = simulate(clamp, t, y * np.sin(2 * np.pi * f * t))
    last = res.r2[-n - 1 :]
    from magclamp import steady_state

    exact = steady_state(clamp, y, f, simulate=False).amplitude_exact
    assert 0.5 * np.ptp(last) == pytest.approx(exact, rel=1e-4)


def test_master_at_rest(clamp):
    t = np.arange(1000) / 1000.0
    res = simulate(clamp, t, np.full(t.size, 2e-3))
    assert np.all(res.r2 == 2e-3) and np.all(res.v2 == 0.0) and res.stuck.all()
    assert len(res.events) == 0
    assert res.stick_fraction == 1.0


def test_below_breakaway_slave_never_moves(clamp):
    # K Y + C Y omega < F_s: the spring-plus-damper force never reaches static friction
    t = np.arange(5000) / 1000.0
    y = 0.9 * clamp.static_friction / math.hypot(clamp.stiffness, clamp.damping * 2 * np.pi * 3)
    res = simulate(clamp, t, y * np.sin(2 * np.pi * 3.0 * t))
    assert np.all(res.r2 == 0.0) and res.stuck.all() and len(res.events) == 0


def test_friction_far_above_the_drive(clamp):
    t = np.arange(2000) / 1000.0
    res = simulate(clamp.with_(friction_force=1e4), t, 5e-3 * np.sin(2 * np.pi * 5.0 * t))
    assert np.all(res.r2 == 0.0) and res.max_error == pytest.approx(5e-3, rel=1e-3)


def test_zero_friction_equals_the_linear_model(clamp):
    p = clamp.with_(friction_force=0.0)
    t = np.arange(4000) / 2000.0
    u = _drive(t)
    a = simulate(p, t, u, "coulomb")
    b = simulate(p, t, u, "none")
    np.testing.assert_array_equal(a.r2, b.r2)
    assert not a.stuck.any()


def test_tiny_friction_converges_to_the_linear_model(clamp):
    # the Coulomb kernel itself (not the zero-friction shortcut): the difference is bounded
    # by the friction's static deflection scale F_k/K, here 1e-9 m
    t = np.arange(4000) / 2000.0
    u = _drive(t)
    a = simulate(clamp.with_(friction_force=1e-5 * clamp.stiffness * 1e-9 / 1e-5), t, u)
    b = simulate(clamp, t, u, "none")
    assert np.max(np.abs(a.r2 - b.r2)) < 50 * 1e-9


def test_events_exactly_on_samples_change_nothing(clamp):
    # exactness for input linear between samples: adding samples on the same piecewise-
    # linear master (here exactly at the event times of a first run) changes nothing
    p = clamp.with_(static_friction_force=14.0)
    t = np.arange(1001) / 500.0
    u = _drive(t)
    first = simulate(p, t, u)
    t2 = np.union1d(t, first.events.time)
    u2 = np.interp(t2, t, u)
    second = simulate(p, t2, u2)
    idx = np.searchsorted(t2, t)
    np.testing.assert_allclose(second.r2[idx], first.r2, rtol=0, atol=1e-12 * np.ptp(u))
    np.testing.assert_allclose(second.events.time, first.events.time, rtol=0, atol=1e-11)
    np.testing.assert_array_equal(second.events.kind, first.events.kind)


def test_long_run_has_no_drift(clamp):
    # 600 s at 1 kHz of stick-slip, then the master stops: the final stuck position stays
    # put exactly, and the periodic part repeats cycle after cycle
    f = 2.0
    t = np.arange(600_001) / 1000.0
    u = 3e-3 * np.sin(2 * np.pi * f * t)
    res = simulate(clamp, t, u)
    per = 500  # samples per cycle
    early = res.r2[100 * per : 101 * per]
    late = res.r2[-per - 1 : -1]
    np.testing.assert_allclose(late, early, rtol=0, atol=1e-12)


def test_lag_statistics(clamp):
    t = np.arange(40_001) / 10_000.0
    res = simulate(clamp, t, 3e-3 * np.sin(2 * np.pi * 1.0 * t))
    # at 1 Hz the motion is quasi-static: the lag never exceeds F_s/K by more than the
    # ringing after release, of order Y omega / omega_n
    assert res.max_error < clamp.dead_band + 3e-3 * 2 * np.pi / clamp.omega_n
    assert 0 < res.rms_error < res.max_error
    assert 0.0 < res.stick_fraction < 1.0
    # the dragged slave stops about once per natural period while the master is slow
    # (not just at the two reversals); the independent solve_ivp reference counts the same
    ref = simulate_reference(clamp, t[::10], res.r1[::10])
    coarse = simulate(clamp, t[::10], res.r1[::10])
    assert coarse.events.n_stops == int(np.count_nonzero(ref.event_kinds == 0))
    assert res.stops_per_cycle(1.0) > 2.0
    summ = res.summary()
    assert summ["n_stops"] == res.events.n_stops


def test_jump_size_with_static_friction(clamp):
    # feed at constant speed V with F_s > F_k, no damping. After release the lag
    # w = r2 - r1 oscillates about -F_k/K from -F_s/K with w' = -V, so the slip ends at
    # theta = omega_n tau = 2 pi - 2 atan(omega_n D / V), D = (F_s - F_k)/K, having moved
    # the slave V theta/omega_n + D (1 - cos theta) - (V/omega_n) sin theta (analytic).
    # As V -> 0 this tends to 2 D, the textbook stick-slip jump.
    fs_, v = 20.0, 0.01
    p = clamp.with_(static_friction_force=fs_, damping=0.0)
    t = np.arange(200_001) / 100_000.0
    res = simulate(p, t, v * t)
    jumps = res.events.jump_sizes()
    assert jumps.size >= 3
    wn, d = p.omega_n, (fs_ - 11.3) / p.stiffness
    theta = 2 * np.pi - 2 * np.arctan(wn * d / v)
    expected = v * theta / wn + d * (1 - np.cos(theta)) - v / wn * np.sin(theta)
    np.testing.assert_allclose(jumps, expected, rtol=1e-9)


def test_batch_equals_single_runs(clamp):
    t = np.arange(2001) / 1000.0
    u = _drive(t)
    plist = [clamp, clamp.with_(static_friction_force=15.0), clamp.with_(stiffness=7870.0)]
    batch = simulate_batch(plist, t, u)
    for i, p in enumerate(plist):
        single = simulate(p, t, u)
        np.testing.assert_array_equal(batch.r2[i], single.r2)
        np.testing.assert_array_equal(batch.stuck[i], single.stuck)
        assert batch.n_events[i] == len(single.events)
    assert batch.max_error.shape == (3,)


def test_initial_state_is_honoured(clamp):
    t = np.arange(100) / 1000.0
    res = simulate(clamp, t, np.zeros(t.size), initial_position=1e-3, initial_velocity=0.05)
    assert res.r2[0] == 1e-3 and res.v2[0] == 0.05
    assert res.events.kind[0] == 0 or not res.stuck[0]


def test_a_release_at_static_equal_to_kinetic_friction_is_one_slip():
    # found in bench_calibration's lab 40 016 (21 Dec): with F_s = F_k a slip starts with
    # no acceleration, and its rounding's sign (-6.5e-15 m/s^2) made the kernel find the
    # velocity's dip below zero at once, stick, slip again, ... 9 events at one instant
    # here, and more than 64 pieces a sample (a refusal) in the noise draw these four
    # samples come from (its samples 13 132-13 135, the slave stuck 0.903 mm behind)
    t = np.array([2.6264, 2.6266, 2.6268, 2.627])
    u = np.array([-0.00610541253145889, -0.00610576023538731, -0.00610604030146369,
                  -0.00610625185876226])  # fmt: skip
    p = ClampParameters(0.67, 1.3428158951309499e04, 1.0540402691669932, 1.2136979143208265e01)
    x0 = -0.005202272971260256
    res = simulate(p, t, u, initial_position=x0)
    ref = simulate_reference(p, t, u, initial_position=x0)  # solve_ivp, brentq: no such dip
    np.testing.assert_array_equal(res.events.kind, ref.event_kinds)
    assert list(ref.event_kinds) == [-1]  # one release backwards, no stick after it
    np.testing.assert_allclose(res.events.time, ref.event_times, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.v2, ref.v2, rtol=1e-9, atol=1e-15)
    # and it is the limit of F_s just above F_k (where the slip starts with an acceleration)
    above = simulate(p.with_(static_friction_force=p.friction_force * (1 + 1e-9)), t, u,
                     initial_position=x0)  # fmt: skip
    np.testing.assert_allclose(res.r2, above.r2, rtol=0, atol=1e-15)


def test_a_kernel_that_gives_up_names_the_time_and_does_not_blame_a_clamp(clamp, monkeypatch):
    # the kernel's refusal on lab 40 016's draw blamed the mass, stiffness and damping of a
    # clamp whose parameters were a clamp's; the kernel now says in which interval it gave
    # up (-(k + 1)), and a clamp's parameters get a message that says where the fault is
    from magclamp.errors import InputError
    from magclamp.slave import _kernels

    t = np.arange(100) / 1000.0
    monkeypatch.setattr(_kernels, "coulomb_kernel", lambda *a: -(41 + 1))
    with pytest.raises(InputError, match=r"t = 0\.041 s .* are a clamp's, so the input"):
        simulate(clamp.with_(friction_force=5.0), t, 1e-3 * np.sin(20 * t))
    odd = clamp.with_(mass=1e-30, friction_force=5.0)
    with pytest.raises(InputError, match="far outside a clamp's; check the mass"):
        simulate(odd, t, 1e-3 * np.sin(20 * t))
