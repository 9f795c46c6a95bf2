"""Inverse design (issue 24): the spec, one candidate's verdict, the search's certificate.

Oracles: the candidate's verdict is ``follow``'s on a clamp assembled here from the magnet
model independently of ``magclamp.design`` (the paper's clamp must get the verdict
``follow`` gives it); every design reported feasible is checked here again, by ``follow``,
on the certificate's panels; a resumed search reads its log and evaluates nothing again;
the layout's geometry against its definition (magnets of a set ``spacing`` apart).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from magclamp.design import evaluate, layout_of, parse_design_spec, search, slave_mass
from magclamp.design.spec import PAPER_DESIGN
from magclamp.errors import InputError
from magclamp.magnets import MagnetLayout
from magclamp.planar import PlanarParameters
from magclamp.toolpath import TimeLaw, follow, read_gcode

SLOT = "G21 G90\nG1 X30 F3000\nG1 Y4\nG1 X0\n"

SPEC = """
[program]
path = "slot.nc"
feed = "3m/min"
tolerance = "{tol}"
[panels]
min = "2.54mm"
max = "2.54mm"
[free]
diameter = ["10mm", "14mm"]
friction_coefficient = 0.1
[search]
population = 2
generations = 1
seed = 2
"""


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("design")
    (d / "slot.nc").write_text(SLOT)
    return d


def _spec(folder, tol="2mm"):
    return parse_design_spec(SPEC.format(tol=tol), base=folder)


def _follow_here(x, spec, panel, program):
    """The clamp of design ``x`` at ``panel``, assembled here, and follow's verdict."""
    mass = slave_mass(x, spec)
    p = PlanarParameters.from_magnets(
        layout_of(x), panel + spec.pad_thickness, inertia=0.5 * mass * x["pad_radius"] ** 2,
        mass=mass, friction_coefficient=x["friction_coefficient"], wrench="linear",
        contact_radius=x["pad_radius"],
    )  # fmt: skip
    return follow(program, p, TimeLaw(acceleration=spec.acceleration), feed=spec.feed)


def test_per_set_layouts():
    assert MagnetLayout.clamp(per_set=3) == MagnetLayout.clamp()
    for n in (1, 2, 4, 6):
        lay = MagnetLayout.clamp(12.7e-3, 12.7e-3, per_set=n)
        assert len(lay.slave) == 3 * n
        if n > 1:  # neighbours of a set are the spacing (1.1 d) apart
            a, b = (np.array(m.position) for m in lay.slave[:2])
            assert np.hypot(*(a - b)) == pytest.approx(1.1 * 12.7e-3, rel=1e-12)
    with pytest.raises(InputError, match="per_set"):
        MagnetLayout.clamp(per_set=9)


def test_the_paper_clamp_gets_the_verdict_follow_gives_it(folder):
    spec = _spec(folder)
    prog = read_gcode(folder / "slot.nc")
    got = evaluate(dict(PAPER_DESIGN), spec, [2.54e-3], prog)
    here = _follow_here(dict(PAPER_DESIGN), spec, 2.54e-3, prog)
    assert got["worst_error"] == here.max_error
    assert got["feasible"] == (here.verdict == "follows" and here.max_error <= spec.tolerance
                               and got["static_dead_band"] < spec.tolerance)  # fmt: skip
    # the paper's slave: 0.67 kg with its nine 12.7 mm magnets (the housing's default)
    assert slave_mass(dict(PAPER_DESIGN), spec) == pytest.approx(0.67, abs=1e-4)


@pytest.fixture(scope="module")
def searched(folder, tmp_path_factory):
    """A search over two continuous variables (diameter, height), logged: 25 designs."""
    spec = parse_design_spec(SPEC2, base=folder)
    log = tmp_path_factory.mktemp("search") / "log.jsonl"
    return spec, search(spec, engine="serial", log=log), log


def test_search_certifies_what_it_reports_and_resumes(folder, searched):
    spec, res, log = searched
    d = res.as_dict()
    assert d["evaluations"] == len(res.designs) >= 4
    assert json.loads(json.dumps(d, default=str))["evaluations"] == d["evaluations"]
    prog = read_gcode(folder / "slot.nc")
    reported = ([res.best] if res.best else []) + res.front
    assert reported, "the slot at 2 mm has feasible designs (the paper's dead band is 1.2 mm)"
    for x in reported:
        assert x["certified"] and x["certified_margin"] >= 1.0
        for panel in spec.panel_grid(4):  # the certificate, checked here by follow
            r = _follow_here({k: x[k] for k in spec.variables}, spec, panel, prog)
            assert r.max_error <= spec.tolerance and not r.lost_coupling
    assert res.margin == res.best["certified_margin"]
    # the front: none of its designs is both heavier and of a smaller margin than another
    for a in res.front:
        assert not any(b["mass"] < a["mass"] and b["margin"] > a["margin"] for b in res.front)
    lines = log.read_text().count("\n")
    again = search(spec, engine="serial", log=log)
    assert log.read_text().count("\n") == lines  # nothing evaluated twice
    assert again.best == res.best and len(again.designs) == len(res.designs)
    ds = res.to_dataset()
    assert ds.sizes["design"] == len(res.designs) and "margin" in ds


