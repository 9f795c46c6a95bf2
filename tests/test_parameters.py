"""ClampParameters: validation messages and derived quantities."""

from __future__ import annotations

import math

import pytest

from magclamp import ClampParameters, InputError, MagclampError, ParameterError


def test_derived_values_match_table1_5mm_row():
    # Table 1 (5 mm): K = 14967 N/m, m = 0.67 kg -> omega_n = 149.46 rad/s printed.
    p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.9090, friction_force=11.3)
    assert p.omega_n == pytest.approx(149.46, abs=0.005)
    # zeta from the printed C: 0.9090 / (2 sqrt(14967 * 0.67)) = 0.004539 (notes section 1)
    assert p.zeta == pytest.approx(0.9090 / (2 * math.sqrt(14967.0 * 0.67)), rel=1e-15)
    assert p.zeta == pytest.approx(0.00454, abs=5e-6)
    assert p.omega_d == pytest.approx(p.omega_n * math.sqrt(1 - p.zeta**2), rel=1e-15)
    # notes section 2: dead band F_k/K = 0.755 mm, breakaway 4F_k/(pi K) = 0.96 mm
    assert p.dead_band == pytest.approx(0.755e-3, abs=5e-7)
    assert p.breakaway_amplitude == pytest.approx(0.961e-3, abs=5e-7)
    assert p.static_friction == 11.3


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"mass": 0.0}, "`mass` must be > 0 kg; got 0.0."),
        ({"mass": -1.0}, "`mass` must be > 0 kg; got -1.0."),
        ({"stiffness": -3.0}, "`stiffness` must be > 0 N/m; got -3.0."),
        ({"damping": -0.1}, "`damping` must be >= 0 N s/m; got -0.1."),
        ({"friction_force": -1.0}, "`friction_force` must be >= 0 N; got -1.0."),
        ({"static_friction_force": 5.0}, "`static_friction_force` must be >= `friction_force`"),
        ({"mass": float("nan")}, "`mass` must be finite"),
        ({"stiffness": "abc"}, "`stiffness` must be a number in N/m"),
    ],
)
def test_meaningless_parameters_are_rejected_with_name_unit_and_value(kwargs, message):
    base = {"mass": 0.67, "stiffness": 14967.0, "damping": 0.9, "friction_force": 11.3}
    base.update(kwargs)
    with pytest.raises(ParameterError) as exc:
        ClampParameters(**base)
    assert message in str(exc.value)
    assert isinstance(exc.value, ValueError)
    assert isinstance(exc.value, MagclampError)
    assert isinstance(exc.value, InputError)


def test_static_friction_follows_kinetic_unless_given():
    p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.9, friction_force=11.3)
    assert p.static_friction == 11.3
    assert p.with_(friction_force=0.0).static_friction == 0.0
    q = p.with_(static_friction_force=15.0)
    assert q.with_(friction_force=12.0).static_friction == 15.0


def test_frozen_and_with_revalidates():
    p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.9)
    with pytest.raises(AttributeError):
        p.mass = 1.0  # type: ignore[misc]
    assert p.with_(stiffness=7870.0).stiffness == 7870.0
    with pytest.raises(ParameterError):
        p.with_(stiffness=0.0)


def test_as_dict_is_si_and_complete():
    d = ClampParameters(
        mass=0.67, stiffness=14967.0, damping=0.9, friction_force=11.3, static_friction_force=12.0
    ).as_dict()
    assert d["static_friction_force"] == 12.0
    assert set(d) >= {
        "mass",
        "stiffness",
        "damping",
        "omega_n",
        "zeta",
        "dead_band",
        "breakaway_amplitude",
    }
