"""The paper's data, as printed, and what follows from it."""

from __future__ import annotations

import math

import pytest

from magclamp import paper


def test_table1_stiffness_follows_from_omega_n_to_1_n_per_m():
    # physics notes section 1: K = omega_n^2 m reproduces the printed K to 1 N/m in every row
    for row in paper.TABLE1:
        assert abs(row.stiffness_recomputed - row.stiffness) <= 1.0


def test_table1_damping_follows_from_unrounded_zeta():
    # 5 mm: 2 m omega_n 0.0045 = 0.9012, printed 0.9090 (notes section 1)
    r = paper.TABLE1[0]
    assert 2 * paper.MASS * r.omega_n * r.zeta == pytest.approx(0.9012, abs=5e-5)
    assert r.damping_recomputed == pytest.approx(0.9012, abs=2e-4)
    assert r.damping / (2 * math.sqrt(r.stiffness * paper.MASS)) == pytest.approx(
        0.00454, abs=5e-6
    )


def test_eq8_and_table2():
    s = paper.summary()
    assert s["eq8"]["stiffness"] == pytest.approx(14503.3, abs=0.1)  # 43.51 / 0.003
    assert s["eq8"]["omega_n"] == pytest.approx(147.13, abs=0.01)  # printed in Eq. (8)
    for row in s["table2"]:
        # F_k = 0.17 F_z, printed to 3 significant figures
        assert row["friction_recomputed"] == pytest.approx(row["friction_force"], rel=6e-3)
    assert s["table2"][0]["breakaway_amplitude"] == pytest.approx(0.96e-3, abs=5e-6)
    assert s["table2"][1]["stiffness"] == 7870.0  # the 7 mm row, as the paper used


def test_axial_force_fit_and_the_disagreement():
    # notes section 4: F_z ~ 132.6 exp(-g / 7.52 mm) N; -1/2 dF_z/dg = 4536 N/m at 5 mm
    a, length = paper.axial_force_fit()
    assert a == pytest.approx(132.6, abs=0.1)
    assert length == pytest.approx(7.52e-3, abs=5e-6)
    k5 = a * math.exp(-5e-3 / length) / (2 * length)
    assert k5 == pytest.approx(4536, abs=2)
    tables = next(e for e in paper.errata() if e["where"] == "Tables 1 and 2")
    assert "4536/" in tables["what"]


def test_summary_keys():
    s = paper.summary()
    assert set(s) >= {"table1", "eq8", "table2", "eq14", "errata"}
    assert set(s["table1"][0]) >= {
        "gap",
        "omega_n",
        "stiffness",
        "zeta",
        "damping",
        "stiffness_recomputed",
        "damping_recomputed",
    }
    assert set(s["table2"][0]) >= {
        "gap",
        "axial_force",
        "friction_force",
        "stiffness",
        "breakaway_amplitude",
    }
    assert s["table1"][0]["gap"] == 5e-3  # SI
    assert len(s["errata"]) >= 8
