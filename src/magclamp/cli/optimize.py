"""``magclamp optimize PROGRAM... --tolerance T``: the fastest feeds within tolerance.

One program: ``--out FAST.nc`` writes it (only F words change, and the entry steps'
lines are added) with ``FAST.nc.certificate.json`` beside it. Many programs (a shop's
library): ``--out-dir fast/`` writes each under its own name, on ``--engine serial``,
``processes`` or ``dask`` (``--scheduler tcp://host:port``), and prints a table. With
``--out`` or ``--out-dir`` and a program that nothing could be written for, the exit
status is :data:`EXIT_NOT_WRITTEN` (3).
"""

from __future__ import annotations

import argparse
import copy
import json
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..units import parse_quantity
from . import _requests as rq
from ._util import Output, common, table, to_json
from ._work import STOP, Progress

#: Exit status when ``--out`` (or ``--out-dir``) was asked and a program was not written.
EXIT_NOT_WRITTEN = 3
#: The suffix of the certificate beside a written program.
CERTIFICATE_SUFFIX = ".certificate.json"


def _check_out(a: argparse.Namespace, path: str, out: str | None) -> None:
    """The output's suffix fits what the input is written as (before any work)."""
    from ..toolpath.formats import FORMATS, format_of

    if out is None:
        return
    fmt = format_of(path)
    ok = tuple(x for x in FORMATS[fmt.output].suffixes if x)
    suffix = Path(out).suffix.lower()
    if suffix not in ok:
        raise InputError(
            f"--out {out}: {fmt.description} optimized is written to {' or '.join(ok)} "
            f"({FORMATS[fmt.output].description}); got {suffix or 'no suffix'!r}."
        )


def _box(a: argparse.Namespace) -> float:
    if a.margin is not None:
        import warnings

        warnings.warn(
            "--margin is deprecated and goes in 0.3: use --box (the same box of K, friction, "
            "c and m; a design's margin is the tolerance over its worst error).",
            FutureWarning,
            stacklevel=1,
        )
    return parse_quantity(a.box if a.margin is None else a.margin, "ratio", "--box", ge=0.0)


def _entry_lines(a: argparse.Namespace) -> Any:
    """What ``--entry-steps`` allows.

    Every move of a DXF pocket (written anew), the lines a G-code file can be rewritten
    with, none of a polyline.
    """
    from ..toolpath.formats import format_of, read_program_text
    from ..toolpath.writers import entry_lines

    if not a.entry_steps:
        return False
    fmt = format_of(a.path)
    if fmt.name == "dxf":
        return True
    if fmt.name != "gcode":
        return ()
    return entry_lines(read_program_text(Path(a.path)), dialect=a.dialect)


def optimize_one(a: argparse.Namespace, out: str | None, bar: Any = None) -> dict[str, Any]:
    """Optimize the program ``a.path``; write it to ``out`` (and its certificate)."""
    from ..atomic import write_atomic
    from ..toolpath import optimize_feeds
    from ..toolpath.certificate import CLAMP_SETTINGS, certificate

    _check_out(a, a.path, out)
    box = _box(a)
    cap = parse_quantity(a.max_feed, "velocity", "--max-feed", gt=0.0) if a.max_feed else None
    if a.above_program and cap is None:
        raise InputError("--above-program needs --max-feed, the machine's feed limit "
                         "(e.g. --max-feed 12m/min).")  # fmt: skip
    path = rq.program(a)
    if hasattr(path, "pose"):
        raise InputError(f"{a.path}: a time-stamped trajectory has no feeds to optimize.")
    params, sources = rq.clamp(a)
    tol = rq.tolerance(a, params)
    if tol is None:
        raise InputError("--tolerance is required (e.g. --tolerance 1mm).")
    law = rq.time_law(a)
    rq.plausible_law(law, params)

    def progress(i: int, msg: str) -> None:
        if bar is not None:
            bar.message(f"{Path(a.path).name}: run {i}, {msg}")

    def run(target: float) -> Any:
        return optimize_feeds(
            path, params, target, law, max_feed=cap, above_program=a.above_program,
            entry_steps=_entry_lines(a), box=box, tolerance_on=a.tolerance_on,
            best_effort=a.best_effort, progress=progress, cancel=STOP,
        )  # fmt: skip

    prob, held, doubt = None, tol, None
    if a.uncertainty is not None:
        res, prob, held, doubt = _with_confidence(a, run, params, law, tol, bar)
    else:
        res = run(tol)
    payloads: list[tuple[Path, bytes]] = []
    cert = None
    writable = res.optimized is not None and (res.verdict == "follows" or a.best_effort)
    if prob is not None and not prob.meets and not a.best_effort:
        writable = False  # the confidence asked for is not shown: nothing to certify
    if out is not None and writable:
        from ..toolpath.formats import format_of, read_program_text
        from ..toolpath.rewrite import rewrite_feeds

        fmt = format_of(a.path)
        text = "" if fmt.name == "dxf" else read_program_text(Path(a.path))
        # the file itself, read back and simulated once more: what is certified
        rw = rewrite_feeds(text, fmt.name, res, dialect=a.dialect, source=str(a.path))
        settings = {k: getattr(a, k) for k in CLAMP_SETTINGS if hasattr(a, k)}
        cert = certificate(Path(out), rw.data, rw.verification, res, settings, a.dialect)
        if prob is not None:  # under which assumptions, and how sure
            cert["probability"] = prob.as_dict()
        payloads.append((Path(out), rw.data))
        cert_path = Path(out + CERTIFICATE_SUFFIX)
        payloads.append((cert_path, (json.dumps(cert, indent=1) + "\n").encode()))
    if a.plot is not None and res.verification is not None:
        from ..report.figures import optimize_figure, png_bytes

        payloads.append((Path(a.plot), png_bytes(optimize_figure(res, title=Path(a.path).name))))
    for o, data in payloads:
        write_atomic(o, data)
    d = res.as_dict()
    d["program"] = str(a.path)
    d["sources"] = sources
    d["warnings"] = rq.warnings_of(sources) + rq.warnings_of({"warning": doubt} if doubt else {})
    d["written"] = [str(p) for p, _ in payloads]
    d["certificate"] = cert
    if prob is not None:
        d.update(prob.as_dict())
        d["tolerance"] = tol
        d["optimized_to"] = held  # the tighter tolerance the point clamp was held to
    return d


