"""Linear models in simulate(): exact for piecewise-linear input, as scipy.signal.lsim."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg
import scipy.signal

from magclamp import ClampParameters, InputError, simulate


def _master(t):
    # starts at 0: lsim's zero state (slave at 0, velocity (C/m) u[0]) is then the slave at rest
    return 2e-3 * np.sin(2 * np.pi * 3.0 * t) + 0.4e-3 * np.sin(2 * np.pi * 27.0 * t)


def test_none_matches_lsim_to_1e_9(clamp):
    t = np.arange(20000) / 10_000.0
    u = _master(t)
    _, y, _ = scipy.signal.lsim(([0.9, 14967.0], [0.67, 0.9, 14967.0]), u, t)
    res = simulate(clamp, t, u, "none", initial_position=0.0)
    assert np.max(np.abs(res.r2 - y)) <= 1e-9 * np.max(np.abs(y))


def test_none_matches_control_forced_response(clamp):
    t = np.arange(5000) / 5_000.0
    u = _master(t)
    ref = control.forced_response(control.tf([0.9, 14967.0], [0.67, 0.9, 14967.0]), t, u)
    res = simulate(clamp, t, u, "none", initial_position=0.0)
    assert np.max(np.abs(res.r2 - ref.outputs)) <= 1e-9 * np.max(np.abs(ref.outputs))


def _augmented_expm_reference(params, t, u, c_rel, c_abs, x0, v0):
    """Independent: 4x4 augmented matrix exponential per step (first-order hold)."""
    m, k = params.mass, params.stiffness
    a = np.array([[0.0, 1.0], [-k / m, -(c_rel + c_abs) / m]])
    b_u = np.array([0.0, k / m])
    b_du = np.array([0.0, c_rel / m])
    z = np.array([x0, v0])
    out = [z[0]]
    for i in range(t.size - 1):
        h = t[i + 1] - t[i]
        s = (u[i + 1] - u[i]) / h
        big = np.zeros((4, 4))
        big[:2, :2] = a
        big[:2, 2] = b_u
        big[:2, 3] = b_du
        big[2, 3] = 1.0  # d u / d t = s, d s / d t = 0
        e = scipy.linalg.expm(big * h)
        z = e[:2, :2] @ z + e[:2, 2] * u[i] + e[:2, 3] * s
        out.append(z[0])
    return np.array(out)


def test_nonuniform_grid_matches_matrix_exponential_reference(clamp):
    rng = np.random.default_rng(7)
    t = np.cumsum(rng.uniform(2e-4, 3e-3, 800))
    u = _master(t)
    res = simulate(clamp, t, u, "none")
    ref = _augmented_expm_reference(clamp, t, u, clamp.damping, 0.0, u[0], 0.0)
    assert np.max(np.abs(res.r2 - ref)) <= 1e-10 * np.max(np.abs(ref))


def test_grounded_equivalent_matches_reference(clamp):
    t = np.arange(3000) / 2000.0
    u = _master(t)
    res = simulate(clamp, t, u, "equivalent", amplitude=2e-3, frequency=3.0, coupling="grounded")
    ceq = res.equivalent.equivalent_damping
    ref = _augmented_expm_reference(clamp, t, u, clamp.damping, ceq, u[0], 0.0)
    assert np.max(np.abs(res.r2 - ref)) <= 1e-10 * np.max(np.abs(ref))


def test_paper_equivalent_is_eq7_through_lsim(clamp):
    t = np.arange(8000) / 4000.0
    u = 2e-3 * np.sin(2 * np.pi * 2.0 * t)
    res = simulate(clamp, t, u, "equivalent", initial_position=0.0)
    lf = res.equivalent
    # the dominant component of a pure sine is that sine
    assert lf.master_amplitude == pytest.approx(2e-3, rel=1e-6)
    assert lf.frequency == pytest.approx(2.0, rel=1e-6)
    c = clamp.damping + lf.equivalent_damping
    _, y, _ = scipy.signal.lsim(([c, clamp.stiffness], [clamp.mass, c, clamp.stiffness]), u, t)
    assert np.max(np.abs(res.r2 - y)) <= 1e-9 * np.max(np.abs(y))


def test_equivalent_below_breakaway_keeps_the_slave_at_rest(clamp):
    t = np.arange(2000) / 1000.0
    u = 0.5e-3 * np.sin(2 * np.pi * 2.0 * t)
    res = simulate(clamp, t, u, "equivalent")
    assert not res.equivalent.moves
    assert np.all(res.r2 == u[0]) and res.stuck.all()


def test_free_undamped_oscillation_does_not_drift():
    # 1000 s of a free undamped oscillator (master at rest): energy is conserved exactly
    p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.0)
    t = np.arange(1_000_001) * 1e-3
    res = simulate(p, t, np.zeros_like(t), "none", initial_position=1e-3)
    energy = 0.5 * p.stiffness * res.r2**2 + 0.5 * p.mass * res.v2**2
    e0 = 0.5 * p.stiffness * 1e-6
    assert np.max(np.abs(energy / e0 - 1.0)) < 1e-9


@pytest.mark.parametrize(
    ("t", "r1", "message"),
    [
        ([0.0, 1.0, 1.0], [0.0, 0.0, 0.0], "strictly increasing"),
        ([0.0, 1.0, 2.0], [0.0, np.nan, 0.0], "`r1` must be finite; sample 1"),
        ([0.0, 1.0, 2.0], [0.0, 0.0], "same length"),
        ([0.0], [0.0], "at least 2 samples"),
        ([[0.0, 1.0]], [[0.0, 1.0]], "one-dimensional"),
    ],
)
def test_bad_input_raises_clear_errors(clamp, t, r1, message):
    for model in ("none", "equivalent", "coulomb"):
        with pytest.raises(InputError, match=message.replace("(", r"\(")):
            simulate(clamp, t, r1, model)


def test_unknown_model(clamp):
    with pytest.raises(InputError, match="`model` must be one of"):
        simulate(clamp, [0.0, 1.0], [0.0, 1.0], "magic")  # type: ignore[arg-type]
