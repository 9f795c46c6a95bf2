"""Fuzzing the Python API (issue 10): every input is answered or refused, never mistaken.

Each property draws inputs a user could hand over, sensible or not, and demands one of two
outcomes: a result whose numbers are finite and consistent, or a
:class:`~magclamp.errors.MagclampError` (an ``InputError``: the CLI turns it into one line
and exit status 2). Any other exception (``ZeroDivisionError``, ``IndexError``, numpy's
warnings, which the test run turns into errors) is a bug the fuzzer reports with its
smallest example. The oracles are the API's own contracts: the refusal type, finiteness,
a quantity's round trip through its unit, and a bad byte never reaching a result.

Found by it and mended: ``ClampParameters(mass=2e-235, stiffness=2e-235)`` was accepted and
its damping ratio raised ZeroDivisionError (now refused, as is an infinite frequency).
Run with ``--hypothesis-show-statistics`` to see the share of answers and refusals.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from magclamp import ClampParameters, simulate, steady_state
from magclamp.errors import InputError, MagclampError
from magclamp.planar import (
    PlanarParameters,
    friction_wrench,
    simulate_planar,
    simulate_planar_batch,
    sliding_twist,
)
from magclamp.recordings import SUFFIXES, read_recording
from magclamp.sweep import parse_spec
from magclamp.toolpath import TimeLaw, optimize_feeds, parse_gcode, plan, rewrite_gcode_feeds
from magclamp.units import parse_quantity

FUZZ = settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

# any float a user or a bad file could produce: signs, zero, denormals, huge, nan, inf
any_float = st.floats(allow_nan=True, allow_infinity=True, width=64)
plausible = st.floats(1e-6, 1e6)

UNITS = {  # kind -> (unit text, SI per unit): the round trip's expected factor
    "length": [("m", 1.0), ("mm", 1e-3), ("um", 1e-6), ("in", 0.0254)],
    "mass": [("kg", 1.0), ("g", 1e-3), ("lb", 0.45359237)],
    "force": [("N", 1.0), ("kN", 1e3), ("lbf", 4.4482216152605)],
    "frequency": [("Hz", 1.0), ("kHz", 1e3), ("rpm", 1 / 60)],
    "time": [("s", 1.0), ("ms", 1e-3), ("min", 60.0)],
}


quantity_text = st.one_of(
    st.text(max_size=30),
    st.builds(  # what people type: signs, exponents, commas, spaces, any unit of any kind
        lambda x, sep, u: f"{x}{sep}{u}",
        st.one_of(
            st.floats(allow_nan=True, allow_infinity=True).map(repr),
            st.sampled_from(["2,54", "1e400", "-0", ".5", "1e-400", "3.", "1_000"]),
        ),
        st.sampled_from(["", " ", "  "]),
        st.sampled_from(
            [u for us in UNITS.values() for u, _ in us]
            + ["", "N/m", "rad/s", "g", "m/min", "degC", "kg**9**9", "%"]
        ),
    ),
)


@FUZZ
@given(quantity_text, st.sampled_from(sorted(UNITS)))
def test_any_quantity_text_is_read_or_refused_in_one_input_error(text, kind):
    try:
        v = parse_quantity(text, kind, "--x")
    except InputError as exc:
        event("refused")
        assert "\n" not in str(exc) and str(exc)
        return
    event("read")
    assert isinstance(v, float) and math.isfinite(v)


@FUZZ
@given(
    st.floats(1e-9, 1e9),
    st.sampled_from([(k, u, f) for k, us in UNITS.items() for u, f in us]),
)
def test_a_number_with_its_unit_round_trips_to_si(x, kind_unit):
    # the oracle: the unit's definition (NIST SP 811 factors), not the parser's code
    kind, unit, factor = kind_unit
    v = parse_quantity(f"{x!r}{unit}", kind, "--x")
    assert v == pytest.approx(x * factor, rel=1e-12)


@FUZZ
@given(any_float, any_float, any_float, any_float)
def test_clamp_parameters_are_valid_or_refused(m, k, c, fk):
    try:
        p = ClampParameters(mass=m, stiffness=k, damping=c, friction_force=fk)
    except InputError:
        event("refused")
        return
    event("valid")
    for v in (p.mass, p.stiffness, p.damping, p.friction_force, p.omega_n, p.zeta):
        assert math.isfinite(v) and v >= 0
    assert p.mass > 0 and p.stiffness > 0


@FUZZ
@given(
    plausible,
    plausible,
    st.floats(0.0, 1e3),
    st.floats(0.0, 1e3),
    st.integers(2, 400),
    st.floats(1e-6, 10.0),
    st.floats(-1e3, 1e3),
    st.sampled_from(["coulomb", "none", "equivalent"]),  # "none": the linear model, Eq. (3)
)
def test_simulate_answers_finitely_or_refuses(m, k, c, fk, n, dt, amp, model):
    try:
        p = ClampParameters(mass=m, stiffness=k, damping=c, friction_force=fk)
    except InputError:
        return
    t = np.arange(n) * dt
    r1 = amp * np.sin(2 * np.pi * t / (t[-1] + dt))
    try:
        res = simulate(p, t, r1, model, amplitude=abs(amp) + 1e-3, frequency=1 / (n * dt))
    except MagclampError:
        event("refused")
        return
    event("simulated")
    assert res.t.shape == (n,) and res.r2.shape == (n,)
    assert np.isfinite(res.r2).all() and np.isfinite(res.v2).all()


@FUZZ
@given(st.integers(0, 4), st.floats(0.0, 1e300), st.sampled_from(["nan", "inf", "dup", "back"]))
def test_simulate_refuses_a_broken_time_grid(i, x, how):
    p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.909, friction_force=1.0)
    t = np.linspace(0.0, 0.01, 6)
    t[i + 1] = {"nan": math.nan, "inf": math.inf, "dup": t[i], "back": t[i] - 1e-3 - x}[how]
    with pytest.raises(InputError):
        simulate(p, t, np.zeros(6))


@settings(max_examples=40, deadline=None)
@given(st.floats(1e-9, 1e9), st.floats(1e-12, 1e12), st.floats(0.0, 100.0))
def test_steady_state_answers_finitely_or_refuses(amplitude, frequency, fk):
    p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.909, friction_force=fk)
    try:
        s = steady_state(p, amplitude, frequency, simulate=False)
    except MagclampError:
        event("refused")
        return
    event(f"answered: {s.regime}")
    d = s.as_dict()
    assert isinstance(s.converged, bool)
    for key in ("amplitude_exact", "amplitude_equivalent", "phase_equivalent", "max_error"):
        v = d[key]
        assert v is None or math.isfinite(v), (key, v)


@FUZZ
@given(st.binary(max_size=400), st.sampled_from(sorted(SUFFIXES)))
def test_any_bytes_are_a_recording_or_refused_in_one_line(tmp_path_factory, data, suffix):
    path = tmp_path_factory.mktemp("fuzz") / f"r{suffix}"
    path.write_bytes(data)
    try:
        rec = read_recording(path, fs=1000.0)
    except InputError as exc:  # RecordingError is one
        event("refused")
        assert "\n" not in str(exc).strip()
        assert path.read_bytes() == data  # the input left as it was
        return
    assert np.isfinite(rec.t).all() and (np.diff(rec.t) > 0).all()
    assert all(np.isfinite(x).all() and x.size == rec.t.size for x in rec.channels.values())


csv_cell = st.one_of(
    st.floats(-1e6, 1e6).map(repr),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["", " ", "1,5", "x", "1e999", "-0", '"2"', "0x1", "1_0", " 3 "]),
)
csv_row = st.one_of(
    st.tuples(st.floats(0, 1e3).map(repr), csv_cell).map(list),
    st.lists(csv_cell, min_size=1, max_size=3),
)


@FUZZ
@given(
    st.one_of(
        st.lists(csv_row, max_size=8),
        # mostly well-formed rows, the time sorted: what reaches the channel checks
        st.lists(st.tuples(st.floats(0, 1e3), csv_cell), min_size=2, max_size=8).map(
            lambda rs: [[repr(t), c] for t, c in sorted(rs)]
        ),
    )
)
def test_any_csv_table_is_read_exactly_or_refused(tmp_path_factory, rows):
    path = tmp_path_factory.mktemp("fuzz") / "r.csv"
    text = "time,a\n" + "".join(",".join(r) + "\n" for r in rows)
    path.write_text(text)
    try:
        rec = read_recording(path)
    except InputError:
        event("refused")
        return
    event("read")
    # the oracle: Python's own float() of every kept cell, in the file's order
    kept = [r for r in rows if any(c.strip() for c in r)]
    assume(all(len(r) == 2 for r in kept))
    assert rec.t.tolist() == [float(r[0].strip('"')) for r in kept]
    assert rec.channels["a"].tolist() == [float(r[1].strip('"')) for r in kept]


gcode_word = st.builds(
    lambda letter, value: f"{letter}{value}",
    st.sampled_from(list("GXYZIJRFNMSTP")),
    st.one_of(st.integers(-5, 100).map(str), st.floats(-1e4, 1e4).map(lambda v: f"{v:.3f}")),
)


@FUZZ
@given(st.lists(st.lists(gcode_word, max_size=5).map(" ".join), max_size=12))
def test_any_gcode_is_a_toolpath_or_refused_naming_the_line(lines):
    text = "\n".join(["G21 G90 F1000", *lines])
    try:
        tp = parse_gcode(text, source="fuzz.nc")
    except InputError as exc:
        event("refused")
        assert str(exc).startswith("fuzz.nc:") and "\n" not in str(exc)
        return
    event("parsed")
    assert math.isfinite(tp.length) and tp.length >= 0


comment = st.sampled_from(["", " (F99 in a comment)", " ; F5 after a semicolon", " (cut)"])


@FUZZ
@given(
    st.lists(st.tuples(gcode_word.filter(lambda w: w[0] != "F"), comment), max_size=10),
    st.lists(st.floats(1e-4, 1.0), min_size=10, max_size=10),
    st.sampled_from(["\n", "\r\n"]),
)
def test_rewritten_feeds_change_only_f_words_and_read_back(lines, feeds, eol):
    # any program the reader takes: the rewrite's only change is F words, and every feed
    # line reads back at its new feed (rounded down to 1 mm/min)
    import re

    body = ["G21 G90 F1000", *(w + c for w, c in lines)]
    text = eol.join(body) + eol
    try:
        tp = parse_gcode(text, source="fuzz.nc")
    except InputError:
        return
    moving = sorted({m.line for m in tp if m.feed is not None})
    new = {n: f for n, f in zip(moving, feeds, strict=False)}
    out = rewrite_gcode_feeds(text, new)
    strip = re.compile(r"\s*F\s*[-+]?(?:\d+\.?\d*|\.\d+)(?![^(]*\))", re.IGNORECASE)

    def code_only(t: str) -> list[str]:
        return [strip.sub("", ln.split(";")[0]) + ";" + ln.partition(";")[2]
                for ln in t.splitlines(keepends=True)]  # fmt: skip

    assert code_only(out) == code_only(text)
    back = {m.line: m.feed for m in parse_gcode(out, source="fuzz.nc")}
    for n, f in new.items():
        want = math.floor(f * 60e3 + 1e-9) / 60e3
        if want > 0:
            assert back[n] == pytest.approx(want, abs=1e-12)


law_value = st.one_of(any_float, st.floats(1e-3, 1e3))


@FUZZ
@given(law_value, law_value, st.sampled_from(["exact", "junction", "blend", "round"]),
       law_value, st.one_of(st.none(), law_value))  # fmt: skip
def test_the_time_law_answers_within_its_limits_or_refuses(accel, fs, corner, jd, jerk):
    tp = parse_gcode("G21 G90\nG1 X10 F600\nG3 X20 Y10 I0 J10\nG1 Y20\nG1 X0 F1200\n")
    try:
        law = TimeLaw(acceleration=accel, fs=fs, corner=corner, junction_deviation=jd, jerk=jerk)
        tr = plan(tp, law)
    except MagclampError as exc:
        event("refused")
        assert "\n" not in str(exc)
        return
    event("planned")
    assert np.isfinite(tr.pose).all() and np.all(np.diff(tr.t) > 0)
    assert tr.speed.max() <= 1200 / 60e3 * (1 + 1e-9)


@functools.cache
def _clamp() -> PlanarParameters:
    return PlanarParameters.for_panel(2.54e-3)[0]


@FUZZ
@given(any_float, any_float, st.one_of(st.none(), any_float))
def test_optimize_arguments_are_checked_before_any_work(tolerance, box, max_feed):
    tp = parse_gcode("G21 G90\nG1 X10 F600\n")
    params = _clamp()
    ok = (
        math.isfinite(tolerance) and tolerance > 0 and math.isfinite(box)
        and 0 <= box < 0.5
        and (max_feed is None or (math.isfinite(max_feed) and max_feed > 0))
    )  # fmt: skip
    assume(not ok)  # a valid call runs the search: the optimize tests cover it
    with pytest.raises(MagclampError) as exc:
        optimize_feeds(tp, params, tolerance, box=box, max_feed=max_feed)
    assert "\n" not in str(exc.value)


VALID_SPEC = {
    "clamp": {
        "mass": "0.67kg",
        "stiffness": "14967N/m",
        "damping": "0.909",
        "friction_force": "11.3N",
    },
    "motion": {
        "kind": "sine",
        "amplitude": "2mm",
        "frequency": "5Hz",
        "duration": "0.2s",
        "fs": "2kHz",
    },
    "sweep": {"frequency": ["2Hz", "5Hz"]},
    "output": {"metrics": ["max_error"]},
}
spec_value = st.one_of(
    st.text(max_size=8),
    st.integers(-3, 5),
    st.sampled_from(["0s", "-2mm", "5", "1e9Hz", "kg", "2N", "sine", "path", "nope"]),
    st.lists(st.sampled_from(["2Hz", "5Hz", "x", "", "-1Hz"]), max_size=3),
)


@FUZZ
@given(
    st.sampled_from(sorted(VALID_SPEC)),
    st.sampled_from(["mass", "kind", "frequency", "amplitude", "metrics", "duration", "x"]),
    st.one_of(st.none(), spec_value),
)
def test_a_valid_spec_with_one_key_changed_is_valid_or_refused_naming_it(section, key, value):
    import copy

    spec = copy.deepcopy(VALID_SPEC)
    if value is None:
        spec[section].pop(key, None)
    else:
        spec[section][key] = value
    _spec_outcome(spec, key)


def _toml(spec):
    def toml(v):
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        if isinstance(v, list):
            return "[" + ", ".join(toml(x) for x in v) + "]"
        return str(v)

    return "".join(
        f"[{sec}]\n" + "".join(f"{k} = {toml(v)}\n" for k, v in body.items())
        for sec, body in spec.items()
    )


def _spec_outcome(spec, key=None):
    import tomllib

    text = _toml(spec)
    try:
        tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        assume(False)  # our own TOML writer's miss (control characters), not the spec's
    try:
        s = parse_spec(text)
    except InputError as exc:
        event("refused")
        assert "\n" not in str(exc)
        if key is not None:  # the one key changed is what the refusal names
            assert key in str(exc), (key, str(exc))
        return
    event("valid")
    assert s.n_cases >= 1


@FUZZ
@given(
    st.dictionaries(
        st.sampled_from(["clamp", "motion", "sweep", "random", "output", "bogus"]),
        st.dictionaries(
            st.sampled_from(["mass", "kind", "frequency", "n", "amplitude", "metrics", "x"]),
            st.one_of(
                st.text(max_size=8),
                st.integers(-3, 5),
                st.lists(st.sampled_from(["2Hz", "5Hz", "x", ""]), max_size=3),
            ),
            max_size=4,
        ),
        max_size=5,
    )
)
def test_any_sweep_spec_is_valid_or_refused_before_work(spec):
    _spec_outcome(spec)


# -- the plane (issue 19): parameters, simulate_planar and its batch, the limit surface --

CONTACT = st.sampled_from(["disc", "annulus", "ellipsoid", "pads"])
PADS3 = ((0.04, 0.0), (-0.02, 0.0346), (-0.02, -0.0346))


def _planar(m, inertia, k, kt, c, fk, contact):
    extra = {"inner_radius": 0.01} if contact == "annulus" else {}
    if contact == "pads":
        extra = {"pads": PADS3}
    return PlanarParameters(
        mass=m,
        inertia=inertia,
        stiffness=k,
        rotational_stiffness=kt,
        damping=c,
        friction_force=fk,
        contact=contact,
        contact_radius=0.04,
        **extra,
    )


@FUZZ
@given(any_float, any_float, any_float, any_float, any_float, any_float, CONTACT)
def test_planar_parameters_are_valid_or_refused(m, inertia, k, kt, c, fk, contact):
    try:
        p = _planar(m, inertia, k, kt, c, fk, contact)
    except MagclampError:
        event("refused")
        return
    event("accepted")
    for v in (p.mass, p.inertia, p.stiffness, p.dead_band, p.max_torque):
        assert math.isfinite(v)


@FUZZ
@given(
    st.floats(1e-300, 1e300),
    st.floats(1e-300, 1e300),
    st.floats(1e-300, 1e300),
    st.floats(1e-300, 1e300),
    st.floats(0.0, 1e300),
    st.floats(0.0, 1e300),
    CONTACT,
    st.integers(2, 60),
    st.floats(1e-6, 1.0),
    st.floats(-1.0, 1.0),
    st.floats(-3.0, 3.0),
)
def test_simulate_planar_answers_finitely_or_says_why_not(
    m, inertia, k, kt, c, fk, contact, n, dt, amp, rot
):
    try:
        p = _planar(m, inertia, k, kt, c, fk, contact)
        t = np.arange(n) * dt
        s = np.sin(2 * np.pi * t / (t[-1] + dt))
        master = np.column_stack([amp * s, 0.5 * amp * s, rot * s])
        res = simulate_planar(p, t, master)
    except MagclampError:
        event("refused")
        return
    event("converged" if res.converged else "not converged")
    finite = np.isfinite(res.pose).all() and np.isfinite(res.velocity).all()
    # never a non-finite result called converged, never a non-convergence without a reason
    assert finite or not res.converged
    assert res.converged or res.reason


@FUZZ
@given(st.lists(st.floats(0.0, 30.0), min_size=1, max_size=4), CONTACT, st.floats(-5e-3, 5e-3))
def test_simulate_planar_batch_is_the_single_runs_or_refused(fks, contact, amp):
    try:
        plist = [_planar(0.67, 2e-3, 14967.0, 20.0, 0.9, fk, contact) for fk in fks]
    except MagclampError:
        return
    t = np.arange(200) / 1e4
    master = np.column_stack([amp * np.sin(40 * t), 0 * t, 0.01 * np.sin(30 * t)])
    batch = simulate_planar_batch(plist, t, master, workers=2)
    for p, r in zip(plist, batch.results, strict=True):
        assert np.array_equal(r.pose, simulate_planar(p, t, master).pose)


wrench_rows = st.lists(st.tuples(any_float, any_float, any_float), min_size=1, max_size=4).map(
    np.array
)


@FUZZ
@given(wrench_rows, CONTACT, any_float)
def test_limit_surface_functions_answer_finitely_or_refuse(rows, contact, fn):
    kw = {"contact": contact, "friction_force": fn}
    if contact == "pads":
        kw["pads"] = PADS3
    else:
        kw["contact_radius"] = 0.04
    if contact == "annulus":
        kw["inner_radius"] = 0.01
    try:
        w = friction_wrench(rows, **kw)
    except MagclampError:
        event("refused")
    else:
        assert np.isfinite(w).all() and w.shape == rows.shape
    try:
        tw = sliding_twist(rows, **kw)
    except MagclampError:
        event("refused")
    else:
        assert np.isfinite(tw).all() and tw.shape == rows.shape


@pytest.mark.parametrize(
    "call,match",
    [  # issue 21, point 12: library calls answered without validation
        (lambda: ClampParameters("0.67", 14967.0, 0.9, 11.3), "must be a number"),
        (lambda: ClampParameters(True, 14967.0, 0.9, 11.3), "must be a number"),
        (lambda: simulate(None, np.arange(10.0), np.zeros(10)), "ClampParameters"),
        (lambda: simulate(ClampParameters(0.67, 14967.0, 0.9, 11.3), np.arange(10) / 1e3,
                          np.zeros(10) + 1j), "real"),
        # issue 35: times given as text were read as numbers; the batch dropped an
        # imaginary part with only a warning; steady_state and transfer_function of None
        (lambda: simulate(ClampParameters(0.67, 14967.0, 0.9, 11.3), ["0", "1e-4"],
                          [0.0, 1e-5]), "`t` must be numbers"),
        (lambda: __import__("magclamp.slave.simulation").slave.simulation.simulate_batch(
            ClampParameters(0.67, 14967.0, 0.9, 11.3), np.arange(10) / 1e3,
            np.zeros(10) + 1j), "`r1` must be real"),
        (lambda: steady_state(None, 2e-3, 5.0), "ClampParameters"),
        (lambda: __import__("magclamp").transfer_function(None), "ClampParameters"),
        (lambda: __import__("magclamp").den_hartog(-1.0, 0.01, 0.1), "`r`"),
        (lambda: __import__("magclamp").nonstop_boundary(float("nan")), "finite"),
        (lambda: __import__("magclamp").regime_map(
            ClampParameters(0.67, 14967.0, 0.9, 11.3), [-1.0, 2.0], [1e-3]), "frequency"),
    ],
)  # fmt: skip
def test_library_calls_are_validated(call, match):
    with pytest.raises(MagclampError, match=match):
        call()


@pytest.mark.parametrize(
    ("text", "kind", "si"),
    [
        # issue 22: g is standard gravity wherever an acceleration is read (CGPM 1901:
        # 9.80665 m/s^2), and a mass keeps its gram
        ("0.2g", "acceleration", 0.2 * 9.80665),
        ("2 g", "acceleration", 2 * 9.80665),
        ("50g/s", "jerk", 50 * 9.80665),
        ("670g", "mass", 0.67),
        ("2kg", "mass", 2.0),
    ],
)
def test_g_is_gravity_for_accelerations_and_a_gram_for_masses(text, kind, si):
    assert parse_quantity(text, kind, "--x") == pytest.approx(si, rel=1e-12)


DESIGN_SPEC = {
    "program": {"path": "p.nc", "feed": "3m/min", "tolerance": "2mm"},
    "panels": {"min": "2mm", "max": "4mm", "num": 2},
    "free": {"diameter": ["8mm", "16mm"], "per_set": [2, 4], "grade": ["N35", "N52"]},
    "search": {"population": 2, "generations": 1, "seed": 0},
}
design_value = st.one_of(
    st.text(max_size=8),
    st.integers(-3, 60),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(["0mm", "-2mm", "N42", "N99", "3m/min", "1e9kg", "fast"]),
    st.lists(st.sampled_from(["2mm", "8mm", "x", "", "N42", 3, -1]), max_size=3),
)


@FUZZ
@given(
    st.sampled_from(
        [(s, k) for s, t in DESIGN_SPEC.items() for k in t]
        + [("free", k) for k in ("height", "set_radius", "pad_radius", "friction_coefficient")]
    ),
    design_value,
)
def test_a_design_spec_with_one_key_changed_is_valid_or_refused_naming_it(key, value):
    # issue 21: the fuzz suite reaches the design API; before any evaluation
    from magclamp.design import parse_design_spec

    section, name = key
    doc = {s: dict(t) for s, t in DESIGN_SPEC.items()}
    doc.setdefault(section, {})[name] = value
    text = "\n".join(
        f"[{s}]\n" + "\n".join(f"{k} = {_toml_value(v)}" for k, v in t.items())
        for s, t in doc.items()
    )
    try:
        spec = parse_design_spec(text)
    except MagclampError as exc:
        event("refused")
        assert "\n" not in str(exc)
        return
    event("valid")
    assert spec.tolerance > 0 and spec.free


def _toml_value(v):
    import json

    if isinstance(v, float) and not math.isfinite(v):
        return {math.inf: "inf", -math.inf: "-inf"}.get(v, "nan")
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return json.dumps(v)
