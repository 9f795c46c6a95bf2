"""``magclamp optimize PROGRAM``: the fastest feeds that keep the slave within tolerance."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..units import parse_quantity
from ._util import common, table, to_json
from .follow import clamp_params, program_args, read_program, time_law

#: Suffixes each input kind may be written to (a DXF pocket becomes G-code).
GCODE_OUT = (".nc", ".ngc", ".gcode", ".gc", ".tap", ".cnc", ".txt")


def _output(a: argparse.Namespace, res: Any) -> tuple[bytes, Any]:
    """The optimised program as the input's kind: only its F words (or feed column) changed."""
    from ..toolpath import parse_gcode
    from ..toolpath.sources import read_polyline
    from ..toolpath.writers import rewrite_gcode_feeds, rewrite_polyline_feeds, write_gcode

    src = Path(a.path)
    kind = src.suffix.lower()
    want = res.new_feeds
    if kind == ".dxf":
        text = write_gcode(res.optimised, title=f"magclamp optimize {src.name}")
        back = parse_gcode(text)
        moves = [m for m in back if m.feed is not None and m.length > 0]
        expect = [f.new_feed for f in res.feeds]
    elif kind == ".csv":
        text = rewrite_polyline_feeds(src.read_text(encoding="utf-8-sig"), want)
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:  # read back as a user would
            q = Path(tmp) / src.name
            q.write_text(text, encoding="utf-8")
            back = read_polyline(q)
        moves = [m for m in back if m.feed is not None]
        expect = [want[m.line] for m in moves]
    else:
        text = rewrite_gcode_feeds(src.read_text(encoding="utf-8"), want, dialect=a.dialect)
        back = parse_gcode(text, dialect=a.dialect)
        moves = [m for m in back if m.feed is not None and m.line in want]
        expect = [want[m.line] for m in moves]
    got = [m.feed for m in moves]
    if len(got) != len(expect) or any(
        abs(g - e) > 1e-3 / 60 * 0.5 + 1e-12 for g, e in zip(got, expect, strict=True)
    ):
        raise InputError(
            f"{src}: the rewritten program does not read back with the optimised feeds; "
            "its layout is not one magclamp can rewrite (nothing written)."
        )
    return text.encode("utf-8"), back


def _check_out(a: argparse.Namespace) -> None:
    if a.out is None:
        return
    kind = Path(a.path).suffix.lower()
    out = Path(a.out).suffix.lower()
    ok = (".csv",) if kind == ".csv" else GCODE_OUT
    if out not in ok:
        raise InputError(
            f"--out {a.out}: a {'polyline' if kind == '.csv' else 'G-code'} program is written "
            f"to {' or '.join(ok)}; got {out or 'no suffix'!r}."
        )


def cmd_optimize(a: argparse.Namespace) -> str:
    """Run ``magclamp optimize``."""
    from ..atomic import write_atomic
    from ..toolpath import optimize_feeds

    _check_out(a)
    tol = parse_quantity(a.tolerance, "length", "--tolerance", gt=0.0)
    margin = parse_quantity(a.margin, "ratio", "--margin", ge=0.0)
    cap = parse_quantity(a.max_feed, "velocity", "--max-feed", gt=0.0) if a.max_feed else None
    path = read_program(a)
    if hasattr(path, "pose"):
        raise InputError(f"{a.path}: a time-stamped trajectory has no feeds to optimise.")
    params, sources = clamp_params(a)
    show = sys.stderr.isatty() and not a.quiet

    def progress(i: int, msg: str) -> None:
        if show:
            print(f"\rrun {i}: {msg}   ", end="", file=sys.stderr, flush=True)

    law = time_law(a)
    res = optimize_feeds(
        path, params, tol, max_feed=cap, margin=margin, best_effort=a.best_effort,
        progress=progress, **law,
    )  # fmt: skip
    law.pop("rapid")
    if show:
        print(file=sys.stderr)
    payloads: list[tuple[Path, bytes]] = []
    writable = res.optimised is not None and (res.verdict == "follows" or a.best_effort)
    if a.out is not None and writable:
        from ..toolpath import follow

        data, back = _output(a, res)
        # the file itself, read back and simulated once more
        check = follow(back, params, rapid=res.rapid, tolerance=res.target, **law)
        if check.verdict != "follows" and res.verdict == "follows":
            raise InputError(
                f"--out {a.out}: the written program, read back, gives {check.max_error * 1e3:.4g}"
                f" mm, beyond the tolerance (nothing written)."
            )
        payloads.append((Path(a.out), data))
    if a.plot is not None and res.verification is not None:
        from ..report.figures import optimize_figure, png_bytes

        payloads.append((Path(a.plot), png_bytes(optimize_figure(res, title=Path(a.path).name))))
    for o, data in payloads:
        write_atomic(o, data)
    d = res.as_dict()
    d["sources"] = sources
    d["written"] = [str(p) for p, _ in payloads]
    if a.json:
        return to_json(d)
    return _text(d, a)


