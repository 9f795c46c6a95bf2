"""``magclamp follow PATH``: does the slave follow this program at this panel thickness."""

from __future__ import annotations

import argparse
import contextlib
import math
from pathlib import Path
from typing import Any

from ..atomic import AtomicWriter
from ..errors import InputError
from . import _requests as rq
from ._util import common, csv_bytes, table, to_json
from ._work import STOP, Progress


def _csv_rows(c: Any) -> bytes:
    """One stretch of the trace as CSV rows (``%.10g``), as ``--out`` writes them."""
    return csv_bytes("", [c.time, c.master[:, :2], c.slave[:, :2], c.slave[:, 2], c.error,
                          c.stuck, c.line]).lstrip(b"\n")  # fmt: skip


def cmd_follow(a: argparse.Namespace) -> str:
    """Run ``magclamp follow``."""
    from ..atomic import write_atomic
    from ..toolpath import follow

    cert = _certified(a) if a.certificate else None
    path = rq.program(a)
    params, sources = rq.clamp(a)
    unc = None
    if a.uncertainty is not None:  # a hand test's friction is the point clamp's too
        from ..uncertainty import read_uncertainty

        unc = read_uncertainty(*a.uncertainty)
        params, sources = rq.point_of(a, unc, params, sources)
    tol = rq.tolerance(a, params)
    law = rq.time_law(a)
    rq.plausible_law(law, params)
    if cert is not None:
        from ..toolpath import TimeLaw

        law, tol = TimeLaw.from_dict(cert["time_law"]), float(cert["tolerance"])
    feed = rq.feed_of(a)
    bar = Progress("follow", quiet=a.quiet)
    with contextlib.ExitStack() as stack:
        out = None if a.out is None else stack.enter_context(AtomicWriter(Path(a.out)))
        if out is not None:  # the trace streams to a temporary file, renamed when complete
            out.write(b"time,master_x,master_y,x,y,theta,error,stuck,line\n")
        res = follow(
            path,
            params,
            law,
            feed=feed if not hasattr(path, "pose") else None,
            tolerance=tol,
            tolerance_on=a.tolerance_on,
            on_chunk=None if out is None else (lambda c: out.write(_csv_rows(c))),
            progress=bar,
            cancel=STOP,
        )
        bar.close()
    payloads: list[tuple[Path, bytes]] = []
    if a.plot is not None:
        from ..report.figures import follow_figure, png_bytes

        payloads.append((Path(a.plot), png_bytes(follow_figure(res, title=Path(a.path).name))))
    for o, data in payloads:
        write_atomic(o, data)
    d = res.summary()
    d["sources"] = sources
    d["warnings"] = rq.warnings_of(sources)
    prob = None
    if unc is not None:
        prob, doubt = _probability(a, path, params, unc, law, tol, feed)
        d.update(prob.as_dict())
        d["warnings"] += rq.warnings_of({"warning": doubt} if doubt else {})
    check = None
    if cert is not None:
        from ..toolpath.certificate import reproduce

        check = reproduce(cert, Path(a.path), res, params)
        if not check.reproduced:
            raise InputError(f"{a.path} does not reproduce its certificate "
                             f"{a.certificate}: {'; '.join(check.problems)}.")  # fmt: skip
        d["certificate"] = check.as_dict()
    if a.json:
        return to_json(d)
    text = _text(d, tol, check)
    return text if prob is None else f"{text}\n{prob.summary().text}"


def _probability(a: argparse.Namespace, path: Any, params: Any, unc: Any, law: Any,
                 tol: float | None, feed: float | None) -> tuple[Any, str | None]:  # fmt: skip
    """The probability of following ``unc`` (``--uncertainty``), on the engine asked for.

    With it, what differs between the point verdict's clamp ``params`` and the
    uncertainty's centre (None when nothing does): :func:`_requests.centre_warning`.
    """
    from ..uncertainty import probability_of_following
    from ..units import parse_quantity

    if tol is None:
        raise InputError("--uncertainty needs --tolerance: the probability of what?")
    make = rq.ClampOfArgs(a, unc)
    doubt = rq.centre_warning(params, rq.check_influence(make, unc), unc)
    conf = parse_quantity(a.confidence, "ratio", "--confidence", gt=0.0) if a.confidence else None
    if conf is not None and conf >= 1.0:
        raise InputError(f"--confidence: {a.confidence} is not a probability below 1 (e.g. 95%).")
    bar = Progress("follow --uncertainty", unit="samples", quiet=a.quiet)
    try:
        prob = probability_of_following(
            path, make, unc, law, tol, feed=feed if not hasattr(path, "pose") else None,
            tolerance_on=a.tolerance_on, samples=a.samples, confidence=conf,
            engine=a.engine, workers=a.workers, seed=a.seed, progress=bar,
        )  # fmt: skip
    finally:
        bar.close()
    return prob, doubt


