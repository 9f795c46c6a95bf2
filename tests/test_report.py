"""The demo report: self-contained HTML with its figures."""

from __future__ import annotations

import html as html_lib
import re

from magclamp.cli import main


def test_demo_writes_a_self_contained_report(demo_folder):
    out, status = demo_folder
    assert status == 0
    html = (out / "report.html").read_text()
    text = html_lib.unescape(html)
    imgs = re.findall(r'<img alt="[^"]*" src="data:image/png;base64,([A-Za-z0-9+/=]+)"', html)
    assert len(imgs) >= 5
    # nothing is fetched from anywhere: no external URLs in src/href attributes
    assert not re.search(r'(src|href)="(https?:)?//', html)
    assert "cannot both describe" in text  # the magnet calibration's statement
    for heading in (
        "The paper's tables",
        "Transfer functions",
        "Stiffness versus gap",
        "Steady state",
        "The slave in the plane",
        "Following toolpaths",
        "Envelope",
        "Identification from impact-hammer recordings",
        "Validation against master/slave recordings",
        "Errata",
    ):
        assert heading in text
    assert "VIRTUAL EXPERIMENTS" in text
    assert "Figure 8." in text
    assert sorted(p.name for p in out.iterdir()) == ["recordings", "report.html"]
    # 5 string-rig impacts, 1 with the plate in place, 2 hand-driven recordings
    assert len(list((out / "recordings").iterdir())) == 8
    assert "impact_plate_5.04mm.tdms" in text


def test_report_follows_the_programs_in_a_folder(tmp_path, capsys):
    folder = tmp_path / "in"
    folder.mkdir()
    (folder / "pocket_5.04mm.nc").write_text("G21 G90\nG1 X30 F3000\nY20\nX0\nY0\nG4 P0.2\n")
    (folder / "broken.nc").write_text("G21\nG1 X10 F600\nG2 X20 Y1 I5 J0\n")
    out = tmp_path / "r.html"
    assert main(["report", str(folder), "--out", str(out), "--quiet"]) == 0
    text = html_lib.unescape(out.read_text())
    assert "Following toolpaths" in text and "pocket_5.04mm.nc" in text
    assert "broken.nc:3: the arc does not close" in text  # named, not fatal
