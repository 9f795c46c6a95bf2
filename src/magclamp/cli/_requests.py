"""Options into typed requests: the time law, the program, the clamp, a planar master.

The one place where the command line's flags become the library's objects: a
:class:`~magclamp.toolpath.TimeLaw` (its flags come from its own fields), a program read
through the format registry, the clamp (a panel, a parameter file, or numbers given), the
planar master. Command modules import this module and the library, never each other.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..units import parse_quantity
from ._util import params_from

__all__ = [
    "DIALECT_NAMES",
    "clamp",
    "clamp_args",
    "planar_args",
    "planar_master",
    "program",
    "program_args",
    "time_law",
    "time_law_args",
]

#: ``magclamp.toolpath.gcode.DIALECTS`` by name (a test keeps them equal), so that the
#: command line starts without importing the toolpath stack
DIALECT_NAMES = ("linuxcnc", "grbl", "fanuc", "mach3", "uccnc", "marlin")
MOTIONS = (
    "line:LENGTH@SPEED[,ANGLE], circle:RADIUS@FREQ, sine:AMP@FREQ[,ANGLE], rotation:ANGLE@FREQ"
)


# -- the time law ----------------------------------------------------------------------


def time_law_args(g: Any) -> None:
    """One option per field of :class:`~magclamp.toolpath.TimeLaw`, from its own metadata."""
    from ..toolpath.law import TimeLaw

    for name, opt in TimeLaw.options().items():
        kw: dict[str, Any] = {
            "dest": f"law_{name}",
            "default": opt.shown,
            "help": opt.help,
            "metavar": opt.flag.lstrip("-").upper().replace("-", "_"),
        }
        if opt.choices:
            kw["choices"] = list(opt.choices)
            del kw["metavar"]  # argparse shows the choices
        g.add_argument(opt.flag, **kw)


def time_law(a: argparse.Namespace) -> Any:
    """The :class:`~magclamp.toolpath.TimeLaw` of the options :func:`time_law_args` added."""
    from ..toolpath.law import TimeLaw

    values: dict[str, Any] = {}
    for name, opt in TimeLaw.options().items():
        text = getattr(a, f"law_{name}")
        if text is None:
            continue
        if opt.quantity is None:
            values[name] = text
        else:
            values[name] = parse_quantity(text, opt.quantity, opt.flag)
    return TimeLaw(**values)


def warnings_of(sources: dict[str, str]) -> list[str]:
    """What is doubtful about the clamp (an extrapolated gap), each printed on stderr once.

    The list goes into the command's JSON as ``warnings``.
    """
    found = [v for k, v in sources.items() if k == "warning"]
    for w in found:
        print(f"warning: {w}", file=sys.stderr)
    return found


#: A run's sample rate must be at least this many times the clamp's natural frequency
#: (the stepper resolves the slip's oscillation; below it the verdict changes with fs).
MIN_SAMPLES_PER_PERIOD = 20.0


def tolerance(a: argparse.Namespace, params: Any) -> float | None:
    """``--tolerance`` in m, refused where it cannot mean what was typed.

    A tolerance beyond the clamp's pull-out offset is no tolerance (past it the slave is
    no longer held): "--tolerance 1" is 1 m, and the refusal says so, with the unit a
    machinist probably meant.
    """
    if not getattr(a, "tolerance", None):
        return None
    tol = parse_quantity(a.tolerance, "length", "--tolerance", gt=0.0)
    pull = getattr(params, "pull_out_offset", None)
    if pull is not None and tol > pull:
        bare = a.tolerance.strip().replace(".", "", 1).isdigit()
        hint = f"; did you mean {a.tolerance.strip()}mm?" if bare else "."
        raise InputError(
            f"--tolerance {a.tolerance}: {tol:g} m is more than this clamp's "
            f"{pull * 1e3:.3g} mm pull-out offset, past which the slave is not held{hint}"
        )
    return tol


def plausible_law(law: Any, params: Any) -> None:
    """Refuse a sample rate too low for the clamp (below 20x its natural frequency)."""
    import math

    k, m = getattr(params, "stiffness", None), getattr(params, "mass", None)
    if not k or not m:
        return
    k = float(k[0, 0]) if hasattr(k, "shape") and getattr(k, "ndim", 0) == 2 else float(k)
    fn = math.sqrt(k / m) / (2 * math.pi)
    if law.fs < MIN_SAMPLES_PER_PERIOD * fn:
        raise InputError(
            f"--fs {law.fs:g} Hz is below {MIN_SAMPLES_PER_PERIOD:g}x this clamp's natural "
            f"frequency ({fn:.3g} Hz): the slip's oscillation would not be resolved; give "
            f"at least {MIN_SAMPLES_PER_PERIOD * fn:.0f}Hz (default 10kHz)."
        )


# -- the program -----------------------------------------------------------------------


def program_args(s: Any, *, feed_help: str, many: bool = False) -> None:
    """The program, the clamp and the time law: the options ``follow`` and ``optimize`` share.

    ``many``: one program or more (``optimize``'s library).
    """
    from ..toolpath.formats import FORMATS

    kinds = "; ".join(f"{f.description} ({' '.join(x for x in f.suffixes if x)})"
                      for f in FORMATS.values())  # fmt: skip
    s.add_argument("path", nargs="+" if many else None, help=kinds.replace("%", "%%"))
    s.add_argument(
        "--params",
        default=None,
        help="a clamp file: the JSON of `magclamp parameters` (names its panel), `identify` "
        "(give --panel) or `simulate --planar`",
    )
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
    s.add_argument(
        "--tolerance-on",
        default="cutting",
        choices=["cutting", "all"],
        help="where the tolerance applies: the feed moves in the plane (rapids may lag more, "
        "but not lose coupling) or every sample",
    )
    time_law_args(s.add_argument_group("the time law (the machine)"))
    s.add_argument("--mass", default=None, help="slave mass (default 0.67 kg)")
    s.add_argument("--stiffness", default=None, help=argparse.SUPPRESS)
    s.add_argument("--damping", default=None, help=argparse.SUPPRESS)
    s.add_argument("--friction", default="0", help=argparse.SUPPRESS)
    s.add_argument("--static-friction", default=None, help=argparse.SUPPRESS)
    clamp_args(s.add_argument_group("the clamp"))


def feed_of(a: argparse.Namespace) -> float | None:
    """``--feed`` in m/s, or None."""
    return parse_quantity(a.feed, "velocity", "--feed", gt=0.0) if a.feed else None


def program(a: argparse.Namespace) -> Any:
    """The program of ``a.path`` through the format registry, with ``--feed``, ``--tool`` ..."""
    from ..toolpath.formats import read_program

    return read_program(
        Path(a.path),
        feed=feed_of(a),
        tool=parse_quantity(a.tool, "length", "--tool") if a.tool else None,
        stepover=parse_quantity(a.stepover, "length", "--stepover") if a.stepover else None,
        strategy=a.strategy,
        dialect=a.dialect,
    )


# -- the clamp -------------------------------------------------------------------------


def clamp_args(g: Any) -> None:
    """The clamp for a panel and the planar slave's geometry."""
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
        default=None,
        choices=["nonlinear", "linear", "layout"],
        help="with --panel: the magnets' forces at the actual offsets (their pairs with "
        "--source magnets; with measured their curve scaled to the tables, central), the "
        "linear law of the stiffness, or (layout, measured) the magnets' whole field "
        "scaled, its wells in their own directions, ~25x slower (default nonlinear; a "
        "--clamp file's own)",
    )
    g.add_argument(
        "--orientation",
        default="above",
        choices=["above", "below", "vertical"],
        help="the slave on top of a horizontal panel (its weight on the pad), underneath it "
        "(the attraction carries it too: it may fall), or on a vertical panel (the weight "
        "in the plane)",
    )
    g.add_argument(
        "--clamp",
        default=None,
        help="a clamp file (design --clamp-out's TOML: magnets, pad, friction, mass); with "
        "--panel, the slave the design judged",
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


def planar_args(s: argparse.ArgumentParser) -> None:
    """The options ``simulate --planar`` adds."""
    g = s.add_argument_group("planar model (--planar)")
    g.add_argument(
        "--planar",
        action="store_true",
        help=f"x, y and rotation: --master FILE (time, x, y[, theta]) or {MOTIONS}",
    )
    clamp_args(g)


def clamp(a: argparse.Namespace) -> tuple[Any, dict[str, str]]:
    """The clamp of ``--panel`` or ``--params``, 1-D or planar by ``--model``, and its sources."""
    from ..magnets import gap_parameters
    from ..parameters import ClampParameters

    if getattr(a, "clamp", None) is not None:
        return _clamp_file(a)
    if a.panel is None and a.params is None:
        raise InputError("give the panel (--panel 3mm) or a parameter file (--params FILE).")
    if a.model == "1d":
        if a.params is not None:
            return ClampParameters.from_json(a.params), {"parameters": str(a.params)}
        gp = gap_parameters(
            parse_quantity(a.panel, "length", "--panel"),
            parse_quantity(a.pad, "length", "--pad"),
            source=a.source,
            friction_coefficient=parse_quantity(
                a.friction_coefficient, "ratio", "--friction-coefficient"
            ),
        )
        return gp.params, gp.sources
    if a.params is not None and a.rotational_stiffness is None:
        from ..planar.build import from_file

        panel = parse_quantity(a.panel, "length", "--panel") if a.panel is not None else None
        return from_file(a.params, panel=panel, **_geometry(a, panel_words=True))
    given = ClampParameters.from_json(a.params) if a.params is not None else None
    return planar_params(a, given)


def _clamp_file(a: argparse.Namespace) -> tuple[Any, dict[str, str]]:
    """The planar slave of a clamp file at ``--panel`` (the design's build)."""
    from ..clampfile import read_clamp_file

    if a.params is not None:
        raise InputError("give a clamp file (--clamp) or a parameter file (--params), not both.")
    if a.model == "1d":
        raise InputError("a clamp file is a planar slave's: drop --model 1d.")
    if a.panel is None:
        raise InputError("--clamp needs the panel it is on: --panel 3mm.")
    if a.source == "measured" and getattr(a, "source_given", False):
        raise InputError("a clamp file's clamp is the magnet model's (--source magnets).")
    design = read_clamp_file(a.clamp)
    kw = _contact(a)
    kw.pop("contact", None)
    p = design.planar(parse_quantity(a.panel, "length", "--panel"), wrench=a.wrench,
                      orientation=getattr(a, "orientation", "above"), **kw)  # fmt: skip
    return p, {"clamp": f"the clamp file {a.clamp} ({design.grade}, {design.per_set} per set, "
               f"{design.diameter * 1e3:.4g} x {design.height * 1e3:.4g} mm; "
               f"{p.wrench} wrench)"}  # fmt: skip


def _pair(text: str, kind: str, name: str) -> tuple[float, float]:
    parts = text.split(",")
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
        kw["pads"] = tuple(_pair(p, "length", "--pads") for p in a.pads.split(";") if p)
    elif a.contact == "pads":
        raise InputError("--contact pads needs --pads X,Y;X,Y;...")
    if a.gravity is not None:
        kw["gravity"] = _pair(a.gravity, "acceleration", "--gravity")
    return kw


def _geometry(a: argparse.Namespace, *, panel_words: bool) -> dict[str, Any]:
    """The geometry options as ``for_panel`` keywords (and the panel's own words)."""
    kw = _contact(a)
    kw["contact_radius"] = parse_quantity(a.contact_radius, "length", "--contact-radius")
    if a.inertia:
        kw["inertia"] = parse_quantity(a.inertia, "inertia", "--inertia")
    if panel_words:
        kw["wrench"] = a.wrench or "nonlinear"
    kw["orientation"] = getattr(a, "orientation", "above")
    return kw


def planar_params(a: argparse.Namespace, given: Any = None) -> tuple[Any, dict[str, str]]:
    """PlanarParameters and their sources.

    From --panel, from ``given`` (a 1-D clamp read from a file) plus the geometry, or from
    the stiffness given on the command line.
    """
    from ..planar import PlanarParameters

    kw = _geometry(a, panel_words=False)
    r = kw.pop("contact_radius")
    inertia = kw.pop("inertia", None)
    mass = parse_quantity(a.mass or "0.67kg", "mass", "--mass")
    rot_c = (
        parse_quantity(a.rotational_damping, "rotational_damping", "--rotational-damping")
        if a.rotational_damping
        else None
    )
    if a.panel is not None and given is None:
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
            wrench=a.wrench or "nonlinear",
            **kw,
        )
    if given is None:
        missing = [o for o in ("stiffness", "damping") if getattr(a, o) is None]
        if missing:
            raise InputError(
                "the planar model needs --panel, or "
                + ", ".join("--" + m.replace("_", "-") for m in missing)
                + "."
            )
        a_mass = argparse.Namespace(**{**vars(a), "mass": a.mass or "0.67kg"})
        given = params_from(a_mass)
    if a.rotational_stiffness is None:
        raise InputError("the planar model needs --rotational-stiffness (or --panel).")
    kt = parse_quantity(a.rotational_stiffness, "rotational_stiffness", "--rotational-stiffness")
    if kw.pop("orientation", "above") != "above":
        raise InputError("--orientation needs the magnets' attraction: give --panel (or "
                         "--clamp with --panel).")  # fmt: skip
    p = PlanarParameters.from_clamp(
        given,
        inertia=0.5 * given.mass * r * r if inertia is None else inertia,
        rotational_stiffness=kt,
        contact_radius=r,
        rotational_damping=rot_c,
        **kw,
    )
    return p, {"parameters": "given on the command line or in the parameter file"}


