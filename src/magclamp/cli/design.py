"""``magclamp design SPEC.toml``: which magnets and pad follow this program on every panel."""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

from ..errors import InputError
from ._util import common, table, to_json

#: The best design's variables as the text shows them: (key, label, scale, unit).
SHOWN = (
    ("grade", "grade", None, ""),
    ("diameter", "magnet diameter", 1e3, "mm"),
    ("height", "magnet height", 1e3, "mm"),
    ("per_set", "magnets per set (3 sets)", None, ""),
    ("set_radius", "set radius", 1e3, "mm"),
    ("pad_radius", "pad radius", 1e3, "mm"),
    ("friction_coefficient", "friction coefficient", None, ""),
    ("mass", "slave mass", None, "kg"),
    ("attraction", "attraction on the panel (largest)", None, "N"),
    ("worst_error", "worst error", 1e3, "mm"),
    ("certified_margin", "certified margin (tolerance / worst error)", None, ""),
)


def _write(ds: Any, out: Path) -> None:
    """The dataset to ``out`` (.zarr folder or .nc file), never half written."""
    from ..atomic import write_atomic

    if out.suffix == ".nc":
        write_atomic(out, ds.to_netcdf())
        return
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent or Path(".")))
    try:
        ds.to_zarr(tmp / "d.zarr", mode="w", zarr_format=2)  # its strings are v2 dtypes
        if out.exists():
            shutil.rmtree(out)
        os.replace(tmp / "d.zarr", out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _figure(res: Any, title: str) -> Any:
    from matplotlib.figure import Figure

    from ..design import layout_of, slave_mass
    from ..planar import PlanarParameters
    from ..toolpath import follow
    from ..toolpath.plotting import error_envelope, natural_period
    from ..toolpath.sources import read_path

    spec = res.spec
    fig = Figure(figsize=(11, 4.5), layout="constrained")
    ax_f, ax_e = fig.subplots(1, 2)
    pts = [d for d in res.designs if d["feasible"]]
    ax_f.plot([d["mass"] for d in res.designs], [min(d["margin"], 5) for d in res.designs],
              ".", color="0.7", label="evaluated")  # fmt: skip
    ax_f.plot([d["mass"] for d in pts], [d["margin"] for d in pts], ".", color="C0",
              label="feasible")  # fmt: skip
    ax_f.plot([d["mass"] for d in res.front], [d["certified_margin"] for d in res.front],
              "o-", color="C3", label="front (certified)")  # fmt: skip
    ax_f.plot(res.paper["mass"], min(res.paper["margin"], 5), "s", color="k",
              label="the paper's clamp")  # fmt: skip
    ax_f.axhline(1.0, color="C3", ls=":", lw=0.8)
    ax_f.set_xlabel("slave mass (kg)")
    ax_f.set_ylabel("margin: tolerance / worst error")
    ax_f.legend(fontsize=8, loc="best", framealpha=0.9)
    ax_f.set_title(title, fontsize=10)
    best = res.best or res.closest
    x = {k: best[k] for k in spec.variables}
    prog = read_path(spec.program, feed=spec.feed, dialect=spec.dialect)
    mass = slave_mass(x, spec)
    for panel, color in ((spec.panels[0], "C0"), (spec.panels[1], "C3")):
        p = PlanarParameters.from_magnets(
            layout_of(x), panel + spec.pad_thickness, inertia=0.5 * mass * x["pad_radius"] ** 2,
            mass=mass, friction_coefficient=x["friction_coefficient"], wrench="linear",
            contact_radius=x["pad_radius"],
        )  # fmt: skip
        r = follow(prog, p, feed=spec.feed, acceleration=spec.acceleration)
        s, env = error_envelope(r, natural_period(p))
        ax_e.plot(s, env, color=color, lw=1.0, label=f"{panel * 1e3:g} mm panel")
    ax_e.axhline(spec.tolerance * 1e3, color="C3", ls=":", lw=1.0, label="tolerance")
    ax_e.set_xlabel("distance along the program (mm)")
    ax_e.set_ylabel("largest error within a period (mm)")
    ax_e.legend(fontsize=8, loc="lower right", framealpha=0.9)
    ax_e.set_title("the best design at the thinnest and thickest panel", fontsize=10)
    return fig


def cmd_design(a: argparse.Namespace) -> str:
    """Run ``magclamp design``."""
    from ..design import read_design_spec, search

    out = Path(a.out)
    if out.suffix not in (".zarr", ".nc"):
        raise InputError(f"--out {out}: a .zarr folder or a .nc file.")
    log = out.with_name(out.name + ".log.jsonl")
    if (out.exists() or log.exists()) and not a.resume:
        raise InputError(f"--out {out}: exists; resume it (--resume) or choose another name.")
    if a.workers < 1:
        raise InputError(f"--workers must be >= 1; got {a.workers}.")
    try:
        import xarray  # noqa: F401
    except ImportError:
        raise InputError(
            "design output needs xarray: pip install 'magclamp[distributed]'."
        ) from None
    spec = read_design_spec(a.spec)
    res = search(spec, engine=a.engine, workers=a.workers, log=log, progress=not a.quiet)
    _write(res.to_dataset(), out)
    if a.plot is not None:
        from ..atomic import write_atomic
        from ..report.figures import png_bytes

        write_atomic(Path(a.plot), png_bytes(_figure(res, Path(a.spec).name)))
    d = res.as_dict()
    if a.json:
        return to_json(d)
    best = res.best or res.closest
    rows: list[tuple[str, Any, str]] = [
        ("verdict", "feasible" if res.best else "nothing meets the constraints", ""),
        ("evaluated", d["evaluations"], "designs"),
        ("feasible", d["feasible"], "designs"),
        ("front (certified)", len(res.front), "designs"),
    ]
    rows.append(("best" if res.best else "closest", "", ""))
    for key, name, scale, unit in SHOWN:
        if key in best:
            v = best[key]
            rows.append((f"  {name}", v * scale if scale else v, unit))
    if not res.best:
        rows.append(("  what limits it", best.get("limits", ""), ""))
    paper = res.paper
    verdict = "feasible" if paper["feasible"] else f"infeasible: {paper['limits']}"
    rows.append(("the paper's clamp (9 + 9 N42, 12.7 mm)", verdict, ""))
    rows.append(("converged", d["converged"], ""))
    for n in d["notes"]:
        rows.append(("note", n, ""))
    rows.append(("written", str(out), ""))
    return table(rows)


def register(sub: Any) -> None:
    """Add ``design`` to the ``magclamp`` subparsers."""
    s = sub.add_parser("design", help="which magnets and pad follow the program on every panel")
    s.add_argument("spec", help="a design spec (TOML; see examples/design.toml)")
    s.add_argument("--out", required=True, help="every design: a .zarr folder or a .nc file")
    s.add_argument("--engine", default="processes", choices=["processes", "serial"])
    s.add_argument("--workers", type=int, default=2, help="processes")
    s.add_argument("--resume", action="store_true", help="continue a search from its log")
    s.add_argument("--plot", default=None, help="PNG: the front, the best design's error")
    common(s)
    s.set_defaults(func=cmd_design)