def _text(d: dict[str, Any], tol: float | None, check: Any) -> str:
    """The table ``follow`` prints for its summary ``d``."""
    mm = 1e3
    at = d["max_error_at"]
    rows = [
        ("verdict", d["verdict"], ""),
        ("why", d["verdict_reason"], ""),
        ("model", d["model"], ""),
        ("path length", d["path_length"] * mm, "mm"),
        ("travelled (corners rounded)", d["travelled_length"] * mm, "mm"),
        ("duration", d["duration"], "s"),
        (f"max error ({d['tolerance_on']})", d["max_error"] * mm, "mm"),
        ("  at", f"t = {at['time']:.4g} s, line {at['line']}", ""),
        ("max error, every sample", d["max_error_all"] * mm, "mm"),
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
    if check is not None:
        rows.append(("certificate", f"reproduced: max error to {check.max_error_difference:+.2g} "
                     f"m, cycle time to {check.cycle_time_difference:+.2g} s", ""))  # fmt: skip
    return table(rows)


def _certified(a: argparse.Namespace) -> dict[str, Any]:
    """The certificate read, and its settings put in ``a``.

    The clamp, where the tolerance applies, the dialect: the run is the certified one.
    """
    import hashlib

    from ..toolpath.certificate import read_certificate

    cert = read_certificate(a.certificate)
    settings = dict(cert["clamp"]["settings"])
    want_sha = settings.pop("params_sha256", None)
    for k, v in settings.items():
        if hasattr(a, k):
            setattr(a, k, v)
    if a.params and want_sha is not None:
        got = (
            hashlib.sha256(Path(a.params).read_bytes()).hexdigest()
            if Path(a.params).is_file()
            else None
        )
        if got != want_sha:
            raise InputError(f"--certificate: the parameter file {a.params} is not the one "
                             "certified (its SHA-256 differs).")  # fmt: skip
    a.tolerance_on = cert["tolerance_on"]
    if cert["program"].get("dialect"):
        a.dialect = cert["program"]["dialect"]
    return cert


cmd_follow.cooperative = True  # type: ignore[attr-defined]  # asks STOP between stretches


def register(sub: Any) -> None:
    """Add ``follow`` to the ``magclamp`` subparsers."""
    s = sub.add_parser(
        "follow", help="will the slave follow this program (G-code, polyline, trajectory)?"
    )
    rq.program_args(s, feed_help="feed for every cutting move, e.g. 3000mm/min")
    s.add_argument("--tolerance", default=None, help="largest acceptable error: also max_feed")
    s.add_argument(
        "--certificate",
        default=None,
        help="an optimized program's certificate (optimize --out's FAST.nc.certificate.json): "
        "run under its settings and reproduce its figures",
    )
    s.add_argument("--out", default=None, help="CSV: time, master and slave, error, stuck, line")
    s.add_argument("--plot", default=None, help="PNG: path, error along it, error against time")
    g = s.add_argument_group("the probability of following (--uncertainty)")
    g.add_argument("--uncertainty", default=None, action="append",
                   help="identify --json's file (its covariance), then validate --fit's "
                   "JSON (a hand test's friction), or a TOML of distributions named by these "
                   "options; repeat to combine: the probability of following")  # fmt: skip
    g.add_argument("--samples", type=int, default=None,
                   help="exactly this many samples (default: until the 95 %% interval is "
                   "narrower than 0.02 or clear of --confidence, at most 2000)")  # fmt: skip
    g.add_argument(
        "--confidence", default=None, help="the probability a decision needs, e.g. 95%%"
    )
    g.add_argument("--engine", default="processes", choices=["serial", "processes", "dask"],
                   help="where the samples run (default: local processes)")  # fmt: skip
    g.add_argument("--workers", type=int, default=2, help="processes for the samples")
    g.add_argument(
        "--seed", type=int, default=0, help="the draws' seed (the same seed, the same answer)"
    )
    common(s)
    s.set_defaults(func=cmd_follow)
