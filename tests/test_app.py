"""The app's session without a browser: what the page computes is the library's answer,
uploads are bounded and kept in a private folder, bad input is one line."""

from __future__ import annotations

import pytest

pytest.importorskip("panel", reason="the app extra (magclamp[app]) is not installed")

import numpy as np

from magclamp.app.session import MAX_UPLOAD, Inputs, Session
from magclamp.cli import main
from magclamp.errors import InputError
from magclamp.planar import PlanarParameters
from magclamp.toolpath import follow, parse_gcode


def test_the_example_is_the_repositorys_pocket():
    from pathlib import Path

    ex = Path(__file__).resolve().parents[1] / "examples" / "pocket.nc"
    assert Session.example() == ex.read_bytes()


def test_the_verdict_is_follows_own():
    with Session() as s:
        s.upload("slot.nc", b"G21 G90\nG1 X40 F3000\nG1 Y5\nG1 X0\n")
        got = s.follow(Inputs(panel=3e-3, tolerance=1.2e-3))
    p = PlanarParameters.for_panel(3e-3)[0]
    want = follow(parse_gcode("G21 G90\nG1 X40 F3000\nG1 Y5\nG1 X0\n"), p, tolerance=1.2e-3)
    assert got.max_error == want.max_error and got.verdict == want.verdict


@pytest.mark.parametrize(
    ("name", "data", "match"),
    [
        ("big.nc", b"G1 X1 F100\n" * (MAX_UPLOAD // 10), "MB an upload may have"),
        ("notes.docx", b"G1 X1 F100\n", "not a program"),
    ],
)
def test_uploads_refused_in_one_line(name, data, match):
    with Session() as s:
        with pytest.raises(InputError, match=match) as e:
            s.upload(name, data)
        assert "\n" not in str(e.value)
        assert s.name == "pocket.nc"  # the program before stays


def test_bad_values_and_files_are_the_command_lines_refusals():
    with Session() as s:
        with pytest.raises(InputError, match="`tolerance` must be > 0"):
            s.follow(Inputs(tolerance=0.0))
        s.upload("../../etc/passwd.nc", b"G21\nG1 X10 F3000\nG65 P9000\n")
        assert s.name == "passwd.nc"  # a name, never a path outside the private folder
        with pytest.raises(InputError) as e:
            s.follow(Inputs())
        assert s.message(e.value) == "error: passwd.nc:3: macro calls (G65) are not supported"
        s.upload("pocket.nc", Session.example())
        s.upload_params("p.json", b'{"mass": "heavy"}')
        with pytest.raises(InputError, match="parameter file"):
            s.follow(Inputs())


def test_the_report_is_one_page_with_its_figure():
    with Session() as s:
        html = Session.report(s.follow(Inputs()), "pocket.nc").decode()
    assert html.startswith("<!DOCTYPE html>") and "data:image/png;base64," in html
    assert "http://" not in html and "https://" not in html


def test_cli_app_refuses_a_bad_port(capsys):
    assert main(["app", "--port", "70000", "--no-browser"]) == 2
    assert "--port must be 0-65535" in capsys.readouterr().err


def test_cli_app_refuses_a_port_in_use_with_exit_2(capsys):
    # issue 35: a port another program listens on was an internal error (exit 1)
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        assert main(["app", "--port", str(port), "--no-browser"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"error: --port {port}: in use by another program; choose another "
                   "(--port 0 takes any free one)."]  # fmt: skip


def test_the_page_s_probability_is_follow_uncertainty_s(tmp_path, capsys):
    # issue 36: a probability beside the verdict when the parameters come from an
    # identification; the page's number is the command line's on the same draws
    import json

    from magclamp.uncertainty.spec import IDENTIFIED

    cov = np.diag([200.0**2, 0.05**2, 0.4**2])
    ident = {"stiffness": 14967.0, "damping": 0.909, "friction_force": 11.3, "mass": 0.67,
             "covariance": {a: {b: float(cov[i, j]) for j, b in enumerate(IDENTIFIED)}
                            for i, a in enumerate(IDENTIFIED)}}  # fmt: skip
    u = tmp_path / "ident.json"
    u.write_text(json.dumps(ident))
    slot = b"G21 G90\nG1 X40 F3000\nG1 Y5\nG1 X0\n"
    (tmp_path / "slot.nc").write_bytes(slot)
    with Session() as s:
        s.upload("slot.nc", slot)
        assert s.probability(Inputs(panel=3e-3, tolerance=1.2e-3)) is None  # no file yet
        s.upload_params("ident.json", u.read_bytes())
        page = s.probability(Inputs(panel=3e-3, tolerance=1.2e-3), samples=12)
    argv = ["follow", str(tmp_path / "slot.nc"), "--params", str(u), "--panel", "3mm",
            "--tolerance", "1.2mm", "--uncertainty", str(u), "--samples", "12",
            "--engine", "serial", "--json"]  # fmt: skip
    assert main(argv) == 0
    cli = json.loads(capsys.readouterr().out)
    assert page.samples == cli["samples"] == 12
    assert page.probability == cli["probability"]
    assert page.max_error_quantiles == pytest.approx(cli["max_error_quantiles"], rel=1e-12)
