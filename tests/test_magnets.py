"""Magnet forces: reference values, magpylib, and the invariants of magnetostatics."""

from __future__ import annotations

import math

import magpylib as magpy
import numpy as np
import pytest

from magclamp.errors import InputError
from magclamp.magnets import (
    MU0,
    CylinderMagnet,
    MagnetLayout,
    calibrate_magnets,
    gap_parameters,
    magnet_forces,
)

D = H = 12.7e-3
J = 1.3


def test_reference_values_of_the_notes():
    # physics notes section 4: one N42 pair, D = H = 12.7 mm, J = 1.3 T; printed to
    # 0.01 N and 1 N/m, so agreement to half the last digit
    f = magnet_forces(MagnetLayout.pair(D, H, J), np.array([5, 7, 9, 11, 14]) * 1e-3)
    np.testing.assert_allclose(f.axial_force, [17.58, 11.59, 7.92, 5.57, 3.45], atol=0.005)
    np.testing.assert_allclose(f.lateral_stiffness, [1922, 1153, 723, 470, 261], atol=0.5)


def _magpy_pair(offset, gap, meshing=4000):
    src = magpy.magnet.Cylinder(dimension=(D, H), polarization=(0, 0, J))
    tgt = magpy.magnet.Cylinder(
        dimension=(D, H), polarization=(0, 0, J), position=(offset, 0, -(H + gap))
    )
    f, _ = magpy.getFT(src, tgt, meshing=meshing)
    return np.asarray(f)


@pytest.mark.parametrize(
    ("offset", "gap"), [(0.0, 5e-3), (1e-3, 5e-3), (3e-3, 9e-3), (14e-3, 5e-3)]
)
def test_pair_agrees_with_magpylib(offset, gap):
    # magpylib getFT at fine meshing (4000 cells) is the field's independent reference
    ours = magnet_forces(MagnetLayout.pair(D, H, J), [gap], offset)
    ref = _magpy_pair(offset, gap)
    assert ours.axial_force[0] == pytest.approx(ref[2], rel=1e-3, abs=1e-3)
    assert ours.lateral_force[0, 0] == pytest.approx(ref[0], rel=1e-3, abs=1e-4)
    # tangent stiffness by central differences of magpylib's force
    ds = 2e-5
    kfd = -(_magpy_pair(offset + ds, gap)[0] - _magpy_pair(offset - ds, gap)[0]) / (2 * ds)
    assert ours.lateral_stiffness[0] == pytest.approx(kfd, rel=2e-3)


def test_clamp_agrees_with_magpylib_including_rotation():
    lay = MagnetLayout.clamp(D, H, J)
    gap = 6e-3
    ours = magnet_forces(lay, [gap])

    def magpy_clamp(theta):
        c, s = math.cos(theta), math.sin(theta)
        src = [
            magpy.magnet.Cylinder(
                dimension=(D, H), polarization=(0, 0, J), position=(*m.position, 0)
            )
            for m in lay.master
        ]
        tgt = [
            magpy.magnet.Cylinder(
                dimension=(D, H),
                polarization=(0, 0, J),
                position=(
                    c * m.position[0] - s * m.position[1],
                    s * m.position[0] + c * m.position[1],
                    -(H + gap),
                ),
            )
            for m in lay.slave
        ]
        f, t = magpy.getFT(src, tgt, pivot=(0, 0, -(H / 2 + gap)), meshing=2000)
        return np.asarray(f).reshape(-1, 3).sum(axis=0), np.asarray(t).reshape(-1, 3).sum(0)

    f0, _ = magpy_clamp(0.0)
    assert ours.axial_force[0] == pytest.approx(f0[2], rel=1e-3)
    dth = 2e-4
    _, tp = magpy_clamp(dth)
    _, tm = magpy_clamp(-dth)
    k_theta = -(tp[2] - tm[2]) / (2 * dth)
    assert ours.rotational_stiffness[0] == pytest.approx(k_theta, rel=5e-3)


@pytest.mark.parametrize("offset", [0.0, 0.7e-3, 4e-3, (2e-3, -1.5e-3)])
def test_zero_trace_earnshaw(offset):
    # rigid magnets: K_xx + K_yy + K_zz = 0 (Earnshaw; Yonnet 1981), with K_zz = dF_z/dg
    for lay in (MagnetLayout.pair(D, H, J), MagnetLayout.clamp(D, H, J)):
        f = magnet_forces(lay, [4e-3, 7e-3, 12e-3], offset)
        tr = f.stiffness[:, 0, 0] + f.stiffness[:, 1, 1] + f.axial_stiffness
        np.testing.assert_allclose(tr, 0.0, atol=1e-9 * np.abs(f.axial_stiffness).max())


def test_clamp_lateral_stiffness_is_minus_half_dfz_dg():
    # threefold symmetry: K_xx = K_yy, so K_r = -1/2 dF_z/dg; checked against a finite
    # difference of the axial force itself (independent of the stiffness integrals)
    lay = MagnetLayout.clamp(D, H, J)
    g = np.array([5e-3, 8e-3, 11e-3])
    dg = 1e-6
    dfz = (magnet_forces(lay, g + dg).axial_force - magnet_forces(lay, g - dg).axial_force) / (
        2 * dg
    )
    f = magnet_forces(lay, g)
    np.testing.assert_allclose(f.lateral_stiffness, -0.5 * dfz, rtol=1e-6)
    np.testing.assert_allclose(f.stiffness[:, 0, 0], f.stiffness[:, 1, 1], rtol=1e-12)


