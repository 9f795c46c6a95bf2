"""A table of user mistakes (issue 10): each exits 2 with one line, writes nothing, quickly.

Every case is a reproducer of something that once gave a silent wrong answer, a hang, or
a traceback. The expected exit status comes from the interface notes: 2 for bad input.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest

from magclamp.cli import main
from magclamp.cli._util import to_json

CLAMP = ["--mass", "0.67kg", "--stiffness", "14967N/m", "--damping", "0.909"]
SINE = ["--master", "sine:1mm@2Hz", "--duration", "0.5s", "--fs", "10kHz"]
STEADY = ["steady-state", *CLAMP, "--amplitude", "2mm"]


def run(args, capsys):
    t0 = time.perf_counter()
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err, time.perf_counter() - t0


CASES = [
    (["parameters", "--panel", "2,54mm"], "comma"),
    (["stiffness", "--force", "43,51N", "--displacement", "3mm", "--mass", "0.67kg"], "comma"),
    (["simulate", "--mass", "kg", "--stiffness", "14967", "--damping", "0.9", *SINE], "no number"),
    (["simulate", "--mass", "9**9**9kg", "--stiffness", "1", "--damping", "0", *SINE], "--mass"),
    ([*STEADY, "--frequency", "2Hz", "--friction", "11", "--mass", "1e-30"], "far outside"),
    (["simulate", *CLAMP, "--friction", "11", *SINE, "--mass", "1e-30"], "far outside"),
    (["simulate", *CLAMP, "--friction", "11", *SINE, "--mass", "1e-30", "--damping", "0"],
     "sub-intervals"),
    (["simulate", *CLAMP, *SINE, "--duration", "1e7s"], "more than"),
    (["simulate", *CLAMP, *SINE, "--out", ""], "empty file name"),
    (["synth", "impact", *CLAMP, "--out", "x.tdms", "--hits", "abc"], "--hits"),
    (["synth", "impact", *CLAMP, "--out", "x.tdms", "--seed", "-1"], "--seed"),
    (["synth", "impact", *CLAMP, "--out", "x.tdms", "--sensitivity", "1e400mV/g"], "finite"),
    # issue 21: negative values given as --opt=-value slipped past the checks
    (["synth", "hand", *CLAMP, "--friction", "11.3", "--amplitude=-8mm", "--out", "h.csv"],
     "--amplitude must be >= 0"),
    (["synth", "impact", *CLAMP, "--out", "x.csv", "--double-hit=-1ms"], "--double-hit"),
    (["simulate", *CLAMP, *SINE, "--fs=-10kHz"], "--fs must be > 0"),
    (["demo", "--out", ""], "empty name"),  # wrote the report into the working folder
    # issue 21: work in proportion to the input, refused before it is allocated
    (["synth", "impact", *CLAMP, "--out", "x.csv", "--duration", "1e7s"], "more than"),
    (["synth", "impact", *CLAMP, "--out", "x.csv", "--fs", "1GHz"], "more than"),
    (["parameters", "--panel", "3mm", "--source", "magnets", "--diameter", "1km"],
     "quadrature panels"),
    # issue 35: each of these wrote a file, or was refused for another reason, or exited 1
    (["synth", "impact", *CLAMP, "--out", "x.csv", "--duration", "0.1ms"], "holds no decay"),
    (["synth", "impact", *CLAMP, "--out", "x.csv", "--peak-force", "0"], "--peak-force"),
    (["synth", "impact", *CLAMP, "--out", "x.csv", "--fs", "1kHz"], "hammer pulse"),
    (["synth", "hand", *CLAMP, "--out", "x.csv", "--duration", "0.1ms"], "too short"),
    (["magnets", "--gaps", "5mm", "--offset", "1km"], "--offset: 1000 m is beyond"),
    (["report", ".", "--gap=-5mm", "--out", "r.html"], "--gap"),
    (["parameters", "--panel", "3mm", "--friction-coefficient", "abc"], "e.g. 1.5."),
]  # fmt: skip


@pytest.mark.parametrize(("args", "match"), CASES)
def test_user_mistakes_exit_2_with_one_line(args, match, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err, took = run(args, capsys)
    assert code == 2, err
    assert out == "" and err.count("\n") == 1 and err.startswith("error: ") and match in err, err
    assert not list(tmp_path.iterdir())  # nothing written
    assert took < 20


def test_debug_shows_the_traceback_and_keeps_the_status_of_bad_input(capsys):
    # issue 35: --debug on bad input re-raised, and the interpreter exited 1
    code, out, err, _ = run(["parameters", "--panel", "2,54mm", "--debug"], capsys)
    assert code == 2 and out == ""
    assert "Traceback" in err and err.strip().splitlines()[-1].startswith("error: --panel")


def test_bare_si_sensitivity_is_volts_per_metre_per_second_squared(tmp_path, capsys):
    # the interface notes: a bare number is SI (10 mV/g = 1.0197e-3 V/(m/s^2))
    outs = []
    for sens in ("10mV/g", str(10e-3 / 9.80665)):
        out = tmp_path / f"{len(outs)}.csv"
        argv = ["synth", "impact", *CLAMP, "--out", str(out), "--sensitivity", sens]
        assert run(argv, capsys)[0] == 0
        outs.append(out.read_text())
    assert outs[0] == outs[1]


def test_an_output_that_is_a_folder_or_the_input_is_refused(tmp_path, capsys):
    master = tmp_path / "m.csv"
    master.write_text("time,x\n0,0\n0.001,1e-4\n0.002,2e-4\n")
    before = master.read_text()
    for out in (str(tmp_path), str(master)):
        code, stdout, err, _ = run(
            ["simulate", *CLAMP, "--master", str(master), "--out", out], capsys
        )
        assert code == 2 and stdout == "" and err.count("\n") == 1, err
    assert master.read_text() == before
    files = ["--out", str(tmp_path / "a.csv"), "--plot", str(tmp_path / "nodir" / "p.png")]
    code, _, err, _ = run(["simulate", *CLAMP, *SINE, *files], capsys)
    assert code == 2 and not (tmp_path / "a.csv").exists()


def test_report_with_nothing_to_report_exits_2(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    code, _, err, _ = run(["report", str(empty), "--out", str(tmp_path / "r.html")], capsys)
    assert code == 2 and "no recordings" in err
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "a.csv").write_text("time,a\n0,1\n")
    code, _, err, _ = run(["report", str(bad), "--out", str(tmp_path / "r.html")], capsys)
    assert code == 2 and "a.csv" in err and not (tmp_path / "r.html").exists()


def test_rpm_and_rad_per_second_are_frequencies(capsys):
    for text in ("300rpm", "31.41592653589793rad/s", "1800deg/s"):
        code, out, err, _ = run([*STEADY, "--frequency", text, "--json"], capsys)
        assert code == 0, err
        assert json.loads(out)["frequency"] == pytest.approx(5.0, rel=1e-12)


def test_percent_noise_is_a_ratio(tmp_path, capsys):
    out = tmp_path / "x.tdms"
    args = ["synth", "impact", *CLAMP, "--out", str(out), "--noise", "1%", "--json"]
    code, _, err, _ = run(args, capsys)
    assert code == 0, err


def test_json_is_strict():
    assert (
        to_json({"a": float("nan"), "b": [float("inf"), 1.0]}) == '{"a": null, "b": [null, 1.0]}'
    )


def test_a_closed_pipe_ends_quietly():
    p = subprocess.run(
        f"{sys.executable} -m magclamp.cli paper | head -c 1 > /dev/null",
        shell=True,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert "Traceback" not in p.stderr and "BrokenPipe" not in p.stderr


def test_validate_takes_the_json_parameters_writes(tmp_path, capsys):
    from magclamp.magnets import paper_gap_parameters
    from magclamp.recordings import write_recording
    from magclamp.synth import synth_hand

    code, out, _, _ = run(["parameters", "--panel", "2.54mm", "--json"], capsys)
    pfile = tmp_path / "p.json"
    pfile.write_text(out)
    rec = tmp_path / "hand.csv"
    hand = synth_hand(paper_gap_parameters(5.04e-3).params, seed=1, duration=3.0)
    write_recording(hand.recording, rec)
    args = ["validate", str(rec), "--params", str(pfile), "--sensitivity", "10mV/g", "--json"]
    code, out, err, _ = run(args, capsys)
    assert code == 0, err
    given = json.loads(pfile.read_text())["parameters"]["stiffness"]
    assert json.loads(out)["parameters"]["stiffness"] == pytest.approx(given)


def test_a_panel_outside_the_tables_is_warned_and_an_absurd_one_refused(capsys):
    code, out, err, _ = run(["parameters", "--panel", "40mm", "--json"], capsys)
    assert code == 0 and "outside the measured 5-14 mm" in json.loads(out)["warnings"][0]
    code, out, err, _ = run(["parameters", "--panel", "4"], capsys)  # 4 m: a bare number is SI
    assert code == 2 and "not a clamp's" in err


def test_undamped_frictionless_resonance_is_refused_not_a_number(capsys):
    import math

    f = math.sqrt(14967.0 / 0.67) / (2 * math.pi)  # omega_n of the clamp, in Hz
    args = ["steady-state", "--mass", "0.67", "--stiffness", "14967", "--damping", "0",
            "--amplitude", "2mm", "--frequency", repr(f)]  # fmt: skip
    code, out, err, _ = run(args, capsys)
    assert code == 2 and out == "" and "without bound" in err


def test_batch_and_single_agree_on_a_frictionless_slave_at_rest():
    import numpy as np

    from magclamp import ClampParameters, simulate, simulate_batch

    p = ClampParameters(0.67, 14967.0, 0.909, 0.0)
    t = np.arange(100) / 1e4
    assert not simulate(p, t, 0 * t).stuck.any()
    assert not simulate_batch(p, t, 0 * t).stuck.any()


@pytest.mark.parametrize(
    "fields,match",
    [
        ({"friction_force": "lots"}, "`friction_force` must be a finite number"),
        ({"friction_force": True}, "`friction_force` must be a finite number"),
        ({"stiffness": None}, "`stiffness` must be a finite number"),
    ],
)
def test_a_parameter_file_with_a_bad_field_is_refused_not_read_as_zero(
    fields, match, tmp_path, capsys
):
    # issue 21: "friction_force": "lots" was dropped and the run used zero friction
    p = tmp_path / "p.json"
    base = {"mass": 0.67, "stiffness": 14967.0, "damping": 0.909, "friction_force": 11.3}
    p.write_text(json.dumps({**base, **fields}))
    code, _, err, _ = run(["follow", "examples/pocket.nc", "--params", str(p), "--model", "1d"],
                            capsys)  # fmt: skip
    assert code == 2 and match in err and err.count("\n") == 1


def test_a_parameters_file_with_an_unknown_field_is_refused(tmp_path, capsys):
    p = tmp_path / "p.json"
    d = {"parameters": {"mass": 0.67, "stiffness": 14967.0, "damping": 0.9, "frcition": 11.3}}
    p.write_text(json.dumps(d))
    code, _, err, _ = run(["follow", "examples/pocket.nc", "--params", str(p), "--model", "1d"],
                            capsys)  # fmt: skip
    assert code == 2 and "unknown field `frcition`" in err


def test_a_power_of_a_power_in_any_unit_string_is_refused_at_once(tmp_path, capsys):
    # issue 21: 9**9**9 hung pint in a sensitivity and in a CSV header's unit
    rec = tmp_path / "r.csv"
    rec.write_text("time,slave [9**9**9 m/s^2]\n0,1\n0.001,2\n0.002,3\n")
    good = tmp_path / "g.csv"
    good.write_text("time,slave\n0,1\n0.001,2\n0.002,3\n")
    for args in (
        ["identify", str(rec), "--mass", "0.67kg", "--channel", "slave"],
        ["identify", str(good), "--mass", "0.67kg", "--channel", "slave", "--sensitivity",
         "9**9**9 mV/g"],
    ):  # fmt: skip
        code, _, err, took = run(args, capsys)
        assert code == 2 and err.count("\n") == 1 and "9**9**9" in err and took < 20


def test_demo_under_a_file_is_refused(tmp_path, capsys):
    f = tmp_path / "f.txt"
    f.write_text("x")
    code, _, err, _ = run(["demo", "--out", str(f / "demo")], capsys)
    assert code == 2 and "is a file, not a folder" in err
    assert f.read_text() == "x"


def test_ctrl_c_prints_one_line_and_exits_130(monkeypatch, capsys):
    # issue 20: Ctrl-C anywhere gave a traceback
    import magclamp.cli.models as models

    def interrupted(a):
        raise KeyboardInterrupt

    monkeypatch.setattr(models, "cmd_paper", interrupted)
    code, out, err, _ = run(["paper"], capsys)
    assert code == 130 and out == "" and err.count("\n") == 1 and err.startswith("interrupted")
    from magclamp.cli import _resume_hint

    hint = _resume_hint(["sweep", "s.toml", "--out", "r.zarr"])
    assert hint == "resume with: magclamp sweep s.toml --out r.zarr --resume"


def test_help_shows_each_default_once_and_every_choices_default(capsys):
    # issue 20: "(default: the feed) (default: None)", and choice options without one
    for cmd in (["follow", "--help"], ["simulate", "--help"], ["identify", "--help"]):
        assert main(cmd) == 0
        text = capsys.readouterr().out
        assert "(default: None)" not in text
        entries = text.split("\n  -")  # one option each
        assert all(e.count("default") <= 1 for e in entries), [
            e for e in entries if e.count("default") > 1
        ]
    main(["follow", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    import re

    assert re.search(r"--corner \{exact,junction,blend\} [^-]*default: junction", text), text


@pytest.mark.parametrize("master", ["ramp", "constant"])
def test_the_equivalent_model_refuses_a_master_that_does_not_oscillate(master):
    # issue 21: a ramp gave an "equivalent damping" of 676.9 N s/m
    import numpy as np

    from magclamp import ClampParameters, simulate
    from magclamp.errors import InputError

    t = np.arange(20001) / 1e4
    r1 = 0.01 * t if master == "ramp" else np.full_like(t, 1e-3)
    with pytest.raises(InputError, match="needs an oscillating master"):
        simulate(ClampParameters(0.67, 14967.0, 0.909, 11.3), t, r1, model="equivalent")