# -- the planar master -----------------------------------------------------------------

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


# -- the uncertain clamp ---------------------------------------------------------------


class ClampOfArgs:
    """The clamp a command's options describe, with some of them given per sample.

    ``ClampOfArgs(a, uncertainty)(values)`` is :func:`clamp` of ``a`` with each uncertain
    option set to its sampled value (SI), and an identification's stiffness, damping and
    friction force written into the parameter file ``follow --params`` reads: one path to
    the clamp for the point verdict and for every sample. Picklable (the workers build
    their own clamps).
    """

    def __init__(self, a: argparse.Namespace, uncertainty: Any) -> None:
        import copy

        self.args = copy.copy(a)
        self.identification = uncertainty.identification
        if self.identification is not None:
            self.args.params = "(the identification, sampled)"

    def __call__(self, values: dict[str, float]) -> Any:
        import copy

        from ..uncertainty.clamps import sampled_file
        from ..uncertainty.spec import IDENTIFIED

        a = copy.copy(self.args)
        for name, v in values.items():
            if name not in IDENTIFIED:
                setattr(a, name, repr(float(v)))
        if self.identification is None:
            return clamp(a)[0]
        with sampled_file(self.identification, values) as p:
            a.params = str(p)
            return clamp(a)[0]


def centre_of(uncertainty: Any) -> dict[str, float]:
    """The uncertain inputs at their centres (an identification's at its mean), SI."""
    base = {d.name: d.centre for d in uncertainty.inputs}
    if uncertainty.identification is not None:
        base.update(zip(("stiffness", "damping", "friction_force"), uncertainty.mean, strict=True))
    return base