def test_nothing_meets_a_tolerance_below_every_dead_band(folder):
    text = SPEC.format(tol="0.3mm").replace("generations = 1", "generations = 0")
    spec = parse_design_spec(text, base=folder)
    res = search(spec, engine="serial")  # the first population alone
    assert res.best is None and res.front == []
    assert any("no design meets" in n for n in res.notes)
    assert "dead band" in res.closest["limits"]


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (('feed = "3m/min"', 'feed = "fast"'), r"\[program\] feed"),
        (("[search]", "[serch]"), r"unknown section \[serch\]"),
        (('diameter = ["10mm", "14mm"]', 'diameter = ["14mm", "10mm"]'), "range must rise"),
        (('diameter = ["10mm", "14mm"]', 'grade = ["N99"]'), r"\[free\] grade"),
        (('diameter = ["10mm", "14mm"]', "per_set = [2, 12]"), r"\[free\] per_set"),
        (("population = 2\ngenerations = 1", "population = 50\ngenerations = 200"), "exceed"),
        (('diameter = ["10mm", "14mm"]', "diameter = 0.012"), "no variable to search"),
    ],
)
def test_bad_specs_are_refused_naming_the_key(folder, edit, match):
    with pytest.raises(InputError, match=match):
        parse_design_spec(SPEC.format(tol="2mm").replace(*edit), base=folder)


def test_cli_refuses_an_existing_output_and_a_bad_suffix(folder, tmp_path, capsys):
    from magclamp.cli import main

    spec = tmp_path / "s.toml"
    spec.write_text(SPEC.format(tol="2mm").replace('path = "slot.nc"',
                                                   f'path = "{folder / "slot.nc"}"'))  # fmt: skip
    (tmp_path / "d.zarr").mkdir()
    assert main(["design", str(spec), "--out", str(tmp_path / "d.zarr")]) == 2
    assert "exists" in capsys.readouterr().err
    assert main(["design", str(spec), "--out", str(tmp_path / "d.csv")]) == 2
    assert ".zarr folder or a .nc file" in capsys.readouterr().err


def test_a_torn_last_line_is_evaluated_again_and_a_foreign_log_refused(searched, tmp_path):
    # issue 35: --resume on a log whose last line was half written exited 1
    spec, res, log = searched
    lines = log.read_bytes().splitlines(keepends=True)
    torn = tmp_path / "torn.jsonl"
    torn.write_bytes(b"".join(lines[:-1]) + lines[-1][: len(lines[-1]) // 2])
    again = search(spec, engine="serial", log=torn)
    assert again.best == res.best and len(again.designs) == len(res.designs)
    back = torn.read_bytes().splitlines(keepends=True)  # the torn line cut, then re-written
    assert len(back) == len(lines) and all(json.loads(b) for b in back)
    for text, match in (
        (b"\x89PNG\r\n\x1a\n", "not a magclamp design log"),
        (b'["_spec"]\n', "not a magclamp design log"),
        (lines[0] + b"garbage\n" + b"".join(lines[1:]), "line 2 is not an evaluation"),
    ):
        bad = tmp_path / "bad.jsonl"
        bad.write_bytes(text)
        with pytest.raises(InputError, match=match):
            search(spec, engine="serial", log=bad)
        assert bad.read_bytes() == text  # a refused log is left as it was


def test_a_log_answers_only_its_own_spec(folder, tmp_path):
    log = tmp_path / "log.jsonl"
    log.write_text('{"_spec": "another"}\n')
    with pytest.raises(InputError, match="another spec or program"):
        search(_spec(folder), engine="serial", log=log)


SPEC2 = """
[program]
path = "slot.nc"
feed = "3m/min"
tolerance = "1.6mm"
[panels]
min = "2.54mm"
max = "2.54mm"
[free]
diameter = ["8mm", "14mm"]
height = ["6mm", "14mm"]
friction_coefficient = 0.1
[search]
population = 4
generations = 1
seed = 3
"""


def test_the_best_is_as_light_as_every_feasible_point_of_a_grid(folder, searched, tmp_path,
                                                                capsys):  # fmt: skip
    # issue 34, done when: no point of a 4 x 4 grid over two continuous variables (the
    # others at the best's values) is feasible and lighter than the best; the best's clamp
    # file, run by follow at the certified panel, gives the design's worst error to 1e-9 m
    from magclamp.cli import main

    spec, res, _ = searched
    best = res.best
    assert best is not None and res.converged_reason
    prog = read_gcode(folder / "slot.nc")
    lighter = []
    for d in np.linspace(8e-3, 14e-3, 4):
        for h in np.linspace(6e-3, 14e-3, 4):
            x = {**{k: best[k] for k in spec.variables}, "diameter": d, "height": h}
            got = evaluate(x, spec, [2.54e-3], prog)
            if got["feasible"] and got["mass"] < best["mass"] * (1 - 1e-9):
                lighter.append((d, h, got["mass"]))
    assert lighter == [], (best["mass"], lighter)
    clamp_file = tmp_path / "best.toml"
    clamp_file.write_text(res.clamp().to_toml())
    for panel in spec.panel_grid(4):
        here = evaluate({k: best[k] for k in spec.variables}, spec, [panel], prog)
        assert main(["follow", str(folder / "slot.nc"), "--clamp", str(clamp_file), "--panel",
                     f"{panel * 1e3!r}mm", "--feed", "3m/min", "--accel", "2m/s^2",
                     "--source", "magnets", "--json", "--quiet"]) == 0  # fmt: skip
        d = json.loads(capsys.readouterr().out)
        assert abs(d["max_error"] - here["worst_error"]) <= 1e-9
