"""The data commands: identify, stiffness, validate, report, synth, demo."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from ..errors import InputError, MagclampError
from ..units import parse_quantity
from ._util import (
    METHOD_CHOICES,
    Parser,
    common,
    fmt,
    grid_table,
    params_args,
    params_from,
    progress,
    sensitivities,
    table,
    to_json,
    whole,
)
from ._work import Progress


def _mode_options(a: argparse.Namespace) -> dict[str, Any]:
    """``--mode N`` or ``--band LO:HI`` as the keywords of ``identify``."""
    if a.mode is not None and a.band is not None:
        raise InputError("give --mode or --band, not both.")
    if a.mode is not None:
        return {"mode": whole(a.mode, "--mode", ge=1)}
    if a.band is not None:
        lo, sep, hi = a.band.partition(":")
        if not sep:
            raise InputError(f"--band: expected LO:HI, e.g. 800Hz:1000Hz; got {a.band!r}.")
        f0 = parse_quantity(lo, "frequency", "--band")
        f1 = parse_quantity(hi, "frequency", "--band")
        if not 0 < f0 < f1:
            raise InputError(f"--band: need 0 < LO < HI; got {a.band!r}.")
        return {"band": (f0, f1)}
    return {}


def cmd_identify(a: argparse.Namespace) -> str:
    """Run ``magclamp identify``."""
    from ..identification import identify
    from ..recordings import read_recording

    mass = parse_quantity(a.mass, "mass", "--mass")
    sens, hsens = sensitivities(a)
    fs = parse_quantity(a.fs, "frequency", "--fs", gt=0.0) if a.fs else None
    path = Path(a.file)
    kw = dict(channel=a.channel, hammer=a.hammer, sensitivity=sens, hammer_sensitivity=hsens,
              method=a.method, **_mode_options(a))  # fmt: skip
    if path.is_dir():
        return _identify_folder(a, path, mass, fs, kw)
    show = not a.quiet and sys.stderr.isatty()  # bars for a long file, quiet in a pipe
    res = identify(
        read_recording(path, fs=fs, progress=show, time=a.time), mass, progress=show, **kw
    )
    if a.plot is not None:
        from ..identification import decay_curves
        from ..report.figures import decay_figure, save_figure

        save_figure(decay_figure(decay_curves(res)), Path(a.plot))
    return to_json(res.as_dict()) if a.json else _identification_text(res)


def _identify_folder(
    a: argparse.Namespace, path: Path, mass: float, fs: float | None, kw: dict[str, Any]
) -> str:
    """Every recording of a folder identified, a row each; a file's error does not stop it."""
    from ..identification import identify
    from ..recordings import SUFFIXES, read_recording

    files = sorted(p for p in path.iterdir() if p.suffix.lower() in SUFFIXES)
    if not files:
        raise InputError(f"{path}: no recordings ({', '.join(SUFFIXES)}) in folder.")
    rows: list[list[Any]] = []
    out: list[dict[str, Any]] = []
    for f in progress(files, a.quiet):
        try:
            r = identify(read_recording(f, fs=fs, time=a.time), mass, **kw)
        except MagclampError as exc:
            out.append({"file": str(f), "error": str(exc)})
            rows.append([f.name, "-", "-", "-", "-", "-", "error (below)"])
            continue
        out.append({**r.as_dict(), "file": str(f)})
        rows.append([f.name, r.omega_n, r.zeta, r.stiffness, r.damping, r.friction_force, r.decay])
    if a.json:
        return to_json({"files": out})
    errors = [  # each whole, the file named once
        d["error"] if d["error"].startswith(d["file"]) else f"{Path(d['file']).name}: {d['error']}"
        for d in out
        if "error" in d
    ]
    text = grid_table(
        f"{path}: one row per recording",
        ["file", "omega_n rad/s", "zeta", "K N/m", "C N s/m", "F_k N", "decay"],
        rows,
    )
    return text + "".join(f"\nerror: {e}" for e in errors)  # each whole, per file