#: The clamp's parameters compared by :func:`centre_warning`, with their units.
_COMPARED = (("mass", "kg"), ("stiffness", "N/m"), ("damping", "N s/m"),
             ("friction_force", "N"))  # fmt: skip


def centre_warning(point: Any, centre: Any, uncertainty: Any) -> str | None:
    """What differs between the point verdict's clamp and the uncertainty's ``centre``.

    The point verdict is of the clamp the options give (``--params``, ``--panel``), the
    probability of clamps drawn around the uncertainty's centre (the clamp
    :func:`check_influence` returns): a hand test's friction that replaced an
    identification's, say, moves the second and not the first. None when the two agree
    to 1e-6.
    """
    diffs = []
    for name, unit in _COMPARED:
        p, c = getattr(point, name, None), getattr(centre, name, None)
        if p is None or c is None or math.isclose(p, c, rel_tol=1e-6, abs_tol=1e-12):
            continue
        diffs.append(f"{name.replace('_', ' ')} {p:.5g} {unit} against {c:.5g} {unit}")
    if not diffs:
        return None
    return (
        f"the point verdict's clamp is not the centre of {uncertainty.source} ("
        + "; ".join(diffs)
        + "): the verdict and the probability are of different clamps"
    )


def point_of(
    a: argparse.Namespace, uncertainty: Any, params: Any, sources: dict[str, str]
) -> tuple[Any, dict[str, str]]:
    """The point verdict's clamp: ``--params``'s, or the uncertainty's centre for it.

    When ``--params`` is the identification the uncertainty starts from and a hand test's
    fit replaced some of its estimates (``--uncertainty ident.json --uncertainty
    hand.json``), the point clamp takes the fit's values too: one clamp, its stiffness
    and damping from the impact and its friction from the hand test (the paper's
    procedure). Otherwise ``params`` as it is.
    """
    import json

    from ..uncertainty.spec import IDENTIFIED

    ident = uncertainty.identification
    if ident is None or uncertainty.mean is None or getattr(a, "params", None) is None:
        return params, sources
    try:
        same = json.loads(Path(a.params).read_text(encoding="utf-8")) == ident
    except (OSError, ValueError):
        return params, sources
    moved = [k for k, v in zip(IDENTIFIED, uncertainty.mean, strict=True)
             if not math.isclose(float(ident[k]), float(v), rel_tol=1e-12)]  # fmt: skip
    if not same or not moved:
        return params, sources
    point = ClampOfArgs(a, uncertainty)(centre_of(uncertainty))
    said = ", ".join(k.replace("_", " ") for k in moved)
    return point, {**sources, "parameters": f"{a.params} ({said} of {uncertainty.source})"}


def check_influence(make: ClampOfArgs, uncertainty: Any) -> Any:
    """Refuse an uncertain option this clamp does not read (it would change nothing).

    Returns the clamp at the uncertainty's centre (built once, for the comparisons).
    """
    base = centre_of(uncertainty)
    centre = make(base)
    ref = repr(centre)
    for d in uncertainty.inputs:
        moved = repr(make({**base, d.name: d.centre + d.spread}))
        if moved == ref:
            flag = "--" + d.name.replace("_", "-")
            raise InputError(
                f"{uncertainty.source}: [{d.name}] changes nothing in this clamp ({flag} is "
                "not read with the options given); drop it or give the clamp by --panel."
            )
    return centre
