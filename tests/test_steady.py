"""Exact steady state: the physics notes' reference values, Den Hartog, the boundary."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from magclamp import den_hartog, nonstop_boundary, regime_map, steady_state


@pytest.mark.parametrize(
    ("y", "f", "x_mm"),
    [
        (2e-3, 20.0, 6.0770),  # physics notes section 2: exact, no stops
        (2e-3, 50.0, 0.4798),
        (5e-3, 30.0, 8.2466),
    ],
)
def test_reference_values_from_the_notes(clamp, y, f, x_mm):
    s = steady_state(clamp, y, f)
    assert s.regime == "continuous"
    # printed to 5 significant figures: half a unit in the last place
    assert s.amplitude_exact * 1e3 == pytest.approx(x_mm, abs=5e-5)
    # the simulated periodic orbit agrees with the exact solution to 1e-6 (issue 3)
    assert s.amplitude_simulated == pytest.approx(s.amplitude_exact, rel=1e-6)
    assert s.stops_per_cycle == 0


def test_equivalent_damping_is_off_by_about_40_percent_with_stops(clamp):
    # physics notes section 2: 2 mm at 2 Hz, the equivalent formula errs by ~40 %
    s = steady_state(clamp, 2e-3, 2.0)
    assert s.regime == "stick-slip"
    assert s.amplitude_exact is None
    assert s.stops_per_cycle >= 2
    err = s.amplitude_equivalent / s.amplitude_simulated - 1.0
    assert 0.35 < err < 0.45


@pytest.mark.parametrize("r", [0.3, 0.45, 0.7, 0.95, 1.3, 2.0, 4.0])
@pytest.mark.parametrize("beta", [0.0, 0.05, 0.2, 0.4])
def test_zero_damping_matches_den_hartogs_closed_form(r, beta):
    # Den Hartog (1931): X/x_st = sqrt(V^2 - beta^2 U^2) where the motion has no stops
    v = 1 / (1 - r * r)
    u = math.sin(math.pi / r) / (r * (1 + math.cos(math.pi / r)))
    sol = den_hartog(r, 0.0, beta)
    if beta < nonstop_boundary(r) * 0.999:
        assert sol.exists
        assert sol.amplitude_ratio == pytest.approx(
            math.sqrt(v * v - beta * beta * u * u), rel=1e-11
        )
    elif beta > nonstop_boundary(r) * 1.001:
        assert not sol.exists


@pytest.mark.parametrize("r", [0.35, 0.6, 0.8, 1.2, 1.8, 3.0, 6.0])
def test_velocity_sign_check_switches_at_the_published_boundary(r):
    # Marino & Cicirello (2020) boundary vs the independent velocity-sign check
    bb = nonstop_boundary(r)
    assert den_hartog(r, 0.0, bb * 0.998).exists
    assert not den_hartog(r, 0.0, bb * 1.002).exists


def test_boundary_limits():
    # notes section 2: beta_b -> pi/4 at r = 1 and -> 1/sqrt(1 + pi^2/4) as r -> inf
    assert nonstop_boundary(1.0 + 1e-6) == pytest.approx(math.pi / 4, rel=1e-4)
    assert nonstop_boundary(1000.0) == pytest.approx(1 / math.sqrt(1 + math.pi**2 / 4), rel=1e-4)


def test_no_friction_gives_the_linear_transmissibility(clamp):
    p = clamp.with_(friction_force=0.0)
    for f in (5.0, 20.0, 40.0):
        r = 2 * math.pi * f / p.omega_n
        q = 2 * p.zeta * r
        expected = math.sqrt((1 + q * q) / ((1 - r * r) ** 2 + q * q))
        s = steady_state(p, 1e-3, f)
        assert s.amplitude_exact / 1e-3 == pytest.approx(expected, rel=1e-11)


def test_no_motion_criterion(clamp):
    # the slave never moves when Y sqrt(K^2 + (C omega)^2) <= F_s (notes section 2)
    y_crit = 11.3 / math.hypot(14967.0, 0.9 * 2 * math.pi * 3.0)
    below = steady_state(clamp, 0.999 * y_crit, 3.0)
    above = steady_state(clamp, 1.01 * y_crit, 3.0)
    assert below.regime == "no-motion"
    assert below.amplitude_exact == 0.0 and below.amplitude_simulated == 0.0
    assert above.regime == "stick-slip"
    assert above.amplitude_simulated > 0.0


def test_quasi_static_limit(clamp):
    # very slow motion: amplitude Y - F_k/K, lag up to F_k/K (notes section 2). The
    # dynamic correction is of the order of the ringing after each release, Y omega/omega_n.
    y, f = 5e-3, 0.01
    s = steady_state(clamp, y, f)
    tol = y * 2 * math.pi * f / clamp.omega_n
    assert abs(s.amplitude_simulated - (y - clamp.dead_band)) < tol
    assert abs(s.max_error - clamp.dead_band) < tol


def test_as_dict_has_the_cli_keys(clamp):
    d = steady_state(clamp, 2e-3, 2.0).as_dict()
    for key in (
        "regime",
        "amplitude_exact",
        "amplitude_equivalent",
        "amplitude_paper_formula",
        "amplitude_simulated",
        "omega_n",
        "zeta",
        "breakaway_amplitude",
        "dead_band",
    ):
        assert key in d
    assert d["amplitude_exact"] is None


def test_regime_map_agrees_with_steady_state(clamp):
    f = np.array([1.0, 20.0, 50.0])
    a = np.array([0.5e-3, 2e-3])
    rm = regime_map(clamp, f, a)
    for i, y in enumerate(a):
        for j, fj in enumerate(f):
            assert rm.regime[i, j] == steady_state(clamp, y, fj, simulate=False).regime
    assert rm.codes().shape == (2, 3)


def test_static_friction_can_hold_at_reversal(clamp):
    # below resonance (r = 0.5) the net force at reversal is small: with F_s well above F_k
    # static friction holds the slave there, though it still moves (P0 = 74.8 N > F_s)
    y, f = 5e-3, 0.5 * clamp.omega_n / (2 * math.pi)
    assert steady_state(clamp, y, f, simulate=False).regime == "continuous"
    held = steady_state(clamp.with_(static_friction_force=40.0), y, f)
    assert held.regime == "stick-slip"
    assert held.stops_per_cycle >= 1


def test_coexisting_orbits_with_static_friction(clamp):
    # F_s = 20 N: Den Hartog's continuous orbit exists and is stable (the simulation
    # started on it keeps it); started from rest, the slave settles on a stick-slip orbit
    y, f = 5e-3, 0.5 * clamp.omega_n / (2 * math.pi)
    s = steady_state(clamp.with_(static_friction_force=20.0), y, f)
    assert s.regime == "continuous"
    assert s.amplitude_simulated == pytest.approx(s.amplitude_exact, rel=1e-6)
    assert s.stops_per_cycle == 0
    assert s.coexisting is True
    assert s.amplitude_from_rest != pytest.approx(s.amplitude_exact, rel=1e-4)
    plain = steady_state(clamp, y, f)
    assert plain.coexisting is False


def test_phase_lag_without_friction_is_the_linear_transfer_function():
    # no friction: Den Hartog's motion is the linear response of Eq. 3, whose lag is
    # -arg G(j omega) with G = (C s + K)/(m s^2 + C s + K) (python-control, independent)
    import control

    from magclamp import ClampParameters

    p = ClampParameters(mass=0.67, stiffness=14967.0, damping=20.0, friction_force=0.0)
    g = control.tf([p.damping, p.stiffness], [p.mass, p.damping, p.stiffness])
    for f in (5.0, 23.0, 40.0):
        st = steady_state(p, 2e-3, f, simulate=False)
        lag = -float(np.angle(g(2j * np.pi * f)))
        assert st.phase_exact == pytest.approx(lag, abs=1e-6)
        assert st.phase_equivalent == pytest.approx(lag, abs=1e-9)


def test_steady_state_json_has_the_phases(capsys):
    from magclamp.cli import main

    clamp = ["--mass", "0.67", "--stiffness", "14967", "--damping", "0.909", "--friction", "11.3"]
    args = ["steady-state", *clamp, "--amplitude", "5mm", "--frequency", "30Hz", "--json"]
    assert main(args) == 0
    d = json.loads(capsys.readouterr().out)
    assert {"phase_exact", "phase_equivalent"} <= set(d)


def test_phase_exact_is_the_first_harmonic_of_the_exact_response():
    # issue 20: a lock-in amplifier, an FRF and published transmissibilities give the
    # phase of the first harmonic, not the lag of the turning points. Reference: the
    # event-driven solve_ivp integrator (independent of the kernel and the shooting), run
    # from rest on a stick-slip orbit (each stop forgets the start), the fundamental of its
    # last two cycles by least squares
    from magclamp import ClampParameters
    from magclamp.slave.reference import simulate_reference

    p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.909, friction_force=11.3)
    y, f = 5e-3, 5.0
    st = steady_state(p, y, f)
    assert st.regime == "stick-slip" and st.phase_turning_point is None
    t = np.arange(20001) / 1e4  # 10 cycles
    r1 = y * np.sin(2 * np.pi * f * t)
    ref = simulate_reference(p, t, r1)
    last = t >= t[-1] - 2 / f
    basis = np.column_stack([np.sin(2 * np.pi * f * t[last]), np.cos(2 * np.pi * f * t[last])])
    a, b = np.linalg.lstsq(basis, ref.r2[last], rcond=None)[0]
    lag = -math.atan2(b, a)  # r2 ~ A sin(omega t - lag)
    assert st.phase_exact == pytest.approx(lag, abs=2e-3)
