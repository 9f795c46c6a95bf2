"""``magclamp simulate --planar``: the slave in the plane, from options to a result."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..units import parse_quantity
from ._util import csv_bytes, table, to_json

MOTIONS = (
    "line:LENGTH@SPEED[,ANGLE], circle:RADIUS@FREQ, sine:AMP@FREQ[,ANGLE], rotation:ANGLE@FREQ"
)


def planar_args(s: argparse.ArgumentParser) -> None:
    """The options ``simulate --planar`` adds."""
    g = s.add_argument_group("planar model (--planar)")
    g.add_argument(
        "--planar",
        action="store_true",
        help=f"x, y and rotation: --master FILE (time, x, y[, theta]) or {MOTIONS}",
    )
    panel_args(g)
    geometry_args(g)


def panel_args(g: Any) -> None:
    """``--panel --pad --source --wrench --friction-coefficient``."""
    g.add_argument(
        "--panel",
        default=None,
        help="panel thickness: the clamp for it from the paper's tables or its magnets",
    )
    g.add_argument("--pad", default="2.5mm", help="with --panel: both slide pads together")
    g.add_argument(
        "--source",
        default="measured",
        choices=["measured", "magnets"],
        help="with --panel: the paper's tables (the magnets' curve scaled to them) or the "
        "magnet model",
    )
    g.add_argument(
        "--wrench",
        default="nonlinear",
        choices=["nonlinear", "linear"],
        help="with --panel: the magnets' forces at the actual offsets (pairs with --source "
        "magnets, their curve scaled with measured), or the linear law of the stiffness",
    )
    g.add_argument(
        "--friction-coefficient", default="0.17", help="with --panel: mu_k of pad on panel"
    )


def geometry_args(g: Any) -> None:
    """The planar slave's geometry: inertia, rotational stiffness, contact, gravity."""
    g.add_argument("--inertia", default=None, help="about the cutter axis (default m R^2 / 2)")
    g.add_argument("--rotational-stiffness", default=None, help="K_theta (N m/rad)")
    g.add_argument("--rotational-damping", default=None, help="default: the same damping ratio")
    g.add_argument("--contact", default="disc", choices=["disc", "annulus", "pads", "ellipsoid"])
    g.add_argument("--contact-radius", default="40mm", help="pad radius R (m)")
    g.add_argument("--inner-radius", default="0", help="annulus: inner radius (m)")
    g.add_argument("--pads", default=None, help="pad positions X,Y;X,Y;... (m, e.g. 0,40mm;...)")
    g.add_argument("--gravity", default=None, help="in-plane gravity GX,GY (m/s^2), e.g. 0,-9.81")


def _pair_list(text: str, kind: str, name: str) -> tuple[float, float]:
    parts = [p for p in text.split(",")]
    if len(parts) != 2:
        raise InputError(f"{name}: expected X,Y; got {text!r}.")
    return parse_quantity(parts[0], kind, name), parse_quantity(parts[1], kind, name)


def _contact(a: argparse.Namespace) -> dict[str, Any]:
    kw: dict[str, Any] = {"contact": a.contact}
    if a.contact == "annulus":
        kw["inner_radius"] = parse_quantity(a.inner_radius, "length", "--inner-radius")
    if a.pads is not None:
        if a.contact != "pads":
            raise InputError("--pads goes with --contact pads.")
        kw["pads"] = tuple(_pair_list(p, "length", "--pads") for p in a.pads.split(";") if p)
    elif a.contact == "pads":
        raise InputError("--contact pads needs --pads X,Y;X,Y;...")
    if a.gravity is not None:
        kw["gravity"] = _pair_list(a.gravity, "acceleration", "--gravity")
    return kw


def planar_params(a: argparse.Namespace, clamp: Any = None) -> tuple[Any, dict[str, str]]:
    """PlanarParameters and their sources.

    From --panel, from ``clamp`` (a 1-D clamp read from a file) plus the geometry, or from
    the stiffness given on the command line.
    """
    from ..parameters import ClampParameters
    from ..planar import PlanarParameters

    r = parse_quantity(a.contact_radius, "length", "--contact-radius")
    kw = _contact(a)
    mass = parse_quantity(a.mass or "0.67kg", "mass", "--mass")
    inertia = parse_quantity(a.inertia, "inertia", "--inertia") if a.inertia else None
    rot_c = (
        parse_quantity(a.rotational_damping, "rotational_damping", "--rotational-damping")
        if a.rotational_damping
        else None
    )
    if a.panel is not None:
        for opt in ("stiffness", "rotational_stiffness", "friction", "damping", "static_friction"):
            if getattr(a, opt, None) not in (None, "0"):
                flag = "--" + opt.replace("_", "-")
                raise InputError(f"--panel takes {flag} from the tables or magnets; drop {flag}.")
        return PlanarParameters.for_panel(
            parse_quantity(a.panel, "length", "--panel"),
            source=a.source,
            pad_thickness=parse_quantity(a.pad, "length", "--pad"),
            inertia=inertia,
            contact_radius=r,
            mass=mass,
            friction_coefficient=parse_quantity(
                a.friction_coefficient, "ratio", "--friction-coefficient"
            ),
            wrench=a.wrench,
            **kw,
        )
    if clamp is None:
        missing = [o for o in ("stiffness", "damping") if getattr(a, o) is None]
        if missing:
            raise InputError(
                "the planar model needs --panel, or "
                + ", ".join("--" + m.replace("_", "-") for m in missing)
                + "."
            )
        fs = (
            None
            if a.static_friction is None
            else parse_quantity(a.static_friction, "force", "--static-friction")
        )
        clamp = ClampParameters(
            mass=mass,
            stiffness=parse_quantity(a.stiffness, "stiffness", "--stiffness"),
            damping=parse_quantity(a.damping, "damping", "--damping"),
            friction_force=parse_quantity(a.friction, "force", "--friction"),
            static_friction_force=fs,
        )
    if a.rotational_stiffness is None:
        raise InputError("the planar model needs --rotational-stiffness (or --panel).")
    kt = parse_quantity(a.rotational_stiffness, "rotational_stiffness", "--rotational-stiffness")
    if inertia is None:
        inertia = 0.5 * clamp.mass * r * r
    p = PlanarParameters.from_clamp(
        clamp,
        inertia=inertia,
        rotational_stiffness=kt,
        contact_radius=r,
        rotational_damping=rot_c,
        **kw,
    )
    return p, {"parameters": "given on the command line or in the parameter file"}


