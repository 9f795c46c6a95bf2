"""CSV recordings: a header row, a ``time`` column in s (or ``fs`` given), one column a channel.

Headers are ``name``, ``name [unit]`` or ``name (unit)``; errors name the row and the
column. A byte-order mark is dropped; a file whose header is separated by semicolons (or
tabs) is read with the comma as its decimal mark, as European spreadsheets write it.
"""

from __future__ import annotations

import csv
import io
import math
import re
from pathlib import Path

import numpy as np

from ..errors import RecordingError
from .base import Recording, checked, time_base, time_factor

__all__ = ["read_csv", "write_csv"]

_HEAD = re.compile(r"^\s*(?P<name>[^\[\]()]+?)\s*(\[(?P<unit>[^\]]*)\]|\((?P<punit>[^)]*)\))?\s*$")


def read_csv(path: Path, *, fs: float | None = None) -> Recording:
    """Read a CSV recording (see the module docstring); errors name the row and column."""
    src = str(path)
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:  # a BOM is dropped
            text = fh.read()
        first = text.split("\n", 1)[0]
        # a semicolon or tab between header cells: the European layout, where a comma is
        # the decimal mark
        delim = ";" if first.count(";") > first.count(",") else "\t" if "\t" in first else ","
        rows = list(csv.reader(io.StringIO(text), delimiter=delim))
        if delim != ",":
            rows = [rows[0]] + [[c.replace(",", ".") for c in r] for r in rows[1:]]
    except FileNotFoundError:
        raise RecordingError(f"{src}: no such file.") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{src}: cannot read as CSV text ({exc}).") from None
    rows = [r for r in rows if any(c.strip() for c in r)]
    if not rows:
        raise RecordingError(f"{src}: empty file.")
    names, units = [], {}
    for h in rows[0]:
        m = _HEAD.match(h)
        if not m:
            raise RecordingError(f"{src}: cannot read header cell {h!r}.")
        names.append(m["name"])
        units[m["name"]] = (m["unit"] or m["punit"] or "").strip()
    if len(set(names)) != len(names):
        raise RecordingError(f"{src}: header row must name every column once; got {names}.")
    data = np.empty((len(rows) - 1, len(names)))
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != len(names):
            raise RecordingError(f"{src}: row {i} has {len(r)} cells, the header {len(names)}.")
        for j, c in enumerate(r):
            try:
                v = float(c)
            except ValueError:
                raise RecordingError(
                    f"{src}: row {i}, column {names[j]!r}: {c!r} is not a number."
                ) from None
            if not math.isfinite(v):
                raise RecordingError(f"{src}: row {i}, column {names[j]!r}: {c!r} is not finite.")
            data[i - 2, j] = v
    if data.shape[0] < 2:
        raise RecordingError(f"{src}: needs at least 2 samples; got {data.shape[0]}.")
    cols = {h: data[:, j].copy() for j, h in enumerate(names)}
    if "time" in cols:
        t = cols.pop("time") * time_factor(src, units.get("time", ""))
        bad = np.flatnonzero(~(np.diff(t) > 0))
        if bad.size:
            raise RecordingError(f"{src}: time not strictly increasing at row {int(bad[0]) + 3}.")
    else:
        t = time_base(src, data.shape[0], fs, "'time' column")
    units.pop("time", None)
    return checked(src, t, cols, units, time_checked=True)  # rows checked above


def write_csv(rec: Recording, path: Path) -> bytes:
    """The bytes of ``rec`` as CSV (``time`` and ``name [unit]`` headers)."""
    names = list(rec.channels)
    head = ",".join(["time"] + [f"{k} [{rec.units[k]}]" if rec.units.get(k) else k for k in names])
    buf = io.StringIO()
    np.savetxt(
        buf,
        np.column_stack([rec.t] + [rec.channels[k] for k in names]),
        delimiter=",",
        header=head,
        comments="",
        fmt="%.9g",
    )
    return buf.getvalue().encode()
