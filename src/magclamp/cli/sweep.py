"""``magclamp sweep SPEC.toml --out RESULT`` and ``magclamp sweep plot RESULT``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..errors import InputError
from ._util import Parser, check_outputs, common, to_json

USAGE = (
    "magclamp sweep SPEC.toml --out RESULT.zarr|RESULT.nc [--engine serial|processes|dask] "
    "[--workers N] [--scheduler tcp://HOST:PORT] [--resume] [--quiet] [--json]\n"
    "       magclamp sweep plot RESULT --x KEY [--y KEY] --metric NAME --out FIG.png "
    "[--at KEY=VALUE ...]"
)


def _run_parser() -> Parser:
    p = Parser(prog="magclamp sweep", description="run a design sweep or Monte Carlo study")
    p.add_argument("spec", help="the sweep specification (TOML)")
    p.add_argument("--out", required=True, help="RESULT.zarr (resumable) or RESULT.nc")
    p.add_argument("--engine", default="processes", choices=["serial", "processes", "dask"])
    p.add_argument("--workers", default=None, help="processes or Dask workers (default: cores)")
    p.add_argument("--scheduler", default=None, help="a running Dask scheduler, tcp://HOST:PORT")
    p.add_argument("--resume", action="store_true", help="continue an interrupted zarr sweep")
    common(p)
    return p


def _plot_parser() -> Parser:
    p = Parser(prog="magclamp sweep plot", description="maps and curves of a sweep's metric")
    p.add_argument("result", help="RESULT.zarr or RESULT.nc")
    p.add_argument("--x", required=True, help="dimension along x")
    p.add_argument("--y", default=None, help="dimension along y (a map); without: curves")
    p.add_argument("--metric", required=True, help="data variable to draw")
    p.add_argument("--at", action="append", default=[], help="KEY=VALUE for other dimensions")
    p.add_argument("--out", required=True, help="PNG file")
    common(p)
    return p


def cmd_sweep(a: argparse.Namespace) -> str:
    """Run ``magclamp sweep`` (or ``sweep plot``)."""
    argv = list(a.rest)
    if a.help_sweep and not argv:
        return _run_parser().format_help() + "\n" + _plot_parser().format_help()
    if argv and argv[0] == "plot":
        b = _plot_parser().parse_args(argv[1:])
        check_outputs(b)  # the sub-command's own --out: not the result, not a folder
        return _plot(b)
    b = _run_parser().parse_args(argv)
    _check_store(b)
    return _run(b)


def _check_store(a: argparse.Namespace) -> None:
    """The sweep's --out is a store (a .zarr folder) or a .nc file, never the spec."""
    import os

    out, spec = Path(a.out), Path(a.spec)
    if not str(a.out).strip():
        raise InputError("--out: an empty file name.")
    if spec.exists() and os.path.realpath(out) == os.path.realpath(spec):
        raise InputError(f"--out {out}: is the spec; it would be overwritten.")


def _workers(text: str | None) -> int | None:
    if text is None:
        return None
    try:
        n = int(text)
    except ValueError:
        raise InputError(f"--workers: a whole number >= 1; got {text!r}.") from None
    if n < 1:
        raise InputError(f"--workers: a whole number >= 1; got {text!r}.")
    return n


def _run(a: argparse.Namespace) -> str:
    from ..sweep import read_spec, run

    spec = read_spec(a.spec)
    res = run(
        spec,
        engine=a.engine,
        workers=_workers(a.workers),
        scheduler=a.scheduler,
        out=a.out,
        resume=a.resume,
        progress=False if a.quiet else None,
    )
    d = res.as_dict()
    d.pop("done")
    if a.json:
        return to_json({"out": a.out, **d})
    head, *rows = str(res.summary()).splitlines()  # then each metric's range, readable
    return "\n".join([f"{head} written to {a.out}", *rows])


def _plot(a: argparse.Namespace) -> str:
    from ..atomic import write_atomic
    from ..report.figures import png_bytes, sweep_figure
    from ..sweep import load

    res = load(Path(a.result))
    at = {}
    for item in a.at:
        key, sep, val = item.partition("=")
        if not sep:
            raise InputError(f"--at: expected KEY=VALUE with KEY a dimension; got {item!r}.")
        try:
            at[key] = float(val)
        except ValueError:
            raise InputError(f"--at {item}: the value must be a number in SI.") from None
    try:
        da, x, y = res.select(a.metric, a.x, a.y, at)
    except InputError as exc:  # the library names its parameters; this command, its flags
        text = str(exc)
        for name in ("metric", "x", "y", "at"):
            text = text.replace(f"`{name}`", f"--{name}")
        raise InputError(text) from None
    out = Path(a.out)
    write_atomic(out, png_bytes(sweep_figure(da, x, y)))
    return to_json({"plot": str(out)}) if a.json else f"figure written to {out}"


def register(sub: Any) -> None:
    """Add ``sweep`` to the ``magclamp`` subparsers."""
    s = sub.add_parser(
        "sweep",
        help="design sweeps and Monte Carlo (serial, processes, Dask); `sweep plot` draws them",
        usage=USAGE,
        add_help=False,
    )
    s.add_argument("-h", "--help", action="store_true", dest="help_sweep")
    s.add_argument("rest", nargs=argparse.REMAINDER)
    s.set_defaults(func=cmd_sweep)
