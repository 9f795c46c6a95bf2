"""The limit surface as public API: friction_wrench and sliding_twist.

Oracles: direct quadrature of the pad's pressure (disc, annulus), the maximum-dissipation
principle that defines a limit surface (point supports: the wrench at a twist dissipates
``D(t) = sum c_i |v_i|`` and no other twist sees it dissipate more than its own ``D``),
the round trip wrench -> twist -> wrench, and a facet built from its definition.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from magclamp.errors import MagclampError
from magclamp.planar import PlanarParameters, friction_wrench, sliding_twist

R, RI, FN = 0.05, 0.02, 11.3
TABLE = ((0.3, 0.2), (-0.3, 0.2), (-0.3, -0.2), (0.3, -0.2))  # a table on four feet
SHARES = (0.4, 0.3, 0.2, 0.1)


def quad_wrench(twist, ro=R, ri=0.0):
    """The friction wrench by quadrature over a uniform-pressure pad (independent).

    Integrated with the velocity along x (the instantaneous centre on the y axis, where
    the quadrature's singular line is), the force then turned back to the twist's frame.
    """
    speed = math.hypot(twist[0], twist[1])
    ang = math.atan2(twist[1], twist[0]) if speed > 0 else 0.0
    vx, vy, om = speed, 0.0, twist[2]
    area = math.pi * (ro**2 - ri**2)

    def comp(which):
        def f(r, phi):
            x, y = r * math.cos(phi), r * math.sin(phi)
            ex, ey = vx - om * y, vy + om * x
            s = math.hypot(ex, ey)
            if s == 0.0:
                return 0.0
            fx, fy = -ex / s, -ey / s
            val = {"fx": fx, "fy": fy, "m": x * fy - y * fx}[which]
            return val * r / area

        return integrate.dblquad(f, 0.0, 2 * math.pi, ri, ro, epsabs=1e-12, epsrel=1e-10)[0]

    fx, fy = comp("fx"), comp("fy")
    ca, sa = math.cos(ang), math.sin(ang)
    return FN * np.array([ca * fx - sa * fy, sa * fx + ca * fy, comp("m")])


TWISTS = [(0.01, 0.0, 0.3), (0.003, -0.004, -0.2), (0.0, 0.02, 0.0), (0.0, 0.0, -1.0)]


@pytest.mark.parametrize("twist", TWISTS)
def test_disc_wrench_agrees_with_quadrature(twist):
    w = friction_wrench(twist, friction_force=FN, contact_radius=R)
    np.testing.assert_allclose(w, quad_wrench(twist), rtol=0, atol=1e-6 * FN)


@pytest.mark.parametrize("twist", TWISTS[:2])
def test_annulus_wrench_agrees_with_quadrature(twist):
    w = friction_wrench(
        twist, contact="annulus", friction_force=FN, contact_radius=R, inner_radius=RI
    )
    np.testing.assert_allclose(w, quad_wrench(twist, R, RI), rtol=0, atol=1e-6 * FN)


def test_ellipsoid_is_the_elliptic_cone():
    # Howe & Cutkosky: w = -(f^2 v, m^2 omega) / sqrt(f^2 |v|^2 + m^2 omega^2)
    t = np.array([0.01, -0.02, 0.4])
    f, m = FN, 2 / 3 * FN * R
    expect = -np.array([f * f * t[0], f * f * t[1], m * m * t[2]])
    expect /= math.sqrt(f * f * (t[0] ** 2 + t[1] ** 2) + m * m * t[2] ** 2)
    w = friction_wrench(t, contact="ellipsoid", friction_force=FN, contact_radius=R)
    np.testing.assert_allclose(w, expect, rtol=1e-13)


def _dissipation(t, xy, c):
    t = np.atleast_2d(t)
    return sum(
        ci * np.hypot(t[:, 0] - t[:, 2] * y, t[:, 1] + t[:, 2] * x)
        for (x, y), ci in zip(xy, c, strict=True)
    )


def test_supports_wrench_satisfies_maximum_dissipation():
    rng = np.random.default_rng(3)
    c = FN * np.array(SHARES)
    twists = rng.normal(size=(40, 3)) * [0.01, 0.01, 0.1]
    w = friction_wrench(twists, contact="pads", friction_force=FN, pads=TABLE, pad_shares=SHARES)
    # the friction power at its own twist is the full dissipation ...
    np.testing.assert_allclose(
        -np.sum(w * twists, axis=1), _dissipation(twists, TABLE, c), rtol=1e-12
    )
    # ... and no other twist sees more: -w lies in the limit surface
    others = rng.normal(size=(400, 3)) * [0.01, 0.01, 0.1]
    d_other = _dissipation(others, TABLE, c)
    assert ((-w @ others.T) <= d_other[None, :] * (1 + 1e-12)).all()


@pytest.mark.parametrize("contact", ["disc", "annulus", "ellipsoid", "pads"])
def test_round_trip_wrench_twist_wrench(contact):
    rng = np.random.default_rng(5)
    kw = dict(contact=contact, friction_force=FN, contact_radius=R)
    if contact == "annulus":
        kw["inner_radius"] = RI
    if contact == "pads":
        kw = dict(contact="pads", friction_force=FN, pads=TABLE, pad_shares=SHARES)
    scale = [FN, FN, FN * (0.3 if contact == "pads" else R)]
    wr = rng.normal(size=(25, 3)) * scale * 3.0  # mostly outside the surface
    tw = sliding_twist(wr, **kw)
    moving = np.abs(tw).sum(axis=1) > 0
    assert moving.sum() >= 15
    back = friction_wrench(tw[moving], **kw)
    # friction at the returned twist opposes the applied wrench: parallel, opposite
    # (except on the supports' facets, rotation about one foot, where it is set-valued)
    cos = -np.sum(back * wr[moving], axis=1) / (
        np.linalg.norm(back, axis=1) * np.linalg.norm(wr[moving], axis=1)
    )
    if contact == "pads":
        xy = np.array(TABLE)
        speeds = np.array(
            [np.hypot(tw[:, 0] - tw[:, 2] * y, tw[:, 1] + tw[:, 2] * x) for x, y in xy]
        )
        facet = speeds.min(axis=0)[moving] < 1e-12
        cos = cos[~facet]
        # every row, facet or not: the twist is the surface's normal on the ray, i.e. it
        # maximises w.t / D(t) (the support function D of the surface) over all twists
        c = FN * np.array(SHARES)
        others = rng.normal(size=(4000, 3)) * [1.0, 1.0, 3.0]
        best = (wr[moving] @ others.T / _dissipation(others, TABLE, c)).max(axis=1)
        mine = np.sum(wr[moving] * tw[moving], axis=1) / _dissipation(tw[moving], TABLE, c)
        assert (mine >= best * (1 - 1e-12)).all()
    np.testing.assert_allclose(cos, 1.0, atol=1e-9)
    reach = 0.3 * math.sqrt(1 + (2 / 3) ** 2) if contact == "pads" else R
    norm = np.hypot(tw[moving, 0], tw[moving, 1]) ** 2 + (tw[moving, 2] * reach) ** 2
    np.testing.assert_allclose(norm, 1.0, rtol=1e-12)


def test_only_the_direction_matters_outside_and_rest_inside():
    kw = dict(friction_force=FN, static_friction_force=1.2 * FN, contact_radius=R)
    w = np.array([3.0 * FN, 1.0 * FN, 0.5 * FN * R])
    np.testing.assert_allclose(sliding_twist(w, **kw), sliding_twist(10 * w, **kw), atol=1e-12)
    # inside the static surface (1.2 mu N) but outside the kinetic one: no motion
    assert sliding_twist([1.1 * FN, 0.0, 0.0], **kw).tolist() == [0.0, 0.0, 0.0]
    assert sliding_twist([1.3 * FN, 0.0, 0.0], **kw).tolist() == [1.0, 0.0, 0.0]


def test_a_wrench_on_a_facet_gives_rotation_about_its_support():
    # rotation about foot 0: every other foot slides, foot 0 may carry any force in its
    # disc; a wrench so built lies on that facet, and so does any multiple beyond it
    xy, c = np.array(TABLE), FN * np.array(SHARES)
    t0 = np.array([xy[0, 1], -xy[0, 0], 1.0])
    w = np.zeros(3)
    for i in range(1, 4):
        v = np.array([t0[0] - t0[2] * xy[i, 1], t0[1] + t0[2] * xy[i, 0]])
        u = c[i] * v / np.linalg.norm(v)
        w += [u[0], u[1], xy[i, 0] * u[1] - xy[i, 1] * u[0]]
    d = np.array([0.3, -0.4]) * c[0]
    w += [d[0], d[1], xy[0, 0] * d[1] - xy[0, 1] * d[0]]
    kw = dict(contact="pads", friction_force=FN, pads=TABLE, pad_shares=SHARES)
    reach = float(np.hypot(*xy.T).max())
    expect = t0 / math.sqrt(t0[0] ** 2 + t0[1] ** 2 + (t0[2] * reach) ** 2)
    np.testing.assert_allclose(sliding_twist(w, **kw), expect, atol=1e-12)
    np.testing.assert_allclose(sliding_twist(1.7 * w, **kw), expect, atol=1e-12)


def test_planar_parameters_offer_their_own_surface():
    p = PlanarParameters(
        mass=0.67,
        inertia=2e-3,
        stiffness=14967.0,
        rotational_stiffness=20.0,
        friction_force=FN,
        contact_radius=R,
    )
    tw = np.array([0.01, 0.0, 0.3])
    np.testing.assert_allclose(p.friction_wrench(tw), quad_wrench(tw), atol=1e-6 * FN)
    assert p.sliding_twist([0.5 * FN, 0.0, 0.0]).tolist() == [0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda: friction_wrench([1.0, 2.0], contact_radius=R), "shape"),
        (lambda: friction_wrench([np.nan, 0, 0], contact_radius=R), "finite"),
        (lambda: friction_wrench([0, 0, 1.0]), "contact_radius"),
        (lambda: friction_wrench([0, 0, 1.0], contact="pads"), "pads"),
        (lambda: friction_wrench([0, 0, 1.0], contact="sphere", contact_radius=R), "contact"),
        (lambda: sliding_twist([1.0, 0, 0], friction_force=0.0, contact_radius=R), "> 0"),
        (
            lambda: sliding_twist([1.0, 0, 0], contact="pads", pads=[(0, 0)], pad_shares=[-1]),
            "share",
        ),
    ],
)
def test_bad_input_is_refused_by_name(call, match):
    with pytest.raises(MagclampError, match=match):
        call()
