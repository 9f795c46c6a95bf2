"""Shooting on the Poincare map against brute force, where the motion has stops."""

from __future__ import annotations

import numpy as np
import pytest

from magclamp import InputError, periodic_orbit, simulate


@pytest.mark.parametrize(
    ("y", "f", "f_static"),
    [(2e-3, 2.0, 11.3), (5e-3, 5.0, 11.3), (3e-3, 8.0, 16.0), (1e-3, 1.0, 11.3)],
)
def test_shooting_matches_waiting_out_the_transient(clamp, y, f, f_static):
    # independent: simulate 300 cycles from rest at the same sampling and take the last one
    p = clamp.with_(static_friction_force=f_static)
    n = 2000
    orb = periodic_orbit(p, y, f, samples_per_cycle=n)
    assert orb.converged
    t = np.arange(300 * n + 1) / (n * f)
    res = simulate(p, t, y * np.sin(2 * np.pi * f * t))
    last = res.r2[-n - 1 :]
    np.testing.assert_allclose(orb.cycle.r2, last, rtol=0, atol=1e-9 * y)
    assert orb.stops_per_cycle == np.count_nonzero(
        (res.events.kind == 0) & (res.events.time >= t[-n - 1])
    )


def test_orbit_is_periodic(clamp):
    orb = periodic_orbit(clamp, 2e-3, 2.0)
    assert orb.cycle.r2[-1] == pytest.approx(orb.cycle.r2[0], abs=1e-12 * 2e-3)
    assert orb.residual < 1e-12 * 2e-3


def test_energy_balance_over_the_orbit(clamp):
    # independent check: over one period the work done on the slave by spring and damper
    # equals what friction and ... nothing else dissipates (the damper acts on the relative
    # velocity and is counted in the drive): W = F_k * (distance slid)
    orb = periodic_orbit(clamp, 3e-3, 4.0, samples_per_cycle=20000)
    c = orb.cycle
    v1 = np.gradient(c.r1, c.t)
    force = clamp.stiffness * (c.r1 - c.r2) + clamp.damping * (v1 - c.v2)
    work = np.trapezoid(force * c.v2, c.t)
    slid = np.trapezoid(np.abs(c.v2), c.t)
    assert work == pytest.approx(clamp.friction_force * slid, rel=2e-3)


def test_bad_arguments(clamp):
    with pytest.raises(InputError, match="samples_per_cycle"):
        periodic_orbit(clamp, 1e-3, 1.0, samples_per_cycle=4)
    with pytest.raises(InputError, match="`frequency` must be > 0 Hz"):
        periodic_orbit(clamp, 1e-3, -1.0)