def _identification_text(res: Any) -> str:
    """One recording's identification: the parameters with intervals, each hit, warnings."""
    ci = res.intervals

    def row(name: str, key: str, unit: str) -> tuple[str, str, str]:
        v = getattr(res, key)
        iv = ci.get(key)
        txt = f"{v:.6g}" + (f"  [{iv[0]:.6g}, {iv[1]:.6g}]" if iv else "")
        return (name, txt, unit)

    lines = [
        row("omega_n", "omega_n", "rad/s"),
        row("omega_d", "omega_d", "rad/s"),
        row("zeta", "zeta", ""),
        row("stiffness", "stiffness", "N/m"),
        row("damping", "damping", "N s/m"),
        row("friction force", "friction_force", "N"),
        ("decay", res.decay, ""),
        ("fit R^2", res.r_squared, ""),
        ("method", res.method, ""),
        ("reason", res.reason, ""),
        ("hits", str(len(res.hits)), ""),
    ]
    text = table(lines) + "\n(95 % confidence intervals in brackets)"
    if len(res.hits) > 1:
        per_hit = [
            [h.impact.time, h.impact.peak_force, h.estimate.omega_n, h.estimate.zeta,
             h.estimate.stiffness, h.estimate.friction_force]
            for h in res.hits
        ]  # fmt: skip
        head = ["time s", "peak force N", "omega_n rad/s", "zeta", "K N/m", "F_k N"]
        text += "\n\n" + grid_table("per hit", head, per_hit)
    if res.warnings:
        text += "\n\nwarnings:\n" + "\n".join(f"- {w}" for w in res.warnings)
    return text


def cmd_stiffness(a: argparse.Namespace) -> str:
    """Run ``magclamp stiffness``."""
    from ..identification import static_stiffness

    d = static_stiffness(
        parse_quantity(a.force, "force", "--force"),
        parse_quantity(a.displacement, "length", "--displacement"),
        parse_quantity(a.mass, "mass", "--mass"),
    )
    if a.json:
        return to_json(d)
    return table(
        [
            ("stiffness K = F/delta (Eq. 8)", d["stiffness"], "N/m"),
            ("omega_n = sqrt(K/m)", d["omega_n"], "rad/s"),
            ("natural frequency", d["frequency"], "Hz"),
        ]
    )


def cmd_synth_impact(a: argparse.Namespace) -> str:
    """Run ``magclamp synth impact``."""
    from ..recordings import parse_sensitivity, write_recording
    from ..synth import synth_impact

    params = params_from(a)
    test = synth_impact(
        params,
        duration=parse_quantity(a.duration, "time", "--duration"),
        fs=parse_quantity(a.fs, "frequency", "--fs", gt=0.0),
        peak_force=parse_quantity(a.peak_force, "force", "--peak-force"),
        noise=parse_quantity(a.noise, "ratio", "--noise"),
        hits=whole(a.hits, "--hits", ge=1),
        seed=whole(a.seed, "--seed"),
        double_hit=(
            parse_quantity(a.double_hit, "time", "--double-hit", ge=0.0) if a.double_hit else None
        ),
        accel_sensitivity=parse_sensitivity(a.sensitivity, "acceleration"),
        hammer_sensitivity=parse_sensitivity(
            a.hammer_sensitivity, "force", "--hammer-sensitivity"
        ),
    )
    write_recording(test.recording, Path(a.out))
    d = {
        "out": a.out,
        "samples": int(test.recording.t.size),
        "hits": test.hit_times,
        "channels": test.recording.units,
        "parameters": params.as_dict(),
        "synthetic": True,
    }
    if a.json:
        return to_json(d)
    return (
        f"synthetic impact test (virtual experiment) written to {a.out}: "
        f"{len(test.hit_times)} hit(s), channels hammer and slave in V"
    )


def _validation_params(a: argparse.Namespace) -> Any:
    given = [x for x in (a.params, a.gap, a.stiffness) if x is not None]
    if len(given) != 1:
        raise InputError(
            "give the clamp as --params FILE, --gap G, or --mass --stiffness "
            "--damping --friction (one of them)."
        )
    if a.params is not None:
        from ..parameters import ClampParameters

        c = ClampParameters.from_json(a.params)
        mass = parse_quantity(a.mass, "mass", "--mass") if a.mass else c.mass
        fk = (
            parse_quantity(a.friction, "force", "--friction")
            if a.friction != "0"
            else c.friction_force
        )
        return ClampParameters(
            mass=mass, stiffness=c.stiffness, damping=c.damping, friction_force=fk
        )
    if a.gap is not None:
        from ..magnets import paper_gap_parameters

        return paper_gap_parameters(parse_quantity(a.gap, "length", "--gap")).params
    if a.mass is None or a.damping is None:
        raise InputError("--stiffness needs --mass and --damping too.")
    return params_from(a)


#: What a fit's intervals were computed from, for the text report.
INTERVAL_BASIS = {
    "noise": "accelerometers' noise carried through the measurement",
    "residuals": "residuals' serial correlation",
}