#: The built-in masters of ``--master KIND:HEAD@SECOND[,ANGLE]``: each is the function of
#: that name in ``planar.motions``, with the quantity and name of HEAD and of SECOND, and
#: whether it takes a direction ANGLE.
_BUILT_IN = {
    "line": ("length", "length", "velocity", "speed", True),
    "circle": ("length", "radius", "frequency", "frequency", False),
    "sine": ("length", "amplitude", "frequency", "frequency", True),
    "rotation": ("angle", "angle", "frequency", "frequency", False),
}


def planar_master(a: argparse.Namespace) -> Any:
    """The master pose: a file with x, y[, theta], or a built-in motion."""
    from ..planar import motions

    spec = a.master
    kind, _, rest = spec.partition(":")
    if kind not in _BUILT_IN:
        return motions.read_planar_motion(
            Path(spec), fs=parse_quantity(a.fs, "frequency", "--fs", gt=0.0) if a.fs else None
        )
    if not a.duration or not a.fs:
        raise InputError(f"--master {kind}:... needs --duration and --fs.")
    dur = parse_quantity(a.duration, "time", "--duration")
    fs = parse_quantity(a.fs, "frequency", "--fs", gt=0.0)
    head, sep, tail = rest.partition("@")
    second, _, angle = tail.partition(",")
    if not sep or not head or not second:
        raise InputError(f"--master {spec!r}: expected one of {MOTIONS}.")
    head_kind, head_name, second_kind, second_name, directed = _BUILT_IN[kind]
    if angle and not directed:
        raise InputError(f"--master {kind}: takes no direction; got {spec!r}.")
    kw = {}
    if directed:
        kw["direction"] = parse_quantity(angle, "angle", "--master angle") if angle else 0.0
    return getattr(motions, kind)(
        parse_quantity(head, head_kind, f"--master {head_name}"),
        parse_quantity(second, second_kind, f"--master {second_name}"),
        dur,
        fs,
        **kw,
    )


def cmd_simulate_planar(a: argparse.Namespace) -> str:
    """Run ``magclamp simulate --planar``."""
    from ..atomic import write_atomic
    from ..planar import simulate_planar

    if a.model != "coulomb" or a.equivalent_amplitude or a.equivalent_frequency or a.channel:
        raise InputError("--planar takes no --model, --equivalent-* or --channel.")
    params, _ = planar_params(a)
    motion = planar_master(a)
    res = simulate_planar(params, motion.t, motion.pose)
    payloads: list[tuple[Path, bytes]] = []
    if a.out is not None:
        payloads.append(
            (Path(a.out), csv_bytes("time,x,y,theta,stuck", [res.t, res.pose, res.stuck]))
        )
    if a.plot is not None:
        from ..report.figures import planar_figure, png_bytes

        payloads.append((Path(a.plot), png_bytes(planar_figure(res, title=motion.description))))
    # the output names were checked before any work (cli.main: check_outputs)
    for path, data in payloads:
        write_atomic(path, data)
    summ = res.summary()
    summ["master"] = motion.description
    summ["parameters"] = params.as_dict()
    summ["out"] = a.out
    if a.json:
        return to_json(summ)
    mm = 1e3
    rows = [
        ("master", motion.description, ""),
        ("max error", summ["max_error"] * mm, "mm"),
        ("max rotation", math.degrees(summ["max_rotation"]), "deg"),
        ("residual offset", summ["residual_offset"] * mm, "mm"),
        ("stick fraction", summ["stick_fraction"], ""),
        ("lost coupling", summ["lost_coupling"], ""),
        ("static dead band mu_s N/K", params.static_dead_band * mm, "mm"),
        (
            "pull-out offset",
            None if params.pull_out_offset is None else params.pull_out_offset * mm,
            "mm",
        ),
        ("events", len(res.events), ""),
        ("converged", summ["converged"], ""),
    ]
    if not res.converged:
        rows.append(
            ("warning", "the run hit a step or event limit, or a friction solve failed", "")
        )
    return table(rows)