#: Attempts of ``--confidence``: each optimises to a tighter tolerance, then a fresh sample.
CONFIDENCE_ATTEMPTS = 5


def _with_confidence(
    a: argparse.Namespace, run: Any, params: Any, law: Any, tol: float, bar: Any
) -> tuple[Any, Any, float, str | None]:
    """Feeds that follow with at least ``--confidence``, each try verified by a fresh sample.

    Returns the result, the last probability, the tolerance the feeds were optimised to,
    and what differs between the point clamp and the uncertainty's centre (or None).

    The feeds are optimised for the point clamp to a tolerance that is tightened, try by
    try, by the ratio of the tolerance to the samples' ``confidence`` quantile of the max
    error; a try stands when the probability's 95 % interval lies wholly above the
    confidence, from samples (a new seed each try) that did not choose its tolerance.
    """
    import numpy as np

    from ..uncertainty import probability_of_following, read_uncertainty

    if not a.confidence:
        raise InputError("--uncertainty in optimize needs --confidence (e.g. 95%).")
    conf = parse_quantity(a.confidence, "ratio", "--confidence", gt=0.0)
    if conf >= 1.0:
        raise InputError(f"--confidence: {a.confidence} is not a probability below 1 (e.g. 95%).")
    unc = read_uncertainty(*a.uncertainty)
    make = rq.ClampOfArgs(a, unc)
    doubt = rq.centre_warning(params, rq.check_influence(make, unc), unc)
    target, res, prob, held = tol, None, None, tol
    for attempt in range(CONFIDENCE_ATTEMPTS):
        res, held = run(target), target
        if res.optimized is None:
            break
        if bar is not None:
            bar.message(f"{Path(a.path).name}: sampling the optimised program (try {attempt + 1})")
        prob = probability_of_following(
            res.optimized, make, unc, law, tol, tolerance_on=a.tolerance_on,
            samples=a.samples, confidence=conf, engine=a.sample_engine, workers=a.workers,
            seed=a.seed + 1000 * (attempt + 1),
        )  # fmt: skip
        if prob.meets:
            break
        q = float(np.quantile(prob.max_errors, conf))
        target *= min(0.98, tol / q) if q > 0 else 0.98
    return res, prob, held, doubt


def cmd_optimize(a: argparse.Namespace) -> str:
    """Run ``magclamp optimize``."""
    paths = list(a.path)
    if a.out is not None and len(paths) > 1:
        raise InputError("--out names one program's output; for several use --out-dir DIR.")
    if a.out is not None and a.out_dir is not None:
        raise InputError("give --out or --out-dir, not both.")
    bar = Progress("optimize", quiet=a.quiet)
    if len(paths) == 1:
        one = copy.copy(a)
        one.path = paths[0]
        out = a.out
        if a.out_dir is not None:
            out = str(Path(a.out_dir) / Path(paths[0]).name)
            Path(a.out_dir).mkdir(parents=True, exist_ok=True)
        d = optimize_one(one, out, bar)
        bar.close()
        text = to_json(d) if a.json else _text(d, a)
        missing = out is not None and out not in d["written"]
        return Output(text, EXIT_NOT_WRITTEN) if missing else text
    return _many(a, paths, Progress("optimize", quiet=a.quiet, unit="programs"))


