"""The planar section of the demo: the paper's clamp on a circle and a square."""

from __future__ import annotations

import math

from ..magnets import MagnetLayout
from ..planar import PlanarParameters, PlanarResult, simulate_planar
from ..planar.motions import circle, polyline
from . import figures
from .html import Report

__all__ = ["add_planar"]

#: Feeds of the demo, m/s (1 and 6 m/min).
FEEDS = (1.0 / 60.0, 6.0 / 60.0)


def _runs(layout: MagnetLayout, gap: float, inertia: float) -> list[tuple[str, str, PlanarResult]]:
    clamps = {
        w: PlanarParameters.from_magnets(
            layout, gap, inertia=inertia, wrench=w, contact_radius=0.04
        )
        for w in ("linear", "nonlinear")
    }
    side, radius = 0.04, 0.02
    square = [(0, 0), (side, 0), (side, side), (0, side), (0, 0)]
    out = []
    for feed in FEEDS:
        paths = {
            "circle": circle(
                radius, feed / (2 * math.pi * radius), 2 * math.pi * radius / feed, 1e4
            ),
            "square": polyline(square, feed, 1e4, hold=0.3),
        }
        for name, motion in paths.items():
            for w, p in clamps.items():
                label = f"{name}, {feed * 60:g} m/min"
                out.append((label, w, simulate_planar(p, motion.t, motion.pose)))
    return out


def add_planar(rep: Report, layout: MagnetLayout, gap: float, *, inertia: float = 1.2e-3) -> None:
    """The planar slave of ``layout`` at ``gap``: table of runs and two figures."""
    runs = _runs(layout, gap, inertia)
    p = runs[0][2].params
    rep.heading("The slave in the plane: translation, rotation, true stick")
    rep.paragraph(
        "The paper's future work: the slave's complete in-plane motion (x, y and rotation "
        "about the cutter axis). The clamp is the magnet model calibrated to Table 2 at the "
        f"{gap * 1e3:.2f} mm gap, a 40 mm uniform pad (exact limit surface), inertia "
        f"{inertia:g} kg m^2 (assumed: the paper gives none). Its stiffness is the magnet "
        f"model's, {p.stiffness:.0f} N/m, below Table 1's (see the magnets section), so its "
        f"static dead band mu_s N/K is {p.static_dead_band * 1e3:.2f} mm. The master runs a 20 mm "
        "radius circle and a 40 mm square at constant feed, turning the square's corners at "
        "full speed (no time law). 'linear': the 3x3 stiffness at alignment; 'nonlinear': "
        "the 81 magnet pairs at their actual offsets, the friction following the attraction. "
        f"Pull-out offset {p.pull_out_offset * 1e3:.2f} mm, skip angle "  # type: ignore[operator]
        f"{math.degrees(p.skip_angle):.1f} deg, both from the magnets."  # type: ignore[arg-type]
    )
    rep.table(
        "Following the paths: largest distance from the master, largest rotation, the "
        "offset left at the end, time stuck.",
        ["path", "wrench", "max error (mm)", "max rotation (deg)", "residual (mm)",
         "stick fraction", "lost coupling"],
        [
            [lab, w, r.max_error * 1e3, math.degrees(r.max_rotation), r.residual_offset * 1e3,
             r.stick_fraction, "yes" if r.lost_coupling else "no"]
            for lab, w, r in runs
        ],
        left=2,
    )  # fmt: skip
    for lab, w, r in runs:
        if w == "nonlinear" and lab.endswith(f"{FEEDS[1] * 60:g} m/min"):
            rep.figure(
                figures.planar_figure(r, title=f"{lab}, nonlinear wrench"),
                f"The {lab} path: the slave lags within the dead band (dashed circle about "
                "the master's last pose), shifted sideways at the corners; error and "
                "rotation against time, stuck intervals shaded.",
            )