def test_newtons_third_law_swapping_roles():
    # unequal magnets: the force does not depend on which one is "master"
    big = CylinderMagnet(20e-3, 5e-3, 1.2)
    small = CylinderMagnet(8e-3, 15e-3, 1.4)
    a = magnet_forces(MagnetLayout((big,), (small,)), [6e-3], 2e-3)
    b = magnet_forces(MagnetLayout((small,), (big,)), [6e-3], 2e-3)
    assert a.axial_force[0] == pytest.approx(b.axial_force[0], rel=1e-12)
    assert a.lateral_force[0, 0] == pytest.approx(b.lateral_force[0, 0], rel=1e-12)


def test_dipole_far_field():
    # far apart (gap 40x the size), coaxial: F = 3 mu0 m1 m2 / (2 pi z^4), and
    # K_r = 3 mu0 m1 m2 / (pi z^5), z centre to centre; corrections ~ (size/z)^2 ~ 1e-3
    d, h = 2e-3, 2e-3
    m = J / MU0 * math.pi * d * d / 4 * h
    gap = 80e-3
    z = gap + h
    f = magnet_forces(MagnetLayout.pair(d, h, J), [gap])
    assert f.axial_force[0] == pytest.approx(3 * MU0 * m * m / (2 * math.pi * z**4), rel=3e-3)
    assert f.lateral_stiffness[0] == pytest.approx(3 * MU0 * m * m / (math.pi * z**5), rel=3e-3)


def test_quadrature_is_converged():
    # four times the panels changes nothing beyond rounding: the grid is not a tolerance
    lay = MagnetLayout.clamp(D, H, J)
    g = np.linspace(3e-3, 20e-3, 7)
    a = magnet_forces(lay, g, 1e-3)
    b = magnet_forces(lay, g, 1e-3, refine=4.0)
    np.testing.assert_allclose(b.axial_force, a.axial_force, rtol=1e-12)
    np.testing.assert_allclose(b.stiffness, a.stiffness, rtol=1e-10, atol=1e-9)


def test_polarity_repels():
    a = CylinderMagnet(D, H, J)
    b = CylinderMagnet(D, H, J, polarity=-1)
    f = magnet_forces(MagnetLayout((a,), (b,)), [5e-3])
    assert f.axial_force[0] == pytest.approx(-17.58, rel=1e-3)
    assert f.lateral_stiffness[0] < 0


def test_calibration_reproduces_table2_and_states_the_disagreement():
    cal = calibrate_magnets()
    # the fit reaches Table 2 within a few percent (4 points, 2 parameters)
    assert cal.axial_rms_error < 0.05
    # ... and then Table 1 is 1.5-3.3x stiffer than those magnets can be (notes section 4)
    assert np.all(cal.stiffness_ratio > 1.4) and np.all(cal.stiffness_ratio < 3.5)
    assert "cannot both describe" in cal.statement()


def test_gap_parameters_say_where_numbers_come_from():
    meas = gap_parameters(2.54e-3)
    assert meas.gap == pytest.approx(5.04e-3)
    # Table 1 fit at 5.04 mm, within its own uncertainty of Eq. (14)'s 14966 N/m
    assert meas.params.stiffness == pytest.approx(14966, rel=0.03)
    assert meas.params.friction_force == pytest.approx(0.17 * 66.64, rel=0.03)
    assert "Table 1 fit" in meas.sources["stiffness"]
    mag = gap_parameters(2.54e-3, source="magnets")
    assert "magnet model" in mag.sources["stiffness"]
    assert mag.params.stiffness < meas.params.stiffness / 2


def test_bad_magnet_input():
    with pytest.raises(InputError, match="`diameter` must be > 0 m"):
        CylinderMagnet(0.0, 1e-3, 1.3)
    with pytest.raises(InputError, match="gaps"):
        magnet_forces(MagnetLayout.pair(), [0.0])
    with pytest.raises(InputError, match="unknown grade"):
        CylinderMagnet.from_grade("N99", 1e-3, 1e-3)


def test_a_table_of_profiles_is_the_pair_integrals_at_each_distance():
    # pair_profiles takes blocks of distances, each on the k grid its own farthest one
    # needs; pair_integrals takes them all on the one grid the farthest needs: two
    # quadratures of the same integrals, equal to rounding (1e-12 of the peak) along a
    # table of 600 distances (five blocks), two geometries, a near and a far gap. (Each
    # grid is converged far past 1e-12: a block on the grid of its nearest distance passes
    # too; what this holds is every block's distances in their place.)
    from magclamp.magnets._pair import pair_integrals, pair_profiles

    for a, b, h1, h2, face in ((6.35e-3, 6.35e-3, 6.35e-3, 6.35e-3, 5.04e-3),
                               (5e-3, 4e-3, 10e-3, 6e-3, 12e-3)):  # fmt: skip
        s = np.arange(600) * min(a, b) / 50
        fz, _, f, df = pair_profiles(a, b, h1, h2, s, face)
        one = np.ones_like(s)
        ref = pair_integrals(a * one, b * one, h1 * one, h2 * one, s, np.array([face]))
        for got, want in ((fz, ref[0][0]), (f, ref[1][0]), (df, ref[3][0])):
            assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(want))