def cmd_validate(a: argparse.Namespace) -> str:
    """Run ``magclamp validate``."""
    from ..recordings import parse_sensitivity, read_recording
    from ..validation import validate

    params = _validation_params(a)
    sens = None if a.sensitivity is None else parse_sensitivity(a.sensitivity, "acceleration")
    fit = tuple(x.strip() for x in a.fit.split(",")) if a.fit else None
    from ..identification import Integration

    integ = Integration(a.integration, parse_quantity(a.cutoff, "frequency", "--cutoff"))
    fs = parse_quantity(a.fs, "frequency", "--fs", gt=0.0) if a.fs else None
    res = validate(
        read_recording(Path(a.file), fs=fs, time=a.time),
        params,
        master=a.master,
        slave=a.slave,
        sensitivity=sens,
        fit=fit,
        integration=integ,
    )
    if a.plot is not None:
        from ..report.figures import save_figure, validation_figure

        save_figure(
            validation_figure(res.figure_series(), res.slave, "measured slave (integrated)"),
            Path(a.plot),
        )
    d = res.as_dict()
    if a.json:
        return to_json(d)
    rows = [
        [k, v["r_squared"], v["nrmse"], v["r_squared_acceleration"]]
        for k, v in d["models"].items()
    ]
    text = grid_table(
        f"{a.file}: measured slave against each model",
        ["model", "R^2 (displacement)", "NRMSE", "R^2 (acceleration)"],
        rows,
    )
    if "equivalent_damping" in d:
        text += (
            f"\n\nequivalent damping {fmt(d['equivalent_damping'])} N s/m from the "
            f"master's {d['equivalent_amplitude'] * 1e3:.3g} mm at "
            f"{d['equivalent_frequency']:.3g} Hz"
        )
    text += (
        f"\nstick-slip model: stuck {d['stick_fraction']:.0%} of the time, max error "
        f"{d['max_error'] * 1e3:.3g} mm"
    )
    if res.fit is not None:
        text += "\nfitted: " + ", ".join(
            f"{k} = {v:.4g} [{res.fit.intervals[k][0]:.4g}, {res.fit.intervals[k][1]:.4g}]"
            for k, v in res.fit.fitted.items()
        )
        text += f" (95 %, from the {INTERVAL_BASIS[res.fit.basis]})"
        if res.fit.warnings:
            text += "\n\nwarnings:\n" + "\n".join(f"- {w}" for w in res.fit.warnings)
    return text


def cmd_synth_hand(a: argparse.Namespace) -> str:
    """Run ``magclamp synth hand``."""
    from ..recordings import parse_sensitivity, write_recording
    from ..synth import synth_hand

    params = params_from(a)
    test = synth_hand(
        params,
        duration=parse_quantity(a.duration, "time", "--duration"),
        fs=parse_quantity(a.fs, "frequency", "--fs", gt=0.0),
        amplitude=parse_quantity(a.amplitude, "length", "--amplitude", ge=0.0),
        noise=parse_quantity(a.noise, "ratio", "--noise"),
        seed=whole(a.seed, "--seed"),
        sensitivity=parse_sensitivity(a.sensitivity, "acceleration"),
    )
    write_recording(test.recording, Path(a.out))
    d = {
        "out": a.out,
        "samples": int(test.recording.t.size),
        "parameters": params.as_dict(),
        "synthetic": True,
    }
    if a.json:
        return to_json(d)
    return f"synthetic hand-driven test (virtual experiment) written to {a.out}"


def cmd_report(a: argparse.Namespace) -> str:
    """Run ``magclamp report``."""
    from ..report.build import build_report

    sens, hsens = sensitivities(a)
    gap = parse_quantity(a.gap, "length", "--gap", gt=0.0) if a.gap else None
    paths = [Path(p) for p in a.inputs]
    for p in paths:
        if not p.exists():
            raise InputError(f"{p}: no such file or folder.")
    path = build_report(
        paths,
        Path(a.out),
        mass=parse_quantity(a.mass, "mass", "--mass"),
        sensitivity=sens,
        hammer_sensitivity=hsens,
        gap=gap,
        quiet=a.quiet,
        progress=None if a.quiet else Progress("report", unit="files"),
    )
    if a.json:
        return to_json({"report": str(path)})
    return f"report written to {path}"


def cmd_demo(a: argparse.Namespace) -> str:
    """Run ``magclamp demo``."""
    from ..report.demo import build_demo

    bar = Progress("demo", quiet=a.quiet)
    path = build_demo(Path(a.out), quiet=a.quiet, progress=None if a.quiet else bar.message)
    bar.close()
    if a.json:
        return to_json({"report": str(path)})
    return f"report written to {path}"