def _many(a: argparse.Namespace, paths: list[str], bar: Progress) -> str:
    """Every program of a library, on the engine asked for; a table of the results."""
    from ..parallel import run_tasks

    out_dir = None if a.out_dir is None else Path(a.out_dir)
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
    names = [Path(p).name for p in paths]
    if out_dir is not None and len(set(names)) < len(names):
        raise InputError("--out-dir: two programs of the same name would overwrite each other.")
    tasks = []
    for p in paths:
        one = copy.copy(a)
        one.path = p
        one.plot = None
        tasks.append((one, None if out_dir is None else str(out_dir / Path(p).name)))
    results = run_tasks(_task, tasks, engine=a.engine, workers=a.workers,
                        scheduler=a.scheduler, progress=bar)  # fmt: skip
    bar.close()
    rows = []
    missing = False
    for (one, out), r in zip(tasks, results, strict=True):
        if isinstance(r, str):  # the program's own refusal
            rows.append({"program": one.path, "verdict": "refused", "error": r, "written": []})
            missing |= out is not None
            continue
        rows.append(r)
        missing |= out is not None and out not in r["written"]
    if a.json:
        text = to_json({"programs": rows})
    else:
        text = _library_table(rows)
    return Output(text, EXIT_NOT_WRITTEN) if missing else text


def _task(job: tuple[argparse.Namespace, str | None]) -> dict[str, Any] | str:
    """One program of a library (in a worker): its result, or its refusal's text."""
    from ..errors import MagclampError

    a, out = job
    try:
        return optimize_one(a, out)
    except (InputError, MagclampError) as exc:
        return str(exc)


def _library_table(rows: list[dict[str, Any]]) -> str:
    head = f"{'program':<32} {'verdict':<14} {'cycle s':>9} {'as written s':>12} " \
           f"{'vs program':>10} {'clamp cost':>10}  written"  # fmt: skip
    lines = [head]
    for r in rows:
        name = Path(r["program"]).name[:32]
        if r["verdict"] == "refused":
            lines.append(f"{name:<32} {'refused':<14} {r['error']}")
            continue
        ct, pt = r.get("cycle_time"), r.get("program_cycle_time")
        sp, cc = r.get("speedup_vs_program"), r.get("clamp_cost")

        def f(v: Any, fmt: str) -> str:
            return format(v, fmt) if v is not None else "-"

        lines.append(f"{name:<32} {r['verdict']:<14} {f(ct, '9.3f'):>9} {f(pt, '12.3f'):>12} "
                     f"{f(sp, '10.3f'):>10} {f(cc, '10.3f'):>10}  "
                     f"{', '.join(Path(w).name for w in r['written']) or '-'}")  # fmt: skip
    return "\n".join(lines)


def _text(d: dict[str, Any], a: argparse.Namespace) -> str:
    mm, per_min = 1e3, 60e3
    rows: list[tuple[str, Any, str]] = [
        ("verdict", d["verdict"], ""),
        ("tolerance", d["tolerance"] * mm, "mm"),
        ("static dead band mu_s N/K", d["static_dead_band"] * mm, "mm"),
    ]
    if d["lowered_below_program"]:
        rows.insert(1, ("below the program's feed", f"{d['lowered_below_program']} feed moves",
                        ""))  # fmt: skip
    if d["cycle_time"] is not None:
        rows += [
            ("cycle time, optimized", d["cycle_time"], "s"),
            ("cycle time, uniform feed", d["uniform_cycle_time"], "s"),
            ("cycle time, as written", d["program_cycle_time"], "s"),
            ("cycle time, every move at its ceiling", d["unconstrained_cycle_time"], "s"),
            ("speedup over uniform", d["speedup"], ""),
            ("speedup over the program", d["speedup_vs_program"], ""),
            ("clamp cost (cycle / unconstrained)", d["clamp_cost"], ""),
            ("uniform feed", d["uniform_feed"] * per_min, "mm/min"),
            ("max error", d["max_error"] * mm, "mm"),
            ("  at", f"t = {d['max_error_at']['time']:.4g} s, line {d['max_error_at']['line']}",
             ""),
        ]  # fmt: skip
        if d["box"]:
            rows.append((f"worst error at +-{d['box'] * 100:g} %", d["worst_error"] * mm, "mm"))
    rows.append(("limited by", ", ".join(f"{k} {v}" for k, v in d["limited_by"].items() if v),
                 ""))  # fmt: skip
    opt = d["optimality"]
    if opt:
        step = (opt["step"] - 1) * 100
        what = f"{opt['checked']} feeds raised by {step:g} % alone, {opt['held']} held (taken)"
        rows.append(("optimality", what, ""))
    rows.append(("converged", d["converged"], ""))
    if "probability" in d:
        lo, hi = d["probability_interval"]
        rows.append(("probability of following", f"{d['probability']:.3f} (95 % interval "
                     f"{lo:.3f} .. {hi:.3f}, {d['samples']} fresh samples)", ""))  # fmt: skip
        said = "shown" if d["meets_confidence"] else "NOT shown"
        rows.append((f"confidence {d['confidence']:.0%}", f"{said}; {d['stopped']}", ""))
    for n in d["notes"]:
        rows.append(("note", n, ""))
    written = d["written"]
    if a.out is not None and str(a.out) not in written:
        why = "the tolerance" if "probability" not in d else "the tolerance at the confidence"
        rows.append(("not written", f"{a.out}: no program meets {why}", ""))
    elif written:
        rows.append(("written", ", ".join(written), ""))
    out = table(rows)
    changed = [f for f in d["feeds"]
               if abs(f["new_feed"] - f["old_feed"]) > 1e-9 or f["entry_length"]]  # fmt: skip
    if changed and not a.quiet:
        lines = [f"{'line':>6} {'F old':>9} {'F new':>9} {'entry mm':>9} {'F entry':>8}  "
                 "limited by"]  # fmt: skip
        for f in changed[:40]:
            entry = (f"{f['entry_length'] * mm:>9.2f} {f['entry_feed'] * per_min:>8.0f}"
                     if f["entry_length"] else f"{'':>9} {'':>8}")  # fmt: skip
            old, new = f["old_feed"] * per_min, f["new_feed"] * per_min
            lines.append(f"{f['line']:>6} {old:>9.0f} {new:>9.0f} {entry}  {f['limited_by']}")
        if len(changed) > 40:
            lines.append(f"... and {len(changed) - 40} more (--json lists them all)")
        out += "\n\nfeeds (mm/min)\n" + "\n".join(lines)
    return out


