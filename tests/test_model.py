"""Linear models: Eq. (3), (4)-(7) against analytic forms and python-control."""

from __future__ import annotations

import math

import numpy as np
import pytest

from magclamp import (
    ClampParameters,
    InputError,
    equivalent_transfer_function,
    frequency_response,
    linearised_friction,
    transfer_function,
)


def test_transfer_function_is_eq3(clamp):
    g = transfer_function(clamp)
    num, den = (np.asarray(a).ravel() for a in (g.num[0][0], g.den[0][0]))
    np.testing.assert_allclose(num, [0.9, 14967.0], rtol=1e-15)
    np.testing.assert_allclose(den, [0.67, 0.9, 14967.0], rtol=1e-15)


def test_frequency_response_matches_python_control(clamp):
    f = np.logspace(-1, 3, 50)
    ours = frequency_response(clamp, f)
    theirs = np.array([complex(transfer_function(clamp)(2j * np.pi * fi)) for fi in f])
    np.testing.assert_allclose(ours, theirs, rtol=1e-12)
    g7 = equivalent_transfer_function(clamp, 300.0, coupling="grounded")
    ours7 = frequency_response(clamp, f, equivalent_damping=300.0, coupling="grounded")
    np.testing.assert_allclose(ours7, [complex(g7(2j * np.pi * fi)) for fi in f], rtol=1e-12)


def test_transmissibility_analytic_form(clamp):
    # |G| = sqrt(1 + (2 zeta r)^2) / sqrt((1 - r^2)^2 + (2 zeta r)^2) (Inman, base excitation)
    r = np.array([0.1, 0.5, 0.9, 1.0, 1.1, 2.0, 10.0])
    f = r * clamp.omega_n / (2 * np.pi)
    z = clamp.zeta
    expected = np.sqrt(1 + (2 * z * r) ** 2) / np.sqrt((1 - r**2) ** 2 + (2 * z * r) ** 2)
    np.testing.assert_allclose(np.abs(frequency_response(clamp, f)), expected, rtol=1e-12)


def test_equivalent_zero_reduces_to_eq3(clamp):
    g3 = transfer_function(clamp)
    g7 = equivalent_transfer_function(clamp, 0.0)
    for s in (1j, 100j, 1000j):
        assert complex(g7(s)) == pytest.approx(complex(g3(s)), rel=1e-15)


def test_textbook_amplitude_and_equivalent_damping_from_their_definitions():
    # Not the formulas re-typed: the amplitude must satisfy harmonic balance with zeta = 0,
    # X^2 (1 - r^2)^2 + b^2 = Y^2 with b = 4 F/(pi K) (the fundamental of the friction
    # square wave, Inman), and the equivalent damper must dissipate, by quadrature over
    # one cycle of X sin(w t), the work of the friction it replaces (4 F X, rubbed back
    # and forth over 2 X twice)
    from scipy.integrate import quad

    p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.0, friction_force=11.3)
    for y, f in [(2e-3, 2.0), (5e-3, 10.0), (3e-3, 40.0)]:
        w = 2 * math.pi * f
        r = w / p.omega_n
        b = 4 * 11.3 / (math.pi * 14967.0)  # the square wave's first Fourier coefficient
        lf = linearised_friction(p, y, f)
        x = lf.slave_amplitude
        assert x**2 * (1 - r * r) ** 2 + b * b == pytest.approx(y * y, rel=1e-12)
        period = 1 / f

        def speed(t, x=x, w=w):
            return x * w * math.cos(w * t)

        friction_work, _ = quad(lambda t: 11.3 * abs(speed(t)), 0, period, limit=200)
        assert friction_work == pytest.approx(4 * 11.3 * x, rel=1e-9)
        c_eq = lf.equivalent_damping
        damper_work, _ = quad(lambda t, c=c_eq: c * speed(t) ** 2, 0, period, limit=200)
        assert damper_work == pytest.approx(friction_work, rel=1e-9)


def test_textbook_amplitude_solves_the_quadratic_with_viscous_damping(clamp):
    y, f = 3e-3, 15.0
    lf = linearised_friction(clamp, y, f)
    r = 2 * math.pi * f / clamp.omega_n
    q = 2 * clamp.zeta * r
    b = 4 * clamp.friction_force / (math.pi * clamp.stiffness)
    x = lf.slave_amplitude
    # X^2 (1-r^2)^2 + (q X + b)^2 = Y^2 (1 + q^2)  (physics notes section 1)
    assert x**2 * (1 - r * r) ** 2 + (q * x + b) ** 2 == pytest.approx(
        y * y * (1 + q * q), rel=1e-13
    )


def test_paper_formula_is_the_printed_misprint():
    p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.0, friction_force=11.3)
    y, f = 2e-3, 50.0
    r = 2 * math.pi * f / p.omega_n
    b = 4 * 11.3 / (math.pi * 14967.0)
    printed = math.sqrt((y * y - b * b) / abs(1 - r * r))
    assert linearised_friction(p, y, f, formula="paper").slave_amplitude == pytest.approx(printed)
    # without friction the printed form gives Y/sqrt|1-r^2| instead of Y/|1-r^2|
    p0 = p.with_(friction_force=0.0)
    assert linearised_friction(p0, y, f, formula="paper").slave_amplitude == pytest.approx(
        y / math.sqrt(abs(1 - r * r))
    )
    assert linearised_friction(p0, y, f).slave_amplitude == pytest.approx(y / abs(1 - r * r))


def test_below_breakaway_is_no_motion_never_nan(clamp):
    for formula in ("textbook", "paper"):
        lf = linearised_friction(clamp, 0.9 * clamp.breakaway_amplitude, 3.0, formula=formula)
        assert lf.moves is False
        assert lf.slave_amplitude == 0.0
        assert lf.equivalent_damping is None


def test_bad_arguments(clamp):
    with pytest.raises(InputError, match="`frequency` must be > 0 Hz"):
        linearised_friction(clamp, 1e-3, 0.0)
    with pytest.raises(InputError, match="`formula`"):
        linearised_friction(clamp, 1e-3, 1.0, formula="other")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="`coupling`"):
        equivalent_transfer_function(clamp, 1.0, coupling="x")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="frequency"):
        frequency_response(clamp, [-1.0])


def test_amplitude_is_a_deprecated_alias_of_slave_amplitude():
    # `amplitude` names the master in every argument list; the result's old name stays
    # readable for scripts, with a warning
    p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.909, friction_force=11.3)
    lf = linearised_friction(p, 2e-3, 20.0)
    with pytest.warns(DeprecationWarning, match="slave_amplitude"):
        assert lf.amplitude == lf.slave_amplitude
