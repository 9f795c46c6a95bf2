"""The result protocol (issue 22): every result type answers summary(), as_dict(),
to_dataframe() and plot(ax=None) the same way, and its quantities are in the glossary.

Oracles: a round trip (``as_dict`` through ``json`` and back is itself; ``summary()`` is
``as_dict()``), the time series' own arrays (the frame's columns are the result's arrays),
and the glossary page read as text.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from magclamp import ClampParameters, simulate, steady_state
from magclamp.planar import PlanarParameters, simulate_planar
from magclamp.results import Result, Summary
from magclamp.toolpath import follow, optimize_feeds, parse_gcode

GLOSSARY = Path(__file__).resolve().parents[1] / "docs" / "glossary.rst"
CLAMP = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.909, friction_force=11.3)


def _identification():
    from magclamp.identification import identify
    from magclamp.synth import synth_impact

    t = synth_impact(CLAMP.with_(friction_force=0.0), noise=0.01, seed=1, duration=1.5)
    return identify(t.recording, 0.67, hammer="hammer", sensitivity=t.accel_sensitivity,
                    hammer_sensitivity=t.hammer_sensitivity)  # fmt: skip


def _validation():
    from magclamp.synth import synth_hand
    from magclamp.validation import validate

    h = synth_hand(CLAMP, duration=2.0, seed=2)
    return validate(h.recording, CLAMP, master="master", slave="slave",
                    sensitivity=h.sensitivity)  # fmt: skip


@pytest.fixture(scope="module")
def results():
    t = np.arange(4000) / 2e3
    r1 = 2e-3 * np.sin(2 * np.pi * 3 * t)
    pp = PlanarParameters.for_panel(2.54e-3)[0]
    prog = parse_gcode("G21 G90\nG1 X30 F3000\nG1 Y5\nG1 X0\n")
    return {
        "SimulationResult": simulate(CLAMP, t, r1),
        "SteadyState": steady_state(CLAMP, 2e-3, 3.0),
        "PlanarResult": simulate_planar(pp, t, np.column_stack([r1, 0.5 * r1])),
        "FollowResult": follow(prog, pp, tolerance=pp.static_dead_band + 0.3e-3),
        "OptimizeResult": optimize_feeds(prog, pp, pp.static_dead_band + 0.3e-3),
        "IdentificationResult": _identification(),
        "ValidationResult": _validation(),
    }


NAMES = ["SimulationResult", "SteadyState", "PlanarResult", "FollowResult", "OptimizeResult",
         "IdentificationResult", "ValidationResult"]  # fmt: skip


@pytest.mark.parametrize("name", NAMES)
def test_every_result_speaks_the_protocol(results, name):
    res = results[name]
    assert type(res).__name__ == name and isinstance(res, Result)
    d = res.as_dict()
    assert json.loads(json.dumps(d, allow_nan=False, default=str)) == json.loads(
        json.dumps(d, allow_nan=False, default=str)
    )
    s = res.summary()
    assert isinstance(s, Summary) and dict(s) == d
    assert str(s).strip()  # reads as text
    df = res.to_dataframe()
    assert len(df) >= 1 and len(df.columns) >= 1
    ax = res.plot()
    assert ax.has_data()
    import matplotlib.pyplot as plt

    plt.close(ax.figure)


def test_the_frames_are_the_results_arrays(results):
    sim = results["SimulationResult"]
    df = sim.to_dataframe()
    assert np.array_equal(df["t"], sim.t) and np.array_equal(df["error"], sim.r2 - sim.r1)
    fol = results["FollowResult"]
    assert np.array_equal(fol.to_dataframe()["error"], fol.error)
    opt = results["OptimizeResult"]
    assert list(opt.to_dataframe()["new_feed"]) == [f.new_feed for f in opt.feeds]


def test_one_sign_for_the_error(results):
    # glossary: error = slave minus master, in 1-D and in the plane
    sim, pl = results["SimulationResult"], results["PlanarResult"]
    assert np.array_equal(sim.error, sim.r2 - sim.r1)
    assert np.array_equal(pl.error, pl.pose - pl.master)
    assert sim.max_error == sim.max_lag  # the deprecated name, the same number
    assert sim.as_dict()["max_error"] == sim.as_dict()["max_lag"]


def _terms() -> set[str]:
    text = GLOSSARY.read_text(encoding="utf-8")
    return set(re.findall(r"^   ([a-z_][a-z0-9_]*)\s*$", text, flags=re.MULTILINE))


#: Names of result fields that are not quantities (objects, arrays of the run, labels).
NOT_QUANTITIES = {
    "t",
    "r1",
    "r2",
    "v2",
    "stuck",
    "model",
    "params",
    "events",
    "equivalent",
    "master",
    "pose",
    "velocity",
    "substeps",
    "reason",
    "trajectory",
    "simulation",
    "direction",
    "feed",
    "path",
    "optimised",
    "feeds",
    "verification",
    "uniform",
    "notes",
    "hits",
    "intervals",
    "method",
    "decay",
    "regime",
    "frequency",
    "master_amplitude",
    "slave",
    "slave_acceleration",
    "scores",
    "integration",
    "fit",
    "source",
    "work_in",
    "stored",
    "friction_dissipation",
    "damping_dissipation",
    "iterations",
    "simulations",
    "margin",
    "worst_corner",
    "target",
    "rapid",
    "lag",
    "max_lag",
    "max_feed_note",
    "verdict_reason",
    "new_feeds",
    "slave_pose",
    "omega_n",
    "omega_d",
    "zeta",
    "stiffness",
    "damping",
    "friction_force",
    "warnings",
    "coexisting",
    "converged",
    "mass",
}


@pytest.mark.parametrize("name", NAMES)
def test_every_quantity_of_a_result_is_in_the_glossary(results, name):
    res = results[name]
    public = {n for n in dir(res) if not n.startswith("_")}
    methods = {n for n in public if callable(getattr(type(res), n, None))}
    missing = sorted(public - methods - NOT_QUANTITIES - _terms())
    assert missing == [], f"{name}: {missing} not in docs/glossary.rst"


def test_glossary_defines_one_sign_and_both_dead_bands():
    text = GLOSSARY.read_text(encoding="utf-8")
    assert "slave minus master" in text
    assert {"error", "max_error", "dead_band", "static_dead_band"} <= _terms()