def _text(d: dict[str, Any], a: argparse.Namespace) -> str:
    mm, per_min = 1e3, 60e3
    rows: list[tuple[str, Any, str]] = [
        ("verdict", d["verdict"], ""),
        ("tolerance", d["tolerance"] * mm, "mm"),
        ("static dead band mu_s N/K", d["static_dead_band"] * mm, "mm"),
    ]
    if d["cycle_time"] is not None:
        rows += [
            ("cycle time, optimised", d["cycle_time"], "s"),
            ("cycle time, uniform feed", d["uniform_cycle_time"], "s"),
            ("cycle time, as written", d["program_cycle_time"], "s"),
            ("speedup over uniform", d["speedup"], ""),
            ("uniform feed (follow's max)", d["uniform_feed"] * per_min, "mm/min"),
            ("max error", d["max_error"] * mm, "mm"),
            ("  at", f"t = {d['max_error_at']['time']:.4g} s, line {d['max_error_at']['line']}",
             ""),
        ]  # fmt: skip
        if d["margin"]:
            rows.append((f"worst error at +-{d['margin'] * 100:g} %", d["worst_error"] * mm, "mm"))
    rows.append(("limited by", ", ".join(f"{k} {v}" for k, v in d["limited_by"].items() if v),
                 ""))  # fmt: skip
    rows.append(("converged", d["converged"], ""))
    for n in d["notes"]:
        rows.append(("note", n, ""))
    if a.out is not None and str(a.out) not in d["written"]:
        rows.append(("not written", f"{a.out}: no program meets the tolerance", ""))
    out = table(rows)
    changed = [f for f in d["feeds"] if abs(f["new_feed"] - f["old_feed"]) > 1e-9]
    if changed and not a.quiet:
        lines = [f"{'line':>6} {'F old':>9} {'F new':>9}  limited by"]
        lines += [
            f"{f['line']:>6} {f['old_feed'] * per_min:>9.0f} {f['new_feed'] * per_min:>9.0f}  "
            f"{f['limited_by']}"
            for f in changed[:40]
        ]
        if len(changed) > 40:
            lines.append(f"... and {len(changed) - 40} more (--json lists them all)")
        out += "\n\nfeeds (mm/min)\n" + "\n".join(lines)
    return out


def register(sub: Any) -> None:
    """Add ``optimize`` to the ``magclamp`` subparsers."""
    s = sub.add_parser(
        "optimize", help="the fastest feed per line that keeps the slave within tolerance"
    )
    program_args(s, feed_help="the program's feed before optimising (polyline, DXF pocket)")
    s.add_argument("--tolerance", required=True, help="largest acceptable error, e.g. 1mm")
    s.add_argument("--max-feed", default=None, help="the machine's feed limit, e.g. 10m/min")
    s.add_argument(
        "--margin", default="0", help="hold the tolerance with K, friction, c, m scaled +-this"
    )
    s.add_argument(
        "--best-effort",
        action="store_true",
        help="below the dead band: optimise for the smallest tolerance it allows, and write",
    )
    s.add_argument("--out", default=None, help="the optimised program (only F words changed)")
    s.add_argument("--plot", default=None, help="PNG: path by new feed, error before and after")
    common(s)
    s.set_defaults(func=cmd_optimize)
