"""``magclamp simulate --planar``: keys, files, units in headers, bad input (exit 2)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from magclamp.cli import main
from magclamp.planar import PlanarParameters, simulate_planar

CLAMP = [
    "--mass", "0.67kg", "--stiffness", "14.967kN/m", "--damping", "0.909",
    "--friction", "11.3N", "--rotational-stiffness", "30N*m/rad", "--inertia", "1.2e-3kg*m^2",
]  # fmt: skip
PARAMS = PlanarParameters(
    mass=0.67,
    inertia=1.2e-3,
    stiffness=14967.0,
    rotational_stiffness=30.0,
    damping=0.909,
    rotational_damping=0.909 / (2 * np.sqrt(14967.0 * 0.67)) * 2 * np.sqrt(30.0 * 1.2e-3),
    friction_force=11.3,
)
KEYS = {
    "max_error",
    "max_rotation",
    "stick_fraction",
    "lost_coupling",
    "residual_offset",
    "events",
}


def run(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_json_keys_and_csv_columns(tmp_path, capsys):
    out = tmp_path / "slave.csv"
    code, stdout, err = run(
        ["simulate", "--planar", *CLAMP, "--master", "circle:4mm@3Hz", "--duration", "0.5s",
         "--fs", "10kHz", "--out", str(out), "--json"],
        capsys,
    )  # fmt: skip
    assert code == 0, err
    d = json.loads(stdout)
    assert KEYS <= set(d)
    assert all(set(e) == {"time", "kind"} for e in d["events"])
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert out.read_text().splitlines()[0] == "time,x,y,theta,stuck"
    # the same run from Python: the CLI adds nothing of its own
    t = np.arange(5001) / 1e4
    w = 2 * np.pi * 3 * t
    r = simulate_planar(PARAMS, t, np.column_stack([4e-3 * np.cos(w), 4e-3 * np.sin(w)]))
    assert d["max_error"] == pytest.approx(r.max_error, rel=1e-12)
    np.testing.assert_allclose(data[:, 1:4], r.pose, rtol=0, atol=1e-12)  # %.10g in the file
    np.testing.assert_array_equal(data[:, 4], r.stuck)


def test_master_file_with_units_in_the_header(tmp_path, capsys):
    t = np.arange(2001) / 1e4
    x, y, th = 3.0 * np.sin(2 * np.pi * 4 * t), 1.0 * np.sin(2 * np.pi * 2 * t), 2.0 * t
    f = tmp_path / "master.csv"
    np.savetxt(f, np.column_stack([t * 1e3, x, y, th]), delimiter=",", comments="",
               header="time [ms],x [mm],y [mm],theta [deg]")  # fmt: skip
    code, stdout, err = run(["simulate", "--planar", *CLAMP, "--master", str(f), "--json"], capsys)
    assert code == 0, err
    master = np.column_stack([x * 1e-3, y * 1e-3, np.radians(th)])
    r = simulate_planar(PARAMS, t, master)
    assert json.loads(stdout)["max_error"] == pytest.approx(r.max_error, rel=1e-9)


def test_panel_gives_the_magnet_clamp_and_flags_loss(capsys):
    code, stdout, err = run(
        ["simulate", "--planar", "--panel", "2.54mm", "--source", "magnets", "--master",
         "line:60mm@3m/s",
         "--duration", "0.2s", "--fs", "10kHz", "--json"],
        capsys,
    )  # fmt: skip
    assert code == 0, err
    d = json.loads(stdout)
    assert d["lost_coupling"] is True
    assert "lost coupling" in [e["kind"] for e in d["events"]]
    assert d["parameters"]["wrench"] == "nonlinear"


def test_panel_from_the_measured_tables_has_their_dead_band(capsys):
    code, stdout, err = run(
        ["simulate", "--planar", "--panel", "2.54mm", "--master", "circle:3mm@2Hz",
         "--duration", "0.2s", "--fs", "10kHz", "--json"],
        capsys,
    )  # fmt: skip
    assert code == 0, err
    p = json.loads(stdout)["parameters"]
    # Table 1 fit K = 14789 N/m, F = 0.17 x 67.84 N (gap_parameters at 2.54 + 2.5 mm)
    assert p["stiffness_matrix"][0][0] == pytest.approx(14788.5, rel=1e-4)
    assert p["dead_band"] == pytest.approx(0.17 * 67.84 / 14788.5, rel=1e-3)
    assert p["wrench"] == "scaled" and p["pull_out_offset"] > 0  # the magnets curve, scaled


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["--mass", "-1kg"], "mass"),
        (["--inertia", "0"], "inertia"),
        (["--damping", "-1"], "damping"),
        (["--static-friction", "5N"], "static_friction_force"),
        (["--contact-radius", "0"], "contact_radius"),
        (["--rotational-stiffness", "2mm"], "rotational"),
        (["--contact", "pads"], "--pads"),
        (["--contact", "pads", "--pads", "0,0;1"], "X,Y"),
        (["--master", "circle:4mm"], "expected"),
        (["--master", "spiral:4mm@3Hz"], "no such file"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(extra, match, tmp_path, capsys):
    base = ["simulate", "--planar", *CLAMP, "--master", "circle:4mm@3Hz", "--duration", "0.1s",
            "--fs", "10kHz", "--out", str(tmp_path / "o.csv")]  # fmt: skip
    for i in range(0, len(extra), 2):  # replace an option already given, or add it
        if extra[i] in base:
            base[base.index(extra[i]) + 1] = extra[i + 1]
        else:
            base += extra[i : i + 2]
    code, stdout, err = run(base, capsys)
    assert code == 2 and stdout == ""
    assert err.count("\n") == 1 and match in err, err
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize(
    ("rows", "match"),
    [
        ("time,x\n0,0\n1,0\n", "x and y"),
        ("time,x,y\n0,0,0\n0,1,0\n", "increas"),
        ("time,x,y\n0,0,0\n1,nan,0\n", "finite"),
    ],
)
def test_bad_master_files_exit_2(rows, match, tmp_path, capsys):
    f = tmp_path / "m.csv"
    f.write_text(rows)
    code, stdout, err = run(["simulate", "--planar", *CLAMP, "--master", str(f)], capsys)
    assert code == 2 and stdout == "" and match in err, err
    assert f.read_text() == rows  # input untouched


def test_plot_failure_leaves_no_csv(tmp_path, capsys):
    out = tmp_path / "o.csv"
    code, _, err = run(
        ["simulate", "--planar", *CLAMP, "--master", "sine:1mm@5Hz,45deg", "--duration", "0.1s",
         "--fs", "10kHz", "--out", str(out), "--plot", str(tmp_path / "nodir" / "p.png")],
        capsys,
    )  # fmt: skip
    assert code == 2, err
    assert not out.exists()


@pytest.mark.parametrize("planar", [[], ["--planar", "--rotational-stiffness", "30"]])
def test_a_run_too_long_to_hold_is_refused_up_front(planar, capsys):
    # issue 10: `--duration 1e7s` was a MemoryError (exit 1)
    code, stdout, err = run(
        ["simulate", *CLAMP[:8], *planar, "--master", "sine:1mm@2Hz", "--duration", "1e7s",
         "--fs", "10kHz"],
        capsys,
    )  # fmt: skip
    assert code == 2 and stdout == "" and "more than" in err, err
