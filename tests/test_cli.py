"""The command line: JSON keys, units, exit statuses, no partial output."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from magclamp.cli import main

CLAMP = [
    "--mass",
    "0.67kg",
    "--stiffness",
    "14.967kN/m",
    "--damping",
    "0.9",
    "--friction",
    "11.3N",
]


def run(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_steady_state_json_keys_and_reference_value(capsys):
    code, out, err = run(
        ["steady-state", *CLAMP, "--amplitude", "2mm", "--frequency", "20Hz", "--json"], capsys
    )
    assert code == 0 and err == ""
    d = json.loads(out)
    # the command's JSON is the library's as_dict for the same clamp (its keys are checked
    # in test_steady.py), number for number
    from magclamp import ClampParameters, steady_state

    lib = steady_state(ClampParameters(0.67, 14967.0, 0.9, 11.3), 2e-3, 20.0).as_dict()
    assert set(d) == set(lib) and d["amplitude_exact"] == pytest.approx(lib["amplitude_exact"])
    assert d["regime"] == "continuous"
    assert d["amplitude_exact"] == pytest.approx(6.0770e-3, abs=5e-8)  # physics notes


def test_steady_state_stick_slip_has_null_exact(capsys):
    code, out, _ = run(
        ["steady-state", *CLAMP, "--amplitude", "0.002", "--frequency", "2", "--json"], capsys
    )
    d = json.loads(out)
    assert code == 0 and d["regime"] == "stick-slip" and d["amplitude_exact"] is None
    assert d["amplitude_simulated"] > 0


def test_steady_state_table(capsys):
    code, out, _ = run(
        ["steady-state", *CLAMP, "--amplitude", "2mm", "--frequency", "2Hz"], capsys
    )
    assert code == 0 and "regime" in out and "stick-slip" in out and "mm" in out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["steady-state", *CLAMP, "--amplitude", "2kg", "--frequency", "2"], "--amplitude"),
        (["steady-state", *CLAMP, "--amplitude", "2mm", "--frequency", "-2"], "`frequency`"),
        (
            [
                "steady-state",
                "--mass",
                "-1",
                "--stiffness",
                "1",
                "--damping",
                "0",
                "--amplitude",
                "1",
                "--frequency",
                "1",
            ],
            "`mass` must be > 0 kg; got -1.0.",
        ),
        (
            [
                "steady-state",
                *CLAMP,
                "--static-friction",
                "1N",
                "--amplitude",
                "1mm",
                "--frequency",
                "1",
            ],
            "`static_friction_force` must be >=",
        ),
        (["steady-state", *CLAMP], "required"),
        (["nonsense"], "invalid choice"),
        (["simulate", *CLAMP, "--master", "sine:2mm@2Hz"], "--duration and --fs"),
        (
            ["simulate", *CLAMP, "--master", "sine:2mm", "--duration", "1", "--fs", "1kHz"],
            "expected sine:AMP@FREQ",
        ),
        (["simulate", *CLAMP, "--master", "/no/such.csv"], "no such file"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, args, message):
    code, out, err = run(args, capsys)
    assert code == 2
    assert out == ""
    assert err.startswith("error: ") and err.count("\n") == 1
    assert message in err


def test_simulate_writes_csv_and_json(tmp_path, capsys):
    out_csv = tmp_path / "slave.csv"
    png = tmp_path / "slave.png"
    code, out, _ = run(
        [
            "simulate",
            *CLAMP,
            "--master",
            "sine:3mm@2Hz",
            "--duration",
            "1s",
            "--fs",
            "2kHz",
            "--out",
            str(out_csv),
            "--plot",
            str(png),
            "--json",
        ],
        capsys,
    )
    assert code == 0
    d = json.loads(out)
    assert d["n_stops"] > 0 and d["stops_per_cycle"] > 0 and d["model"] == "coulomb"
    data = np.loadtxt(out_csv, delimiter=",", skiprows=1)
    assert data.shape == (2001, 5)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out_csv.read_text().splitlines()[0] == "time,r1,r2,v2,stuck"


def test_simulate_equivalent_with_given_amplitude(capsys):
    code, out, _ = run(
        [
            "simulate",
            *CLAMP,
            "--master",
            "sine:2mm@2Hz",
            "--duration",
            "1",
            "--fs",
            "1kHz",
            "--model",
            "equivalent",
            "--equivalent-amplitude",
            "2mm",
            "--equivalent-frequency",
            "2Hz",
            "--json",
        ],
        capsys,
    )
    # Eq. (4) with the textbook amplitude at 2 mm, 2 Hz (test_model: 648.2 N s/m at C = 0)
    assert code == 0 and json.loads(out)["equivalent_damping"] == pytest.approx(648, rel=0.01)
    code, _, err = run(
        [
            "simulate",
            *CLAMP,
            "--master",
            "sine:2mm@2Hz",
            "--duration",
            "1",
            "--fs",
            "1kHz",
            "--equivalent-amplitude",
            "2mm",
        ],
        capsys,
    )
    assert code == 2 and "go with --model equivalent" in err


def test_simulate_from_a_csv_master_leaves_it_untouched(tmp_path, capsys):
    t = np.arange(1000) / 1000.0
    src = tmp_path / "master.csv"
    np.savetxt(
        src,
        np.column_stack([t, 2e-3 * np.sin(2 * np.pi * 3 * t)]),
        delimiter=",",
        header="time,master",
        comments="",
    )
    before = src.read_bytes()
    code, out, _ = run(
        ["simulate", *CLAMP, "--master", str(src), "--model", "equivalent", "--json"], capsys
    )
    assert code == 0 and json.loads(out)["equivalent_damping"] > 0
    assert src.read_bytes() == before


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("", "empty file"),
        ("time,master\n0,1\n0,2\n", "not strictly increasing at row 3"),
        ("time,master\n0,1\n1,nan\n", "row 3, column 'master'"),
        ("time,master\n0,1\n1,abc\n", "is not a number"),
        ("time,a,b\n0,1,2\n1,2,3\n", "choose a channel"),
        ("a\n1\n2\n", "no 'time' column"),
    ],
)
def test_bad_csv_files(tmp_path, capsys, content, message):
    src = tmp_path / "m.csv"
    src.write_text(content)
    out_csv = tmp_path / "out.csv"
    code, out, err = run(["simulate", *CLAMP, "--master", str(src), "--out", str(out_csv)], capsys)
    assert code == 2 and out == "" and message in err
    assert not out_csv.exists()
    assert list(tmp_path.iterdir()) == [src]  # no temporary left behind


def test_paper_json_and_table(capsys):
    code, out, _ = run(["paper", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and {"table1", "eq8", "table2", "eq14", "errata"} <= set(d)
    code, out, _ = run(["paper"], capsys)
    assert code == 0 and "Table 1" in out and "Errata" in out


def test_console_script_and_debug():
    exe = [sys.executable, "-m", "magclamp.cli"]
    ok = subprocess.run([*exe, "--version"], capture_output=True, text=True)
    assert ok.returncode == 0 and "magclamp" in ok.stdout
    args = ["steady-state", "--mass", "0", "--stiffness", "1", "--damping", "0",
            "--amplitude", "1", "--frequency", "1"]  # fmt: skip
    bad = subprocess.run([*exe, *args], capture_output=True, text=True)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    dbg = subprocess.run(
        [*exe, *args, "--debug"],
        capture_output=True,
        text=True,
    )
    assert dbg.returncode != 0 and "Traceback" in dbg.stderr


def test_magnets_json_keys_and_reference(capsys):
    code, out, _ = run(["magnets", "--gaps", "5mm,7mm", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and {"gaps", "axial_force", "lateral_stiffness"} <= set(d)
    assert d["gaps"] == [0.005, 0.007]
    assert d["axial_force"][0] == pytest.approx(17.58, abs=0.005)  # physics notes section 4
    code, out, _ = run(
        [
            "magnets",
            "--layout",
            "clamp",
            "--grade",
            "N42",
            "--gaps",
            "5mm",
            "--offset",
            "1mm",
            "--json",
        ],
        capsys,
    )
    d = json.loads(out)
    assert {"lateral_force", "rotational_stiffness"} <= set(d) and d["lateral_force"][0] > 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["magnets", "--gaps", "5kg"], "--gaps expects a length"),
        (["magnets", "--gaps", "5mm", "--grade", "N42", "--polarization", "1.2T"], "not both"),
        (["magnets", "--gaps", "5mm", "--grade", "N99"], "unknown grade"),
        (["magnets", "--gaps", "0"], "`gaps` must be"),
    ],
)
def test_magnets_bad_input(capsys, args, message):
    code, out, err = run(args, capsys)
    assert code == 2 and out == "" and message in err


def test_synth_then_identify(tmp_path, capsys):
    path = tmp_path / "hit.tdms"
    code, out, _ = run(
        [
            "synth",
            "impact",
            "--mass",
            "0.67",
            "--stiffness",
            "14967",
            "--damping",
            "0.909",
            "--out",
            str(path),
            "--json",
        ],
        capsys,
    )
    assert code == 0 and json.loads(out)["synthetic"] is True
    png = tmp_path / "decay.png"
    code, out, err = run(
        [
            "identify",
            str(path),
            "--mass",
            "0.67kg",
            "--channel",
            "slave",
            "--hammer",
            "hammer",
            "--sensitivity",
            "10mV/g",
            "--hammer-sensitivity",
            "0.23mV/N",
            "--plot",
            str(png),
            "--json",
        ],
        capsys,
    )
    assert code == 0, err
    d = json.loads(out)
    # the command's JSON is the library's answer on the same file, key for key
    from magclamp.identification import identify
    from magclamp.recordings import read_recording

    lib = identify(read_recording(path), 0.67, channel="slave", hammer="hammer",
                   sensitivity=10e-3 / 9.80665, hammer_sensitivity=0.23e-3)  # fmt: skip
    assert set(d) == set(lib.as_dict())
    assert d["stiffness"] == pytest.approx(lib.stiffness, rel=1e-9)  # 10 mV/g, either way
    assert d["stiffness"] == pytest.approx(14967.0, rel=3e-3)  # the synthesised clamp
    assert png.read_bytes()[:4] == b"\x89PNG"
    # a folder: one row per file
    code, out, _ = run(
        [
            "identify",
            str(tmp_path),
            "--mass",
            "0.67",
            "--hammer",
            "hammer",
            "--channel",
            "slave",
            "--sensitivity",
            "10mV/g",
            "--hammer-sensitivity",
            "0.23mV/N",
        ],
        capsys,
    )
    assert code == 0 and "hit.tdms" in out


def test_identify_bad_input(tmp_path, capsys):
    path = tmp_path / "hit.csv"
    path.write_text("time,slave [V]\n0,1\n0.1,2\n0.2,3\n")
    code, out, err = run(["identify", str(path), "--mass", "0.67"], capsys)
    assert code == 2 and out == "" and "give its sensitivity" in err
    code, _, err = run(["identify", str(path), "--mass", "0.67", "--sensitivity", "10mV"], capsys)
    assert code == 2 and "--sensitivity expects volts per" in err
    code, _, err = run(
        ["identify", str(path), "--mass", "0.67", "--hammer", "nope", "--sensitivity", "10mV/g"],
        capsys,
    )
    assert code == 2 and "no channel 'nope'" in err


def test_stiffness_command(capsys):
    code, out, _ = run(
        ["stiffness", "--force", "43.51N", "--displacement", "3mm", "--mass", "0.67kg", "--json"],
        capsys,
    )
    assert code == 0 and json.loads(out)["stiffness"] == pytest.approx(14503.33, abs=0.01)


def test_report_command(tmp_path, capsys):
    from magclamp.magnets import paper_gap_parameters
    from magclamp.recordings import write_recording
    from magclamp.synth import synth_hand, synth_impact

    p = paper_gap_parameters(5.04e-3).params
    write_recording(synth_hand(p, seed=2, duration=4.0).recording, tmp_path / "hand_5.04mm.csv")
    write_recording(
        synth_impact(p.with_(friction_force=0.0)).recording, tmp_path / "impact_5mm.tdms"
    )
    (tmp_path / "broken.csv").write_text("time,x\n0,1\n0,2\n")
    out = tmp_path / "out" / "report.html"
    assert main(["report", str(tmp_path), "--out", str(out), "--quiet"]) == 0
    text = out.read_text()
    assert "impact_5mm.tdms" in text and "hand_5.04mm.csv" in text
    assert "not strictly increasing" in text  # the broken file is reported, not fatal
    capsys.readouterr()
    assert main(["report", str(tmp_path / "nothing"), "--out", str(out)]) == 2
    assert "no such file or folder" in capsys.readouterr().err


def test_parameters_command(capsys):
    code, out, _ = run(["parameters", "--panel", "2.54mm", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["gap"] == pytest.approx(5.04e-3)
    # the Table 1 fit at 5.04 mm (gap_parameters doctest: 14789 N/m) and mu_k F_z
    assert d["parameters"]["stiffness"] == pytest.approx(14789, abs=1)
    assert "Table 1 fit" in d["sources"]["stiffness"]
    code, out, _ = run(
        ["parameters", "--panel", "3mm", "--source", "magnets", "--diameter", "12.7mm"], capsys
    )
    assert code == 0 and "magnet model" in out
    code, _, err = run(["parameters", "--panel=-1mm"], capsys)
    assert code == 2 and "`panel_thickness` must be >= 0 m" in err
