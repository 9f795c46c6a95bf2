"""Invariants, property-based (hypothesis)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from magclamp import ClampParameters, den_hartog, frequency_response, simulate, transfer_function

masses = st.floats(0.01, 100.0)
stiffnesses = st.floats(1.0, 1e7)
zetas = st.floats(0.0, 2.0)


def _params(m, k, z, fk=0.0):
    return ClampParameters(
        mass=m, stiffness=k, damping=2 * z * math.sqrt(k * m), friction_force=fk
    )


@given(masses, stiffnesses, zetas)
def test_unit_static_gain(m, k, z):
    # the slave follows a master at rest exactly: G(0) = 1
    p = _params(m, k, z)
    assert abs(complex(transfer_function(p)(0)) - 1.0) < 1e-12
    assert abs(frequency_response(p, [0.0])[0] - 1.0) < 1e-12


@given(masses, stiffnesses, zetas)
def test_transmissibility_is_one_at_sqrt2_and_below_one_beyond(m, k, z):
    # base excitation: |G| = 1 at r = sqrt(2) for every zeta, < 1 above (Inman)
    p = _params(m, k, z)
    fn = p.omega_n / (2 * math.pi)
    h = np.abs(frequency_response(p, [math.sqrt(2) * fn, 3.0 * fn]))
    assert abs(h[0] - 1.0) < 1e-9
    assert h[1] < 1.0


@given(
    st.floats(0.2, 5.0).filter(lambda r: abs(r - 1) > 0.02),
    st.floats(0.0, 0.3),
    st.floats(0.0, 0.5),
)
def test_friction_never_increases_the_continuous_amplitude(r, zeta, beta):
    # passivity: dry friction only dissipates, so X(beta) <= X(0) wherever both exist
    with_f = den_hartog(r, zeta, beta)
    without = den_hartog(r, zeta, 0.0)
    if with_f.exists and without.exists:
        assert with_f.amplitude_ratio <= without.amplitude_ratio * (1 + 1e-12)


@settings(max_examples=30, deadline=None)
@given(st.floats(100.0, 1e5), st.floats(0.0, 0.2), st.floats(0.1, 30.0), st.integers(0, 2**32 - 1))
def test_refining_the_grid_on_the_same_master_changes_nothing(k, z, fk, seed):
    # exact for master motion linear between samples: inserting midpoints is a no-op
    rng = np.random.default_rng(seed)
    p = _params(0.67, k, z, fk)
    t = np.cumsum(rng.uniform(5e-4, 2e-3, 300))
    u = np.cumsum(rng.normal(0, 2e-4, t.size))
    a = simulate(p, t, u)
    tm = np.sort(np.r_[t, 0.5 * (t[1:] + t[:-1])])
    b = simulate(p, tm, np.interp(tm, t, u))
    idx = np.searchsorted(tm, t)
    scale = max(np.ptp(u), 1e-6)
    assert np.max(np.abs(b.r2[idx] - a.r2)) <= 1e-9 * scale
    assert a.events.n_stops == b.events.n_stops


@settings(max_examples=30, deadline=None)
@given(st.floats(100.0, 1e5), st.floats(0.0, 0.2), st.integers(0, 2**32 - 1))
def test_lag_never_exceeds_static_friction_while_stuck(k, z, seed):
    rng = np.random.default_rng(seed)
    p = _params(0.67, k, z, 5.0)
    t = np.arange(2000) / 1000.0
    u = np.cumsum(rng.normal(0, 1e-4, t.size))
    res = simulate(p, t, u)
    # stuck[k] is the state arriving at t[k], under the slope of the interval before it
    v1 = np.diff(u) / np.diff(t)
    force = p.stiffness * (u[1:] - res.r2[1:]) + p.damping * v1
    held = res.stuck[1:]
    assert held.any()
    assert np.all(np.abs(force[held]) <= p.static_friction * (1 + 1e-9) + 1e-12)
