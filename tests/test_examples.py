"""The examples run, and what they print agrees with the physics they illustrate."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_will_it_follow(capsys):
    rows = _load("will_it_follow").main()
    assert "regime" in capsys.readouterr().out
    for r in rows:
        # a constant feed: the slave slides behind by the friction's static deflection
        # F_k / K (quasi-static, the ringing after start-up decays within the second)
        assert -r["feed_error"] == pytest.approx(r["friction"] / r["stiffness"], rel=0.05)
        assert 0 < r["ratio"] < 1.0  # stick-slip at 3 Hz: the slave moves less than the master
    # thicker panels: softer magnetic spring, so a larger lag
    assert rows[-1]["max_error"] > rows[0]["max_error"]


def test_will_it_follow_pocket(capsys):
    rows = _load("will_it_follow_pocket").main()
    assert "pocket.nc" in capsys.readouterr().out
    for r in rows:
        # sliding along the straight moves the slave trails by at least mu_k N / K
        assert r["max_error"] >= r["kinetic_lag"]
        assert (r["verdict"] == "follows") == (r["max_error"] <= 1e-3)
        if r["max_feed"] is not None:
            assert r["max_feed"] > 0
    # thicker panels: weaker magnets, a wider dead band and a larger error
    assert [r["static_dead_band"] for r in rows] == sorted(r["static_dead_band"] for r in rows)
    assert rows[-1]["max_error"] > rows[0]["max_error"]


def test_the_example_sweep_spec_is_valid():
    from magclamp.sweep import read_spec

    spec = read_spec(EXAMPLES / "sweep.toml")
    assert spec.dims == ("frequency", "friction_force") and spec.n_cases == 24