def _synth_parser(kinds: Any, name: str, text: str, duration: str) -> argparse.ArgumentParser:
    k: argparse.ArgumentParser = kinds.add_parser(name, help=text)
    params_args(k)
    k.add_argument("--out", required=True, help="file: .csv, .tdms or .uff")
    k.add_argument("--duration", default=duration, help="length (s)")
    k.add_argument("--fs", default="10kHz", help="sample rate (Hz)")
    k.add_argument("--noise", default="0.01", help="noise, fraction of the peak signal")
    k.add_argument("--sensitivity", default="10mV/g", help="accelerometer sensitivity")
    k.add_argument("--seed", default="0", help="noise seed")
    common(k)
    return k


def register(sub: Any) -> None:
    """Add these commands to the ``magclamp`` subparsers."""
    s = sub.add_parser("identify", help="identify stiffness, damping, friction from impacts")
    s.add_argument("file", help="recording (CSV, TDMS, UFF, MAT, LVM, text) or a folder of them")
    s.add_argument("--mass", required=True, help="slave mass (kg)")
    s.add_argument("--channel", default=None, help="accelerometer channel")
    s.add_argument("--hammer", default=None, help="hammer force channel")
    s.add_argument("--sensitivity", default=None, help="accelerometer, e.g. 10mV/g")
    s.add_argument("--hammer-sensitivity", default=None, help="hammer, e.g. 0.23mV/N")
    s.add_argument("--method", default="auto", choices=list(METHOD_CHOICES))
    s.add_argument("--mode", default=None, help="mode to identify, 1-based by frequency")
    s.add_argument("--band", default=None, help="or the band holding it, e.g. 800Hz:1000Hz")
    s.add_argument("--fs", default=None, help="sample rate for files without a time base")
    s.add_argument("--time", default=None, help="time column (CSV) or variable (MAT) name")
    s.add_argument("--plot", default=None, help="PNG of the decay, fit and peaks (Fig. 10)")
    common(s)
    s.set_defaults(func=cmd_identify)

    s = sub.add_parser("stiffness", help="static stiffness from a spring balance (Eq. 8)")
    s.add_argument("--force", required=True, help="lateral force (N)")
    s.add_argument("--displacement", required=True, help="lateral displacement (m)")
    s.add_argument("--mass", required=True, help="slave mass (kg)")
    common(s)
    s.set_defaults(func=cmd_stiffness)

    s = sub.add_parser("synth", help="write a synthetic recording (a virtual experiment)")
    kinds = s.add_subparsers(dest="kind", required=True, parser_class=Parser)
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
    s.add_argument("--fs", default=None, help="sample rate for files without a time base")
    s.add_argument("--time", default=None, help="time column (CSV) or variable (MAT) name")
    s.add_argument("--mass", default=None, help="slave mass (kg)")
    s.add_argument("--stiffness", default=None, help="lateral stiffness (N/m)")
    s.add_argument("--damping", default=None, help="viscous damping (N s/m)")
    s.add_argument("--friction", default="0", help="kinetic friction F_k (N)")
    s.add_argument("--static-friction", default=None, help="static friction F_s (N)")
    s.add_argument("--params", default=None, help="JSON written by magclamp identify")
    s.add_argument("--gap", default=None, help="parameters from the paper's tables at a gap")
    s.add_argument("--fit", default=None, help="fit friction[,stiffness,damping]")
    s.add_argument(
        "--integration",
        default="fft",
        choices=["fft", "highpass"],
        help="how acceleration becomes displacement (default fft)",
    )
    s.add_argument("--cutoff", default="0.2Hz", help="integration high-pass corner (Hz)")
    s.add_argument("--plot", default=None, help="PNG like the paper's Fig. 17")
    common(s)
    s.set_defaults(func=cmd_validate)

    s = sub.add_parser("report", help="one HTML report from recordings (files or folders)")
    s.add_argument("inputs", nargs="+", help="recordings or folders of them")
    s.add_argument("--out", default="report.html", help="the HTML file")
    s.add_argument("--mass", default="0.67kg", help="slave mass (kg)")
    s.add_argument("--sensitivity", default="10mV/g", help="accelerometers")
    s.add_argument("--hammer-sensitivity", default="0.23mV/N", help="hammer")
    s.add_argument("--gap", default=None, help="gap of recordings whose name gives none")
    common(s)
    s.set_defaults(func=cmd_report)

    s = sub.add_parser("demo", help="HTML report of the paper's clamp (virtual experiments)")
    s.add_argument("--out", default="magclamp-demo", help="output folder")
    common(s)
    s.set_defaults(func=cmd_demo)