cmd_optimize.cooperative = True  # type: ignore[attr-defined]  # asks STOP between runs


def register(sub: Any) -> None:
    """Add ``optimize`` to the ``magclamp`` subparsers."""
    s = sub.add_parser(
        "optimize", help="the fastest feed per line that keeps the slave within tolerance"
    )
    rq.program_args(s, feed_help="the program's feed before optimizing (polyline, DXF pocket)",
                    many=True)  # fmt: skip
    s.add_argument("--tolerance", required=True, help="largest acceptable error, e.g. 1mm")
    s.add_argument("--max-feed", default=None, help="the machine's feed limit, e.g. 12m/min")
    s.add_argument(
        "--above-program",
        action="store_true",
        help="allow feeds above the program's own (the CAM's), up to --max-feed",
    )
    s.add_argument(
        "--entry-steps",
        action="store_true",
        help="let a move start slower for its first part (until the slave breaks loose); "
        "the program gains a marked line before each such move",
    )
    s.add_argument(
        "--box", default="0", help="hold the tolerance with K, friction, c, m scaled +-this"
    )
    s.add_argument("--margin", default=None, help=argparse.SUPPRESS)  # deprecated: --box
    s.add_argument(
        "--best-effort",
        action="store_true",
        help="below the dead band: optimize for the smallest tolerance it allows, and write",
    )
    s.add_argument(
        "--out", default=None,
        help=f"the optimized program, and its certificate (+{CERTIFICATE_SUFFIX}); exit 3 "
        "when nothing could be written",
    )  # fmt: skip
    s.add_argument("--out-dir", default=None, help="several programs: each written here")
    s.add_argument("--engine", default="serial", choices=["serial", "processes", "dask"],
                   help="several programs: where they run")  # fmt: skip
    s.add_argument("--workers", type=int, default=2, help="processes (--engine processes)")
    s.add_argument("--scheduler", default=None, help="a Dask scheduler, tcp://HOST:PORT")
    s.add_argument("--plot", default=None, help="PNG: path by new feed, error before and after")
    g = s.add_argument_group("with a probability (--uncertainty)")
    g.add_argument("--uncertainty", default=None, action="append",
                   help="identify --json's file, validate --fit's, or a TOML of "
                   "distributions, repeatable (as follow's): "
                   "feeds that follow with at least --confidence, verified by a fresh "
                   "sample")  # fmt: skip
    g.add_argument("--confidence", default=None, help="e.g. 95%%: the probability to show")
    g.add_argument("--samples", type=int, default=None,
                   help="samples per check (default adaptive, at most 2000)")  # fmt: skip
    g.add_argument("--sample-engine", default="processes",
                   choices=["serial", "processes", "dask"],
                   help="where the samples run")  # fmt: skip
    g.add_argument("--seed", type=int, default=0, help="the draws' seed")
    common(s)
    s.set_defaults(func=cmd_optimize)
