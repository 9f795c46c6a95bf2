"""``magclamp follow PATH``: does the slave follow this program at this panel thickness."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..units import parse_quantity
from ._util import common, csv_bytes, read_params_json, table, to_json
from .planar import geometry_args, panel_args, planar_params


def clamp_params(a: argparse.Namespace) -> tuple[Any, dict[str, str]]:
    """The clamp of ``--panel`` or ``--params``, 1-D or planar by ``--model``, and its sources."""
    from ..magnets import gap_parameters
    from ..parameters import ClampParameters

    if (a.panel is None) == (a.params is None):
        raise InputError("give the panel (--panel 3mm) or a parameter file (--params FILE).")
    clamp = None
    if a.params is not None:
        p = read_params_json(a.params)
        clamp = ClampParameters(
            mass=p["mass"],
            stiffness=p["stiffness"],
            damping=p["damping"],
            friction_force=p.get("friction_force", 0.0),
            static_friction_force=p.get("static_friction_force"),
        )
    if a.model == "1d":
        if clamp is not None:
            return clamp, {"parameters": str(a.params)}
        gp = gap_parameters(
            parse_quantity(a.panel, "length", "--panel"),
            parse_quantity(a.pad, "length", "--pad"),
            source=a.source,
            friction_coefficient=parse_quantity(
                a.friction_coefficient, "ratio", "--friction-coefficient"
            ),
        )
        return gp.params, gp.sources
    if clamp is not None and a.rotational_stiffness is None:
        raise InputError("--params with the planar model needs --rotational-stiffness.")
    return planar_params(a, clamp)


#: ``magclamp.toolpath.gcode.DIALECTS`` by name (a test keeps them equal), so that the
#: command line starts without importing the toolpath stack
DIALECT_NAMES = ("linuxcnc", "grbl", "fanuc", "mach3", "uccnc", "marlin")


def read_program(a: argparse.Namespace) -> Any:
    """The program of ``a.path`` (G-code, CSV, DXF) with ``--feed``, ``--tool`` ..."""
    from ..toolpath.sources import read_path

    feed = parse_quantity(a.feed, "velocity", "--feed", gt=0.0) if a.feed else None
    return read_path(
        Path(a.path),
        feed=feed,
        tool=parse_quantity(a.tool, "length", "--tool") if a.tool else None,
        stepover=parse_quantity(a.stepover, "length", "--stepover") if a.stepover else None,
        strategy=a.strategy,
        dialect=a.dialect,
    )


def time_law(a: argparse.Namespace) -> dict[str, Any]:
    """The time-law keywords of ``follow`` and ``optimize`` from their options, SI."""
    return dict(
        acceleration=parse_quantity(a.accel, "acceleration", "--accel"),
        rapid=parse_quantity(a.rapid, "velocity", "--rapid") if a.rapid else None,
        corner=a.corner,
        junction_deviation=parse_quantity(a.junction_deviation, "length", "--junction-deviation"),
        blend_radius=parse_quantity(a.blend_radius, "length", "--blend-radius"),
        jerk=parse_quantity(a.jerk, "jerk", "--jerk") if a.jerk else None,
        fs=parse_quantity(a.fs, "frequency", "--fs", gt=0.0),
    )


def cmd_follow(a: argparse.Namespace) -> str:
    """Run ``magclamp follow``."""
    from ..atomic import write_atomic
    from ..toolpath import follow

    path = read_program(a)
    feed = parse_quantity(a.feed, "velocity", "--feed", gt=0.0) if a.feed else None
    params, sources = clamp_params(a)
    tol = parse_quantity(a.tolerance, "length", "--tolerance") if a.tolerance else None
    res = follow(
        path,
        params,
        feed=feed if not hasattr(path, "pose") else None,
        tolerance=tol,
        **time_law(a),
    )
    payloads: list[tuple[Path, bytes]] = []
    if a.out is not None:
        tr, sim = res.trajectory, res.simulation
        slave = res.slave_pose
        columns = [tr.t, tr.pose[:, :2], slave[:, :2], slave[:, 2], res.error, sim.stuck, tr.line]
        header = "time,master_x,master_y,x,y,theta,error,stuck,line"
        payloads.append((Path(a.out), csv_bytes(header, columns)))
    if a.plot is not None:
        from ..report.figures import follow_figure, png_bytes

        payloads.append((Path(a.plot), png_bytes(follow_figure(res, title=Path(a.path).name))))
    for o, data in payloads:
        write_atomic(o, data)
    d = res.summary()
    d["sources"] = sources
    if a.json:
        return to_json(d)
    mm = 1e3
    at = d["max_error_at"]
    rows = [
        ("verdict", d["verdict"], ""),
        ("why", d["verdict_reason"], ""),
        ("model", d["model"], ""),
        ("path length", d["path_length"] * mm, "mm"),
        ("travelled (corners rounded)", d["travelled_length"] * mm, "mm"),
        ("duration", d["duration"], "s"),
        ("max error", d["max_error"] * mm, "mm"),
        ("  at", f"t = {at['time']:.4g} s, line {at['line']}", ""),
        ("rms error", d["rms_error"] * mm, "mm"),
        ("residual offset at stops", d["residual_offset"] * mm, "mm"),
        ("max rotation", math.degrees(d["max_rotation"]), "deg"),
        ("stick fraction", d["stick_fraction"], ""),
        ("lost coupling", d["lost_coupling"], ""),
        ("static dead band mu_s N/K", d["static_dead_band"] * mm, "mm"),
    ]
    if tol is not None:
        mf = d["max_feed"]
        rows.append(("max feed", None if mf is None else mf * 60e3, "mm/min"))
        rows.append(("  how", d["max_feed_note"], ""))
    if not d["converged"]:
        rows.append(("warning", "the simulation hit a limit or a friction solve failed", ""))
    return table(rows)


def program_args(s: Any, *, feed_help: str) -> None:
    """The program, the clamp and the time law: the options ``follow`` and ``optimize`` share."""
    s.add_argument(
        "path", help="G-code (.nc .ngc .gcode .tap ...) or CSV (x,y[,feed] or time,x,y)"
    )
    s.add_argument("--params", default=None, help="JSON of `magclamp parameters --json`")
    s.add_argument("--tool", default=None, help="DXF outline: tool diameter, e.g. 10mm")
    s.add_argument("--stepover", default=None, help="DXF outline: stepover, e.g. 6mm")
    s.add_argument("--strategy", default="contour", choices=["contour", "zigzag"])
    s.add_argument("--model", default="planar", choices=["planar", "1d"])
    s.add_argument(
        "--dialect",
        default="linuxcnc",
        choices=list(DIALECT_NAMES),
        help="the control the G-code is for: G4 P is seconds (linuxcnc, grbl) or ms",
    )
    s.add_argument("--feed", default=None, help=feed_help)
    s.add_argument("--rapid", default=None, help="speed of G0 moves (default: the feed)")
    s.add_argument("--accel", default="2m/s^2", help="path acceleration limit")
    s.add_argument("--jerk", default=None, help="path jerk limit (S-curves), e.g. 50m/s^3")
    s.add_argument("--corner", default="junction", choices=["exact", "junction", "blend"])
    s.add_argument("--junction-deviation", default="0.01mm", help="grbl's junction deviation")
    s.add_argument("--blend-radius", default="1mm", help="corner radius of --corner blend")
    s.add_argument("--fs", default="10kHz", help="sample rate of the master")
    s.add_argument("--mass", default=None, help="slave mass (default 0.67 kg)")
    s.add_argument("--stiffness", default=None, help=argparse.SUPPRESS)
    s.add_argument("--damping", default=None, help=argparse.SUPPRESS)
    s.add_argument("--friction", default="0", help=argparse.SUPPRESS)
    s.add_argument("--static-friction", default=None, help=argparse.SUPPRESS)
    g = s.add_argument_group("the clamp")
    panel_args(g)
    geometry_args(g)


def register(sub: Any) -> None:
    """Add ``follow`` to the ``magclamp`` subparsers."""
    s = sub.add_parser(
        "follow", help="will the slave follow this program (G-code, polyline, trajectory)?"
    )
    program_args(s, feed_help="feed for every cutting move, e.g. 3000mm/min")
    s.add_argument("--tolerance", default=None, help="largest acceptable error: also max_feed")
    s.add_argument("--out", default=None, help="CSV: time, master and slave, error, stuck, line")
    s.add_argument("--plot", default=None, help="PNG: path, error along it, error against time")
    common(s)
    s.set_defaults(func=cmd_follow)
