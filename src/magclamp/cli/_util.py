"""Shared pieces of the command line: the parser class, parameters, tables."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn

from ..errors import InputError
from ..units import parse_quantity

METHOD_CHOICES = ("auto", "all", "nls", "logdec", "hilbert", "paper", "frf", "decay-fit")


class UsageError(Exception):
    """Bad command line (argparse's complaint, made one line)."""


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose complaints become :class:`UsageError` (exit 2, one line)."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{self.prog}: {message}")


def params_args(p: argparse.ArgumentParser, *, required: bool = True) -> None:
    """``--mass --stiffness --damping --friction --static-friction``.

    With ``required=False`` the first three may be left out; :func:`params_from` then
    names the missing ones.
    """
    p.add_argument("--mass", required=required, help="slave mass (kg, or e.g. 670g)")
    p.add_argument("--stiffness", required=required, help="lateral magnetic stiffness (N/m)")
    p.add_argument("--damping", required=required, help="viscous damping (N s/m)")
    p.add_argument("--friction", default="0", help="kinetic friction force F_k (N)")
    p.add_argument("--static-friction", default=None, help="static friction F_s >= F_k (N)")


def params_from(a: argparse.Namespace) -> Any:
    from ..parameters import ClampParameters

    missing = [o for o in ("mass", "stiffness", "damping") if getattr(a, o) is None]
    if missing:
        raise InputError("the 1-D model needs " + ", ".join(f"--{m}" for m in missing) + ".")
    fs = (
        None
        if a.static_friction is None
        else parse_quantity(a.static_friction, "force", "--static-friction")
    )
    return ClampParameters(
        mass=parse_quantity(a.mass, "mass", "--mass"),
        stiffness=parse_quantity(a.stiffness, "stiffness", "--stiffness"),
        damping=parse_quantity(a.damping, "damping", "--damping"),
        friction_force=parse_quantity(a.friction, "force", "--friction"),
        static_friction_force=fs,
    )


def common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--debug", action="store_true", help="show tracebacks")


def fmt(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return "inf" if math.isinf(v) else f"{v:.6g}"
    return str(v)


def table(rows: Sequence[tuple[str, Any, str]]) -> str:
    w = max(len(r[0]) for r in rows)
    return "\n".join(f"{k:<{w}}  {fmt(v)} {u}".rstrip() for k, v, u in rows)


def grid_table(title: str, head: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    cells = [list(head)] + [[fmt(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(head))]
    lines = [title] + [
        "  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in cells
    ]
    return "\n".join(lines)


def quantity_list(text: str, kind: str, name: str) -> list[float]:
    items = [x for x in text.split(",") if x.strip()]
    if not items:
        raise InputError(f"{name} needs at least one value.")
    return [parse_quantity(x, kind, name) for x in items]


def sensitivities(a: argparse.Namespace) -> tuple[float | None, float | None]:
    from ..recordings import parse_sensitivity

    s = None if a.sensitivity is None else parse_sensitivity(a.sensitivity, "acceleration")
    h = (
        None
        if a.hammer_sensitivity is None
        else parse_sensitivity(a.hammer_sensitivity, "force", "--hammer-sensitivity")
    )
    return s, h


def progress(items: list[Path], quiet: bool) -> Iterator[Path]:
    show = not quiet and sys.stderr.isatty()
    for i, item in enumerate(items, 1):
        if show:
            bar = "#" * (30 * i // len(items))
            print(
                f"\r[{bar:<30}] {i}/{len(items)} {item.name[:30]:<30}",
                end="",
                file=sys.stderr,
                flush=True,
            )
        yield item
    if show:
        print(file=sys.stderr)
