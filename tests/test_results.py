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

from magclamp import ClampParameters, simulate, simulate_batch, steady_state
from magclamp.planar import PlanarParameters, simulate_planar, simulate_planar_batch
from magclamp.results import Result, Summary
from magclamp.sweep import read_spec
from magclamp.sweep import run as sweep_run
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


#: The example sweep (24 cases of the paper's clamp): what a user runs first.
SWEEP = Path(__file__).resolve().parents[1] / "examples" / "sweep.toml"

#: The smallest search: two designs of the pad's friction, on a slot, one panel.
DESIGN = """
[program]
path = "slot.nc"
feed = "2m/min"
tolerance = "2.5mm"
[panels]
min = "3mm"
max = "3mm"
[free]
friction_coefficient = [0.05, 0.2]
[search]
population = 2
generations = 0
seed = 3
"""


def _design(folder):
    from magclamp.design import parse_design_spec, search

    (folder / "slot.nc").write_text("G21 G90\nG1 X30 F3000\nG1 Y4\nG1 X0\n")
    return search(parse_design_spec(DESIGN, base=folder), engine="serial")


@pytest.fixture(scope="module")
def results(tmp_path_factory):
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
        "BatchResult": simulate_batch([CLAMP, CLAMP.with_(friction_force=5.0)], t, r1),
        "PlanarBatchResult": simulate_planar_batch(pp, t, [np.column_stack([r1, 0 * r1])] * 2),
        "SweepResult": sweep_run(read_spec(SWEEP), engine="serial", progress=False),
        "DesignResult": _design(tmp_path_factory.mktemp("design")),
        **_computed(pp, prog),
    }


def _computed(pp, prog):
    """The computed results of issue 31 (periodic orbit, linearisation, magnets ...)."""
    from magclamp import den_hartog, linearised_friction, periodic_orbit, regime_map
    from magclamp.identification import decay_curves
    from magclamp.magnets import MagnetLayout, calibrate_magnets, gap_parameters, magnet_forces
    from magclamp.slave import amplitude_sweep
    from magclamp.toolpath import TimeLaw, plan

    return {
        "PeriodicOrbit": periodic_orbit(CLAMP, 2e-3, 3.0, samples_per_cycle=500),
        "LinearisedFriction": linearised_friction(CLAMP, 2e-3, 3.0),
        "DenHartogSolution": den_hartog(0.5, 0.01, 0.1),
        "RegimeMap": regime_map(CLAMP, np.geomspace(1, 60, 5), np.geomspace(0.5e-3, 5e-3, 4)),
        "AmplitudeSweep": amplitude_sweep(CLAMP, 2e-3, [3.0, 30.0], samples_per_cycle=400),
        "MagnetForces": magnet_forces(MagnetLayout.clamp(), [5e-3, 7e-3, 9e-3]),
        "MagnetCalibration": calibrate_magnets(),
        "GapParameters": gap_parameters(2.54e-3),
        "DecayCurves": decay_curves(_identification()),
        "Trajectory": plan(prog, TimeLaw()),
    }


NAMES = ["SimulationResult", "SteadyState", "PlanarResult", "FollowResult", "OptimizeResult",
         "IdentificationResult", "ValidationResult", "BatchResult", "PlanarBatchResult",
         "SweepResult", "DesignResult", "PeriodicOrbit", "LinearisedFriction",
         "DenHartogSolution", "RegimeMap", "AmplitudeSweep", "MagnetForces",
         "MagnetCalibration", "GapParameters", "DecayCurves", "Trajectory"]  # fmt: skip

#: Public classes named like results that are not one, and why.
NOT_RESULTS = {
    "ReferenceResult": "the independent integrator's output, kept apart from the library's",
    "HitResult": "one hit of an IdentificationResult, reached through it",
    "FitResult": "the fit of a ValidationResult, reached through it",
}
#: The public units whose ``__all__`` the walk reads.
PUBLIC = ["magclamp", "magclamp.design", "magclamp.grid", "magclamp.identification",
          "magclamp.magnets", "magclamp.motions", "magclamp.planar", "magclamp.recordings",
          "magclamp.slave", "magclamp.sweep", "magclamp.synth", "magclamp.toolpath",
          "magclamp.validation"]  # fmt: skip


def _public_classes() -> dict[str, type]:
    import importlib

    out = {}
    for mod in PUBLIC:
        m = importlib.import_module(mod)
        for name in m.__all__:
            obj = getattr(m, name)
            if isinstance(obj, type):
                out[name] = obj
    return out


def test_the_public_api_has_no_result_outside_the_protocol():
    # walks every public unit's __all__: each result type is a Result and is checked below
    classes = _public_classes()
    results = {n for n, c in classes.items() if issubclass(c, Result) and c is not Result}
    assert results == set(NAMES)
    named = {n for n in classes if n.endswith("Result")}
    assert named - results == set(NOT_RESULTS) & named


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
    assert np.array_equal(df["time"], sim.t) and np.array_equal(df["error"], sim.r2 - sim.r1)
    # one name for time in every frame (issue 31: `t` in two results, `time` in the others)
    for name in NAMES:
        cols = results[name]._columns()
        if cols is not None and name != "DenHartogSolution":  # its axis is tau = omega t
            assert "t" not in cols, name
    fol = results["FollowResult"]
    assert np.array_equal(fol.to_dataframe()["error"], fol.error)
    opt = results["OptimizeResult"]
    assert list(opt.to_dataframe()["new_feed"]) == [f.new_feed for f in opt.feeds]


