"""The ``magclamp`` command line: parses, calls the library, formats. No physics here.

Exit status: 0 success, 2 bad input or usage (one line ``error: ...`` on stderr),
1 internal error. Nothing is printed on stdout when a command fails.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from .errors import InputError, MagclampError
from .units import parse_quantity

EXIT_OK, EXIT_INTERNAL, EXIT_USAGE = 0, 1, 2
METHOD_CHOICES = ("auto", "all", "nls", "logdec", "hilbert", "paper", "frf", "decay-fit")


class UsageError(Exception):
    """Bad command line (argparse's complaint, made one line)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{self.prog}: {message}")


def _q(kind: str, name: str) -> Callable[[str], float]:
    def conv(text: str) -> float:
        return parse_quantity(text, kind, name)

    conv.__name__ = kind
    return conv


def _params_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mass", required=True, help="slave mass (kg, or e.g. 670g)")
    p.add_argument("--stiffness", required=True, help="lateral magnetic stiffness (N/m)")
    p.add_argument("--damping", required=True, help="viscous damping (N s/m)")
    p.add_argument("--friction", default="0", help="kinetic friction force F_k (N)")
    p.add_argument("--static-friction", default=None, help="static friction F_s >= F_k (N)")


def _params(a: argparse.Namespace) -> Any:
    from .parameters import ClampParameters

    fs = None if a.static_friction is None else parse_quantity(
        a.static_friction, "force", "--static-friction")
    return ClampParameters(
        mass=parse_quantity(a.mass, "mass", "--mass"),
        stiffness=parse_quantity(a.stiffness, "stiffness", "--stiffness"),
        damping=parse_quantity(a.damping, "damping", "--damping"),
        friction_force=parse_quantity(a.friction, "force", "--friction"),
        static_friction_force=fs,
    )


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--debug", action="store_true", help="show tracebacks")


def _fmt(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return "inf" if math.isinf(v) else f"{v:.6g}"
    return str(v)


def _table(rows: Sequence[tuple[str, Any, str]]) -> str:
    w = max(len(r[0]) for r in rows)
    return "\n".join(f"{k:<{w}}  {_fmt(v)} {u}".rstrip() for k, v, u in rows)


def _grid_table(title: str, head: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    cells = [list(head)] + [[_fmt(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(head))]
    lines = [title] + ["  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True))
                       for r in cells]
    return "\n".join(lines)


# --- commands ---------------------------------------------------------------------------


def cmd_steady_state(a: argparse.Namespace) -> str:
    """Run ``magclamp steady-state``."""
    from .steady import steady_state

    params = _params(a)
    st = steady_state(params, parse_quantity(a.amplitude, "length", "--amplitude"),
                      parse_quantity(a.frequency, "frequency", "--frequency"))
    d = st.as_dict()
    if a.json:
        return json.dumps(d)
    mm = 1e3
    def amp(v: float | None) -> float | None:
        return None if v is None else v * mm
    return _table([
        ("regime", d["regime"], ""),
        ("master amplitude", d["master_amplitude"] * mm, "mm"),
        ("frequency", d["frequency"], "Hz"),
        ("frequency ratio r", d["frequency_ratio"], ""),
        ("slave amplitude, exact (no stops)", amp(d["amplitude_exact"]), "mm"),
        ("slave amplitude, simulated (exact)", amp(d["amplitude_simulated"]), "mm"),
        ("slave amplitude, equivalent damping", amp(d["amplitude_equivalent"]), "mm"),
        ("slave amplitude, paper's Eq. (6)", amp(d["amplitude_paper_formula"]), "mm"),
        ("stops per cycle", d["stops_per_cycle"], ""),
        ("stick fraction", d["stick_fraction"], ""),
        ("max lag |r1 - r2|", amp(d["max_lag"]), "mm"),
        ("omega_n", d["omega_n"], "rad/s"),
        ("zeta", d["zeta"], ""),
        ("breakaway amplitude", d["breakaway_amplitude"] * mm, "mm"),
        ("dead band F_k/K", d["dead_band"] * mm, "mm"),
    ])


def _master(a: argparse.Namespace) -> Any:
    from . import motions
    from .recordings import read_motion_channel

    spec = a.master
    kind, _, rest = spec.partition(":")
    dur = parse_quantity(a.duration, "time", "--duration") if a.duration else None
    fs = parse_quantity(a.fs, "frequency", "--fs") if a.fs else None
    if kind in ("sine", "chirp", "ramp", "hand"):
        if dur is None or fs is None:
            raise InputError(f"--master {kind}:... needs --duration and --fs.")
        try:
            if kind == "sine":
                amp, freq = rest.split("@")
                return motions.sine(parse_quantity(amp, "length", "--master amplitude"),
                                    parse_quantity(freq, "frequency", "--master frequency"),
                                    dur, fs)
            if kind == "chirp":
                amp, band = rest.split("@")
                f0, f1 = band.split("-")
                return motions.chirp(parse_quantity(amp, "length", "--master amplitude"),
                                     parse_quantity(f0, "frequency", "--master f0"),
                                     parse_quantity(f1, "frequency", "--master f1"), dur, fs)
            if kind == "ramp":
                return motions.ramp(parse_quantity(rest, "velocity", "--master rate"), dur, fs)
            amp, _, tail = rest.partition("@")
            bw, _, seed = tail.partition(",")
            return motions.hand_motion(parse_quantity(amp, "length", "--master amplitude"),
                                       parse_quantity(bw or "3Hz", "frequency", "--master bw"),
                                       dur, fs, seed=int(seed) if seed else 0)
        except ValueError as exc:
            if isinstance(exc, InputError):
                raise
            raise InputError(
                f"--master {spec!r}: expected sine:AMP@FREQ, chirp:AMP@F0-F1, ramp:RATE or "
                "hand:AMP@BANDWIDTH[,SEED]."
            ) from None
    return read_motion_channel(Path(spec), a.channel, fs=fs)


def cmd_simulate(a: argparse.Namespace) -> str:
    """Run ``magclamp simulate``."""
    from .io import write_atomic
    from .simulate import simulate

    params = _params(a)
    mm = _master(a)
    eq: dict[str, float] = {}
    if a.equivalent_amplitude is not None:
        eq["amplitude"] = parse_quantity(a.equivalent_amplitude, "length",
                                         "--equivalent-amplitude")
    if a.equivalent_frequency is not None:
        eq["frequency"] = parse_quantity(a.equivalent_frequency, "frequency",
                                         "--equivalent-frequency")
    if eq and a.model != "equivalent":
        raise InputError("--equivalent-amplitude/--equivalent-frequency go with "
                         "--model equivalent.")
    res = simulate(params, mm.t, mm.r1, a.model, amplitude=eq.get("amplitude"),
                   frequency=eq.get("frequency"))
    if a.out:
        import io as _io

        import numpy as np

        buf = _io.StringIO()
        np.savetxt(buf, np.column_stack([res.t, res.r1, res.r2, res.v2, res.stuck]),
                   delimiter=",", header="time,r1,r2,v2,stuck", comments="", fmt="%.10g")
        write_atomic(Path(a.out), buf.getvalue().encode())
    if a.plot:
        from .report.figures import save_figure, simulation_figure

        save_figure(simulation_figure(res, title=mm.description), Path(a.plot))
    summ = res.summary()
    if mm.frequency:
        summ["stops_per_cycle"] = res.stops_per_cycle(mm.frequency)
    summ["master"] = mm.description
    summ["parameters"] = params.as_dict()
    summ["out"] = a.out
    if a.json:
        return json.dumps(summ)
    rows = [(k, v, "") for k, v in summ.items() if not isinstance(v, dict)]
    return _table(rows)


def cmd_paper(a: argparse.Namespace) -> str:
    """Run ``magclamp paper``."""
    from .paper import summary

    s = summary()
    if a.json:
        return json.dumps(s)
    t1 = _grid_table(
        "Table 1: impact-hammer identification (printed, and recomputed from omega_n, zeta)",
        ["gap mm", "omega_n rad/s", "K N/m", "zeta", "C N s/m", "m omega_n^2", "2 sqrt(Km) zeta"],
        [[r["gap"] * 1e3, r["omega_n"], r["stiffness"], r["zeta"], r["damping"],
          r["stiffness_recomputed"], r["damping_recomputed"]] for r in s["table1"]])
    e8 = s["eq8"]
    eq8 = (f"Eq. (8): K = {e8['force']} N / {e8['displacement'] * 1e3} mm = "
           f"{e8['stiffness']:.0f} N/m, omega_n = {e8['omega_n']:.2f} rad/s")
    t2 = _grid_table(
        "Table 2: friction at different plate thickness (F_k = 0.17 F_z)",
        ["plate mm", "gap mm", "F_z N", "F_k N", "0.17 F_z", "K used N/m", "breakaway mm"],
        [[r["plate_thickness"] * 1e3, r["gap"] * 1e3, r["axial_force"], r["friction_force"],
          r["friction_recomputed"], r["stiffness"], r["breakaway_amplitude"] * 1e3]
         for r in s["table2"]])
    e14 = s["eq14"]
    eq14 = (f"Eq. (14): G(s) = (C_eq s + {e14['stiffness']:g}) / "
            f"({e14['mass']} s^2 + C_eq s + {e14['stiffness']:g})")
    errs = "Errata:\n" + "\n".join(f"- {e['where']}: {e['what']}" for e in s["errata"])
    return "\n\n".join([s["source"], t1, eq8, t2, eq14, errs])


def _list(text: str, kind: str, name: str) -> list[float]:
    items = [x for x in text.split(",") if x.strip()]
    if not items:
        raise InputError(f"{name} needs at least one value.")
    return [parse_quantity(x, kind, name) for x in items]


def cmd_magnets(a: argparse.Namespace) -> str:
    """Run ``magclamp magnets``."""
    from .magnets import GRADES, MagnetLayout, magnet_forces

    d = parse_quantity(a.diameter, "length", "--diameter")
    h = parse_quantity(a.height, "length", "--height")
    if a.grade is not None:
        if a.polarization is not None:
            raise InputError("give --grade or --polarization, not both.")
        if a.grade.upper() not in GRADES:
            raise InputError(f"--grade: unknown grade {a.grade!r}; known: {', '.join(GRADES)}.")
        j = GRADES[a.grade.upper()]
    else:
        j = parse_quantity(a.polarization or "1.3T", "flux_density", "--polarization")
    recess = parse_quantity(a.recess, "length", "--recess")
    if a.layout == "pair":
        layout = MagnetLayout.pair(d, h, j, recess=recess)
    else:
        layout = MagnetLayout.clamp(d, h, j, set_radius=parse_quantity(
            a.set_radius, "length", "--set-radius"), recess=recess)
    gaps = _list(a.gaps, "length", "--gaps")
    offset = parse_quantity(a.offset, "length", "--offset") if a.offset else 0.0
    res = magnet_forces(layout, gaps, offset)
    if a.plot:
        from .report.figures import magnets_figure, save_figure

        save_figure(magnets_figure(res), Path(a.plot))
    if a.json:
        return json.dumps(res.as_dict())
    head = ["gap mm", "F_z N", "K_r N/m"]
    cols = [list(res.gaps * 1e3), list(res.axial_force), list(res.lateral_stiffness)]
    if offset:
        head.append("F_r N")
        cols.append(list(res.restoring_force))
    if layout.name != "pair":
        head.append("K_theta N m/rad")
        cols.append(list(res.rotational_stiffness))
    title = (f"{layout.name}: {len(layout.master)} + {len(layout.slave)} magnets, "
             f"{d * 1e3:g} x {h * 1e3:g} mm, J = {j:g} T")
    return _grid_table(title, head, list(zip(*cols, strict=True)))


def _sensitivities(a: argparse.Namespace) -> tuple[float | None, float | None]:
    from .recordings import parse_sensitivity

    s = None if a.sensitivity is None else parse_sensitivity(a.sensitivity, "acceleration")
    h = None if a.hammer_sensitivity is None else parse_sensitivity(
        a.hammer_sensitivity, "force", "--hammer-sensitivity")
    return s, h


def _progress(items: list[Path], quiet: bool):  # type: ignore[no-untyped-def]
    show = not quiet and sys.stderr.isatty()
    for i, item in enumerate(items, 1):
        if show:
            bar = "#" * (30 * i // len(items))
            print(f"\r[{bar:<30}] {i}/{len(items)} {item.name[:30]:<30}", end="",
                  file=sys.stderr, flush=True)
        yield item
    if show:
        print(file=sys.stderr)


def cmd_identify(a: argparse.Namespace) -> str:
    """Run ``magclamp identify``."""
    from .identify import identify
    from .recordings import read_recording

    mass = parse_quantity(a.mass, "mass", "--mass")
    sens, hsens = _sensitivities(a)
    fs = parse_quantity(a.fs, "frequency", "--fs") if a.fs else None
    path = Path(a.file)
    if path.is_dir():
        files = sorted(p for p in path.iterdir()
                       if p.suffix.lower() in (".csv", ".tdms", ".uff", ".unv", ".mat"))
        if not files:
            raise InputError(f"{path}: no recordings (.csv, .tdms, .uff, .unv, .mat) in folder.")
        rows, out = [], []
        for f in _progress(files, a.quiet):
            try:
                r = identify(read_recording(f, fs=fs), mass, channel=a.channel, hammer=a.hammer,
                             sensitivity=sens, hammer_sensitivity=hsens, method=a.method)
            except MagclampError as exc:
                out.append({"file": str(f), "error": str(exc)})
                rows.append([f.name, "-", "-", "-", "-", "-", str(exc)[:40]])
                continue
            d = r.as_dict()
            d["file"] = str(f)
            out.append(d)
            rows.append([f.name, r.omega_n, r.zeta, r.stiffness, r.damping, r.friction_force,
                         r.decay])
        if a.json:
            return json.dumps({"files": out})
        return _grid_table(f"{path}: one row per recording",
                           ["file", "omega_n rad/s", "zeta", "K N/m", "C N s/m", "F_k N",
                            "decay"], rows)
    res = identify(read_recording(path, fs=fs), mass, channel=a.channel, hammer=a.hammer,
                   sensitivity=sens, hammer_sensitivity=hsens, method=a.method)
    if a.plot:
        from .report.figures import decay_figure, save_figure

        save_figure(decay_figure(res), Path(a.plot))
    if a.json:
        return json.dumps(res.as_dict())
    ci = res.intervals

    def row(name: str, key: str, unit: str) -> tuple[str, str, str]:
        v = getattr(res, key)
        iv = ci.get(key)
        txt = f"{v:.6g}" + (f"  [{iv[0]:.6g}, {iv[1]:.6g}]" if iv else "")
        return (name, txt, unit)

    lines = [row("omega_n", "omega_n", "rad/s"), row("omega_d", "omega_d", "rad/s"),
             row("zeta", "zeta", ""), row("stiffness", "stiffness", "N/m"),
             row("damping", "damping", "N s/m"), row("friction force", "friction_force", "N"),
             ("decay", res.decay, ""), ("method", res.method, ""), ("reason", res.reason, ""),
             ("hits", str(len(res.hits)), "")]
    text = _table(lines) + "\n(95 % confidence intervals in brackets)"
    if len(res.hits) > 1:
        text += "\n\n" + _grid_table("per hit", ["time s", "peak force N", "omega_n rad/s",
                                                  "zeta", "K N/m", "F_k N"],
                                       [[h.impact.time, h.impact.peak_force,
                                         h.estimate.omega_n, h.estimate.zeta,
                                         h.estimate.stiffness, h.estimate.friction_force]
                                        for h in res.hits])
    if res.warnings:
        text += "\n\nwarnings:\n" + "\n".join(f"- {w}" for w in res.warnings)
    return text


def cmd_stiffness(a: argparse.Namespace) -> str:
    """Run ``magclamp stiffness``."""
    from .identify import static_stiffness

    d = static_stiffness(parse_quantity(a.force, "force", "--force"),
                         parse_quantity(a.displacement, "length", "--displacement"),
                         parse_quantity(a.mass, "mass", "--mass"))
    if a.json:
        return json.dumps(d)
    return _table([("stiffness K = F/delta (Eq. 8)", d["stiffness"], "N/m"),
                   ("omega_n = sqrt(K/m)", d["omega_n"], "rad/s"),
                   ("natural frequency", d["frequency"], "Hz")])


def cmd_synth_impact(a: argparse.Namespace) -> str:
    """Run ``magclamp synth impact``."""
    from .recordings import parse_sensitivity
    from .synth import synth_impact, write_recording

    params = _params(a)
    test = synth_impact(
        params, duration=parse_quantity(a.duration, "time", "--duration"),
        fs=parse_quantity(a.fs, "frequency", "--fs"),
        peak_force=parse_quantity(a.peak_force, "force", "--peak-force"),
        noise=float(a.noise), hits=int(a.hits), seed=int(a.seed),
        double_hit=parse_quantity(a.double_hit, "time", "--double-hit") if a.double_hit
        else None,
        accel_sensitivity=parse_sensitivity(a.sensitivity, "acceleration"),
        hammer_sensitivity=parse_sensitivity(a.hammer_sensitivity, "force",
                                             "--hammer-sensitivity"))
    write_recording(test.recording, Path(a.out))
    d = {"out": a.out, "samples": int(test.recording.t.size), "hits": test.hit_times,
         "channels": test.recording.units, "parameters": params.as_dict(),
         "synthetic": True}
    if a.json:
        return json.dumps(d)
    return (f"synthetic impact test (virtual experiment) written to {a.out}: "
            f"{len(test.hit_times)} hit(s), channels hammer and slave in V")


def _validation_params(a: argparse.Namespace) -> Any:
    given = [x for x in (a.params, a.gap, a.stiffness) if x is not None]
    if len(given) != 1:
        raise InputError("give the clamp as --params FILE, --gap G, or --mass --stiffness "
                         "--damping --friction (one of them).")
    if a.params is not None:
        from .parameters import ClampParameters

        try:
            d = json.loads(Path(a.params).read_text())
        except (OSError, ValueError) as exc:
            raise InputError(f"{a.params}: cannot read identification JSON ({exc}).") from None
        try:
            mass = parse_quantity(a.mass, "mass", "--mass") if a.mass else float(d["mass"])
            fk = parse_quantity(a.friction, "force", "--friction") if a.friction != "0" \
                else float(d.get("friction_force", 0.0))
            return ClampParameters(mass=mass, stiffness=float(d["stiffness"]),
                                   damping=float(d["damping"]), friction_force=fk)
        except (KeyError, TypeError):
            raise InputError(f"{a.params}: not the JSON of magclamp identify (needs mass, "
                             "stiffness, damping).") from None
    if a.gap is not None:
        from .calibration import paper_gap_parameters

        return paper_gap_parameters(parse_quantity(a.gap, "length", "--gap")).params
    if a.mass is None or a.damping is None:
        raise InputError("--stiffness needs --mass and --damping too.")
    return _params(a)


def cmd_validate(a: argparse.Namespace) -> str:
    """Run ``magclamp validate``."""
    from .recordings import parse_sensitivity, read_recording
    from .validate import validate

    params = _validation_params(a)
    sens = None if a.sensitivity is None else parse_sensitivity(a.sensitivity, "acceleration")
    fit = tuple(x.strip() for x in a.fit.split(",")) if a.fit else None
    res = validate(read_recording(Path(a.file)), params, master=a.master, slave=a.slave,
                   sensitivity=sens, fit=fit)
    if a.plot:
        from .report.figures import save_figure, validation_figure

        save_figure(validation_figure(res.figure_series(), res.slave,
                                      "measured slave (integrated)"), Path(a.plot))
    d = res.as_dict()
    if a.json:
        return json.dumps(d)
    rows = [[k, v["r_squared"], v["nrmse"], v["r_squared_acceleration"]]
            for k, v in d["models"].items()]
    text = _grid_table(f"{a.file}: measured slave against each model",
                       ["model", "R^2 (displacement)", "NRMSE", "R^2 (acceleration)"], rows)
    if "equivalent_damping" in d:
        text += (f"\n\nequivalent damping {_fmt(d['equivalent_damping'])} N s/m from the "
                 f"master's {d['equivalent_amplitude'] * 1e3:.3g} mm at "
                 f"{d['equivalent_frequency']:.3g} Hz")
    text += (f"\nstick-slip model: stuck {d['stuck_fraction']:.0%} of the time, max lag "
             f"{d['max_lag'] * 1e3:.3g} mm")
    if res.fit is not None:
        text += "\nfitted: " + ", ".join(
            f"{k} = {v:.4g} [{res.fit.intervals[k][0]:.4g}, {res.fit.intervals[k][1]:.4g}]"
            for k, v in res.fit.fitted.items())
    return text


def cmd_synth_hand(a: argparse.Namespace) -> str:
    """Run ``magclamp synth hand``."""
    from .recordings import parse_sensitivity
    from .synth import synth_hand, write_recording

    params = _params(a)
    test = synth_hand(params, duration=parse_quantity(a.duration, "time", "--duration"),
                      fs=parse_quantity(a.fs, "frequency", "--fs"),
                      amplitude=parse_quantity(a.amplitude, "length", "--amplitude"),
                      noise=float(a.noise), seed=int(a.seed),
                      sensitivity=parse_sensitivity(a.sensitivity, "acceleration"))
    write_recording(test.recording, Path(a.out))
    d = {"out": a.out, "samples": int(test.recording.t.size), "parameters": params.as_dict(),
         "synthetic": True}
    if a.json:
        return json.dumps(d)
    return f"synthetic hand-driven test (virtual experiment) written to {a.out}"


def cmd_report(a: argparse.Namespace) -> str:
    """Run ``magclamp report``."""
    from .report.build import build_report

    sens, hsens = _sensitivities(a)
    gap = parse_quantity(a.gap, "length", "--gap") if a.gap else None
    paths = [Path(p) for p in a.inputs]
    for p in paths:
        if not p.exists():
            raise InputError(f"{p}: no such file or folder.")
    path = build_report(paths, Path(a.out), mass=parse_quantity(a.mass, "mass", "--mass"),
                        sensitivity=sens, hammer_sensitivity=hsens, gap=gap,
                        quiet=a.quiet or not sys.stderr.isatty())
    if a.json:
        return json.dumps({"report": str(path)})
    return f"report written to {path}"


def cmd_demo(a: argparse.Namespace) -> str:
    """Run ``magclamp demo``."""
    from .report.demo import build_demo

    path = build_demo(Path(a.out), quiet=a.quiet or not sys.stderr.isatty())
    if a.json:
        return json.dumps({"report": str(path)})
    return f"report written to {path}"


def _synth_parser(kinds: Any, name: str, text: str, duration: str) -> argparse.ArgumentParser:
    k: argparse.ArgumentParser = kinds.add_parser(name, help=text)
    _params_args(k)
    k.add_argument("--out", required=True, help="file: .csv, .tdms or .uff")
    k.add_argument("--duration", default=duration, help="length (s)")
    k.add_argument("--fs", default="10kHz", help="sample rate (Hz)")
    k.add_argument("--noise", default="0.01", help="noise, fraction of the peak signal")
    k.add_argument("--sensitivity", default="10mV/g", help="accelerometer sensitivity")
    k.add_argument("--seed", default="0", help="noise seed")
    _common(k)
    return k


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``magclamp``."""
    from . import __version__

    p = _Parser(prog="magclamp", description="Motion models of magnetic master-slave clamps.")
    p.add_argument("--version", action="version", version=f"magclamp {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    s = sub.add_parser("steady-state", help="periodic steady state under harmonic master motion")
    _params_args(s)
    s.add_argument("--amplitude", required=True, help="master amplitude Y (m, or e.g. 2mm)")
    s.add_argument("--frequency", required=True, help="master frequency (Hz)")
    _common(s)
    s.set_defaults(func=cmd_steady_state)

    s = sub.add_parser("simulate", help="simulate the slave for a master motion")
    _params_args(s)
    s.add_argument("--master", required=True,
                   help="FILE (a recording), sine:AMP@FREQ, chirp:AMP@F0-F1, ramp:RATE, "
                        "hand:AMP@BANDWIDTH[,SEED]")
    s.add_argument("--channel", default=None, help="column of the master in FILE")
    s.add_argument("--duration", default=None, help="duration of a generated motion (s)")
    s.add_argument("--fs", default=None, help="sample rate (Hz): generator, or FILE without time")
    s.add_argument("--model", default="coulomb", choices=["coulomb", "equivalent", "none"])
    s.add_argument("--equivalent-amplitude", default=None,
                   help="master amplitude for C_eq (default: the dominant component's)")
    s.add_argument("--equivalent-frequency", default=None,
                   help="master frequency for C_eq (default: the dominant component's)")
    s.add_argument("--out", default=None, help="CSV of time, r1, r2, v2, stuck")
    s.add_argument("--plot", default=None, help="PNG of master, slave and stick intervals")
    _common(s)
    s.set_defaults(func=cmd_simulate)

    s = sub.add_parser("paper", help="the paper's tables, recomputed, and its errata")
    _common(s)
    s.set_defaults(func=cmd_paper)

    s = sub.add_parser("magnets", help="forces and stiffness from magnet geometry")
    s.add_argument("--layout", default="pair", choices=["pair", "clamp"])
    s.add_argument("--diameter", default="12.7mm", help="magnet diameter (m)")
    s.add_argument("--height", default="12.7mm", help="magnet height (m)")
    s.add_argument("--polarization", default=None, help="polarisation J (T), default 1.3T")
    s.add_argument("--grade", default=None, help="NdFeB grade instead of J, e.g. N42")
    s.add_argument("--set-radius", default="40mm", help="clamp: cutter axis to each set (m)")
    s.add_argument("--recess", default="0", help="extra face distance beyond the gap (m)")
    s.add_argument("--gaps", required=True, help="comma-separated gaps, e.g. 5mm,7mm,9mm")
    s.add_argument("--offset", default=None, help="lateral offset of the slave (m)")
    s.add_argument("--plot", default=None, help="PNG of force and stiffness versus gap")
    _common(s)
    s.set_defaults(func=cmd_magnets)

    s = sub.add_parser("identify", help="identify stiffness, damping, friction from impacts")
    s.add_argument("file", help="recording (.csv, .tdms, .uff, .mat) or a folder of them")
    s.add_argument("--mass", required=True, help="slave mass (kg)")
    s.add_argument("--channel", default=None, help="accelerometer channel")
    s.add_argument("--hammer", default=None, help="hammer force channel")
    s.add_argument("--sensitivity", default=None, help="accelerometer, e.g. 10mV/g")
    s.add_argument("--hammer-sensitivity", default=None, help="hammer, e.g. 0.23mV/N")
    s.add_argument("--method", default="auto", choices=list(METHOD_CHOICES))
    s.add_argument("--fs", default=None, help="sample rate for files without a time base")
    s.add_argument("--plot", default=None, help="PNG of the decay, fit and peaks (Fig. 10)")
    _common(s)
    s.set_defaults(func=cmd_identify)

    s = sub.add_parser("stiffness", help="static stiffness from a spring balance (Eq. 8)")
    s.add_argument("--force", required=True, help="lateral force (N)")
    s.add_argument("--displacement", required=True, help="lateral displacement (m)")
    s.add_argument("--mass", required=True, help="slave mass (kg)")
    _common(s)
    s.set_defaults(func=cmd_stiffness)

    s = sub.add_parser("synth", help="write a synthetic recording (a virtual experiment)")
    kinds = s.add_subparsers(dest="kind", required=True, parser_class=_Parser)
    k = _synth_parser(kinds, "impact", "impact-hammer test of a known clamp", "4s")
    k.add_argument("--peak-force", default="50N", help="hammer pulse peak (N)")
    k.add_argument("--hits", default="1", help="number of hits")
    k.add_argument("--double-hit", default=None, help="delay of a rebound hit (s)")
    k.add_argument("--hammer-sensitivity", default="0.23mV/N", help="hammer sensitivity")
    k.set_defaults(func=cmd_synth_impact)
    k = _synth_parser(kinds, "hand", "master pushed by hand, accelerometers on both", "10s")
    k.add_argument("--amplitude", default="8mm", help="peak master displacement (m)")
    k.set_defaults(func=cmd_synth_hand)

    s = sub.add_parser("validate", help="measured slave against every model (Figs. 17-18)")
    s.add_argument("file", help="recording with master and slave accelerometers")
    s.add_argument("--master", default="master", help="master accelerometer channel")
    s.add_argument("--slave", default="slave", help="slave accelerometer channel")
    s.add_argument("--sensitivity", default=None, help="accelerometers, e.g. 10mV/g")
    s.add_argument("--mass", default=None, help="slave mass (kg)")
    s.add_argument("--stiffness", default=None, help="lateral stiffness (N/m)")
    s.add_argument("--damping", default=None, help="viscous damping (N s/m)")
    s.add_argument("--friction", default="0", help="kinetic friction F_k (N)")
    s.add_argument("--static-friction", default=None, help="static friction F_s (N)")
    s.add_argument("--params", default=None, help="JSON written by magclamp identify")
    s.add_argument("--gap", default=None, help="parameters from the paper's tables at a gap")
    s.add_argument("--fit", default=None, help="fit friction[,stiffness,damping]")
    s.add_argument("--plot", default=None, help="PNG like the paper's Fig. 17")
    _common(s)
    s.set_defaults(func=cmd_validate)

    s = sub.add_parser("report", help="one HTML report from recordings (files or folders)")
    s.add_argument("inputs", nargs="+", help="recordings or folders of them")
    s.add_argument("--out", default="report.html", help="the HTML file")
    s.add_argument("--mass", default="0.67kg", help="slave mass (kg)")
    s.add_argument("--sensitivity", default="10mV/g", help="accelerometers")
    s.add_argument("--hammer-sensitivity", default="0.23mV/N", help="hammer")
    s.add_argument("--gap", default=None, help="gap of recordings whose name gives none")
    _common(s)
    s.set_defaults(func=cmd_report)

    s = sub.add_parser("demo", help="HTML report of the paper's clamp (virtual experiments)")
    s.add_argument("--out", default="magclamp-demo", help="output folder")
    _common(s)
    s.set_defaults(func=cmd_demo)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``magclamp``; return the exit status."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args_list
    try:
        args = build_parser().parse_args(args_list)
        out = args.func(args)
    except SystemExit as exc:  # --help and --version
        return int(exc.code or 0)
    except (UsageError, MagclampError, InputError) as exc:
        if debug:
            raise
        msg = str(exc).replace("\n", " ")
        print(f"error: {msg}", file=sys.stderr)
        return EXIT_USAGE
    except Exception as exc:
        if debug:
            raise
        print(f"error: internal error ({type(exc).__name__}: {exc}); rerun with --debug",
              file=sys.stderr)
        return EXIT_INTERNAL
    print(out)
    return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