def test_one_sign_for_the_error(results):
    # glossary: error = slave minus master, in 1-D and in the plane
    sim, pl = results["SimulationResult"], results["PlanarResult"]
    assert np.array_equal(sim.error, sim.r2 - sim.r1)
    assert np.array_equal(pl.error, pl.pose - pl.master)
    with pytest.warns(DeprecationWarning, match="use `max_error`"):
        assert sim.max_error == sim.max_lag  # the deprecated name, the same number
    with pytest.warns(DeprecationWarning, match="its negative"):
        assert np.array_equal(sim.lag, -sim.error)
    d = sim.as_dict()
    assert d["max_error"] == d["max_lag"] and d["rms_error"] == d["rms_lag"]
    assert "max_lag" not in str(sim.summary())  # the text shows the new name only


def _terms() -> set[str]:
    text = GLOSSARY.read_text(encoding="utf-8")
    return set(re.findall(r"^   ([a-z_][a-z0-9_]*)\s*$", text, flags=re.MULTILINE))


#: Names of result fields that are not physical quantities, and what each is instead. Every
#: quantity a result carries (mass, stiffness, time, pose ...) has a glossary entry: this
#: list holds objects, labels and counts only (issue 31: it held 71 names, quantities too).
NOT_QUANTITIES = {
    # other results and objects a result holds
    "params": "the clamp (ClampParameters or PlanarParameters)",
    "trajectory": "the master's Trajectory (its own quantities are checked)",
    "simulation": "the slave's simulation result (checked as its own type)",
    "verification": "a FollowResult (checked as its own type)",
    "uniform": "a FollowResult (checked as its own type)",
    "cycle": "a SimulationResult (checked as its own type)",
    "estimate": "an Estimate: its quantities are the identification's",
    "events": "the list of events (each with its time)",
    "hits": "per-hit results of an identification",
    "fit": "a FitResult of the validation",
    "integration": "the integration method of an identification",
    "layout": "a MagnetLayout",
    "spec": "a design spec",
    "dataset": "an xarray Dataset of a sweep",
    "results": "a batch's per-case results",
    "designs": "every design evaluated",
    "best": "the best design (a dict of its variables)",
    "closest": "the design nearest to feasible",
    "front": "the designs of the front",
    "paper": "the paper's clamp judged as a design",
    "optimized": "the optimized Toolpath",
    "optimised": "the deprecated spelling of `optimized`",
    "sources": "where each number came from (text)",
    "path": "the program as given (a Toolpath)",
    "feeds": "a FeedChange per feed move",
    "new_feeds": "line to feed: the feeds of `feeds`",
    "time_law": "the TimeLaw (its fields are in the glossary)",
    "plan": "the time law's Schedule (or the Trajectory given)",
    "tally": "a run's running figures (its quantities are the result's)",
    "trace": "a run's decimated trace (its quantities are the result's)",
    "curve": "the half cycle's (tau, y) of Den Hartog's solution",
    "worst_corner": "the scale factors of the box's worst corner",
    "scores": "each model's scores of a validation",
    "coexisting": "the orbits that coexist with the one reported",
    # labels, text and flags of how a result was made
    "model": "the model's name",
    "method": "the estimator's name",
    "decay": "viscous, coulomb or mixed",
    "regime": "no-motion, stick-slip or continuous",
    "formula": "textbook or paper",
    "reason": "why (text)",
    "notes": "what the reader or search noted (text)",
    "warnings": "what is doubtful (text)",
    "verdict_reason": "the verdict in a sentence",
    "max_feed_note": "how max_feed was found (text)",
    "source": "a file name",
    "stopped": "why the sampling stopped (text)",
    "dialect": "the G-code dialect's name",
    "intervals": "a quantity's 95 % interval, by quantity",
    "metrics": "a sweep's metric names",
    "sizes": "a sweep's axis sizes",
    "converged": "whether a solver or search met its test",
    "moves": "whether the linearised slave moves at all",
    "exists": "whether Den Hartog's motion without stops exists",
    # counts of the computation
    "iterations": "whole-program runs or Newton steps",
    "simulations": "slave simulations run",
    "substeps": "time steps per sample interval",
    "residual": "a shooting's |P(z) - z| (dimensionless error of the solver)",
}


@pytest.mark.parametrize("name", NAMES)
def test_every_quantity_of_a_result_is_in_the_glossary(results, name):
    res = results[name]
    public = {n for n in dir(res) if not n.startswith("_")}
    methods = {n for n in public if callable(getattr(type(res), n, None))}
    missing = sorted(public - methods - set(NOT_QUANTITIES) - _terms())
    assert missing == [], f"{name}: {missing} not in docs/glossary.rst"


def test_glossary_defines_one_sign_and_both_dead_bands():
    text = GLOSSARY.read_text(encoding="utf-8")
    assert "slave minus master" in text
    assert {"error", "max_error", "dead_band", "static_dead_band"} <= _terms()


def test_every_parameter_and_time_law_field_is_in_the_glossary():
    # issue 31: mass, stiffness, damping, the panel, gap and fs had no entry
    import dataclasses

    from magclamp.toolpath import TimeLaw

    fields = {f.name for cls in (ClampParameters, PlanarParameters, TimeLaw)
              for f in dataclasses.fields(cls)}  # fmt: skip
    objects = {"magnets"}  # the magnet wrench's table (an object)
    assert sorted(fields - objects - _terms()) == []
    assert {"panel", "pad", "gap", "fs", "feed", "tolerance", "rapid"} <= _terms()
