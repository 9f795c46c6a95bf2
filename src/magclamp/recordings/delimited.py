"""CSV recordings: a header row, a ``time`` column in s (or ``fs`` given), one column a channel.

Headers are ``name``, ``name [unit]`` or ``name (unit)``; errors name the line and the
column. A byte-order mark is dropped; a file whose header is separated by semicolons (or
tabs) is read with the comma as its decimal mark, as European spreadsheets write it.

The file is read in blocks of lines, each parsed by numpy's C reader straight into one
array per column, so a gigabyte of text needs little more memory than its samples; a
block the fast reader cannot take is read again cell by cell, to name the line at fault.
"""

from __future__ import annotations

import csv
import io
import math
import os
import re
import warnings
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import RecordingError
from .base import Recording, checked, time_base, time_factor

__all__ = ["read_csv", "write_csv"]

_HEAD = re.compile(r"^\s*(?P<name>[^\[\]()]+?)\s*(\[(?P<unit>[^\]]*)\]|\((?P<punit>[^)]*)\))?\s*$")
#: Characters of text parsed at once: a few MB keeps the reader's own memory small.
BLOCK_CHARS = 1 << 22


class _Columns:
    """One growing float64 array per column; grown in place, trimmed at the end."""

    def __init__(self, ncols: int, capacity: int) -> None:
        self.data = [np.empty(max(capacity, 16)) for _ in range(ncols)]
        self.n = 0

    def append(self, block: NDArray[np.float64]) -> None:
        need = self.n + block.shape[0]
        if need > self.data[0].size:
            cap = max(need, int(self.data[0].size * 1.25))
            for col in self.data:  # one column at a time: the peak is one column more
                col.resize(cap, refcheck=False)
        for j, col in enumerate(self.data):
            col[self.n : need] = block[:, j]
        self.n = need

    def finish(self) -> list[NDArray[np.float64]]:
        for col in self.data:
            col.resize(self.n, refcheck=False)
        return self.data


def _split(lines: list[str], delim: str | None) -> list[list[str]]:
    """Cells of each line: the csv module's, or runs of white space (``delim`` None)."""
    if delim is None:
        return [ln.split() for ln in lines]
    return list(csv.reader(lines, delimiter=delim))


def _cells(
    src: str, lines: list[str], first: int, names: list[str], delim: str | None
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A block read cell by cell: its values and line numbers, or the error at fault."""
    rows, where = [], []
    for k, r in enumerate(_split(lines, delim)):
        if not any(c.strip() for c in r):
            continue  # a blank line, or one of empty cells
        line = first + k
        if len(r) != len(names):
            raise RecordingError(f"{src}: row {line} has {len(r)} cells, the header {len(names)}.")
        vals = []
        for j, c in enumerate(r):
            try:
                v = float(c)
            except ValueError:
                raise RecordingError(
                    f"{src}: row {line}, column {names[j]!r}: {c!r} is not a number."
                ) from None
            if not math.isfinite(v):
                raise RecordingError(
                    f"{src}: row {line}, column {names[j]!r}: {c!r} is not finite."
                )
            vals.append(v)
        rows.append(vals)
        where.append(line)
    return np.array(rows, dtype=float).reshape(-1, len(names)), np.array(where, dtype=np.int64)


def _fast(lines: list[str], delim: str | None, ncols: int) -> NDArray[np.float64] | None:
    """A block by numpy's C reader, or None when it needs the careful reader."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "input contained no data": a blank block
            arr = np.loadtxt(lines, delimiter=delim, ndmin=2, comments=None, quotechar='"')
    except ValueError:
        return None
    if arr.size == 0:
        return None
    if arr.shape[1] != ncols or not np.isfinite(arr).all():
        return None
    return arr


def read_csv(
    path: Path, *, fs: float | None = None, progress: bool = False, time: str | None = None
) -> Recording:
    """Read a CSV recording (see the module docstring); errors name the row and column.

    Parameters
    ----------
    path : Path
        The file.
    fs : float, optional
        Sample rate in Hz, when the file has no time column.
    progress : bool
        A progress bar (tqdm) on stderr while the file is read.
    time : str, optional
        The name of the time column (default ``time``); its header unit is honoured.
    """
    src = str(path)
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:  # a BOM is dropped
            return _read(fh, src, fs, progress, time)
    except FileNotFoundError:
        raise RecordingError(f"{src}: no such file.") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{src}: cannot read as CSV text ({exc}).") from None


def _layout(first: str, sample: str) -> tuple[str | None, bool, list[str]]:
    """The delimiter (None: white space), whether a comma is the decimal mark, the header.

    ``first`` is the header line, ``sample`` the first data line.
    """
    # a semicolon or tab between header cells: the European layout, where a comma is the
    # decimal mark
    sep = ";" if first.count(";") > first.count(",") else "\t" if "\t" in first else ","
    if not (first.lstrip().startswith("#") or (sample and sep not in sample)):
        return sep, sep != ",", next(csv.reader([first], delimiter=sep))
    # a text export (numpy.savetxt, a logger's .txt): a commented header and columns apart
    # by white space, or by whichever delimiter the data lines show
    head = first.lstrip().lstrip("#")
    delim = next((d for d in ("\t", ";", ",") if d in sample), None)
    if delim is not None and delim in head:
        cells = next(csv.reader([head], delimiter=delim))
    else:  # the header's names apart by commas or wide gaps, or by any white space
        cells = re.split(r",|\s{2,}|\t" if "," in head else r"\s+", head)
    return delim, delim is None and "," in sample, [c.strip() for c in cells if c.strip()]


def _names(src: str, header: list[str]) -> tuple[list[str], dict[str, str]]:
    """The columns' names and units from the header cells (``name [unit]``, ``name (unit)``)."""
    names, units = [], {}
    for h in header:
        m = _HEAD.match(h)
        if not m:
            raise RecordingError(f"{src}: cannot read header cell {h!r}.")
        names.append(m["name"])
        units[m["name"]] = (m["unit"] or m["punit"] or "").strip()
    if not names:  # a "#" alone: a comment with no column names
        raise RecordingError(f"{src}: the header names no column.")
    if len(set(names)) != len(names):
        raise RecordingError(f"{src}: header row must name every column once; got {names}.")
    return names, units


def _read(
    fh: io.TextIOWrapper, src: str, fs: float | None, progress: bool, time: str | None
) -> Recording:
    size = os.fstat(fh.fileno()).st_size
    line_no, first = 0, ""
    for first in fh:  # the header: the first line that is not blank
        line_no += 1
        if first.strip(", ;\t\r\n"):
            break
    else:
        raise RecordingError(f"{src}: empty file.")
    pending = fh.readlines(BLOCK_CHARS)  # the first block: its data lines settle the layout
    sample = next((ln for ln in pending if ln.strip()), "")
    delim, comma_decimal, header = _layout(first, sample)
    names, units = _names(src, header)
    tname = "time" if time is None else time
    if time is not None and time not in names:
        raise RecordingError(f"{src}: no time column {time!r}; it holds {', '.join(names)}.")
    has_time = tname in names
    it = names.index(tname) if has_time else -1
    cols: _Columns | None = None
    last_t = -math.inf
    from ..parallel import progress_bar

    with progress_bar(
        total=size,
        unit="B",
        unit_scale=True,
        desc=Path(src).name[:30],
        disable=not progress,
        leave=False,
    ) as bar:
        while True:
            lines, pending = (pending or fh.readlines(BLOCK_CHARS)), []
            if not lines:
                break
            done = fh.buffer.tell()  # type: ignore[attr-defined]  # bytes read so far, O(1)
            bar.update(done - bar.n)
            start = line_no + 1
            line_no += len(lines)
            if comma_decimal:
                lines = [ln.replace(",", ".") for ln in lines]
            arr = _fast(lines, delim, len(names))
            where = None
            if arr is None:
                arr, where = _cells(src, lines, start, names, delim)
            if has_time and arr.shape[0]:
                tt = arr[:, it]
                bad = np.flatnonzero(~(np.diff(np.r_[last_t, tt]) > 0))
                if bad.size:
                    if where is None:
                        arr, where = _cells(src, lines, start, names, delim)
                    raise RecordingError(
                        f"{src}: time not strictly increasing at row {int(where[bad[0]])}."
                    )
                last_t = float(tt[-1])
            if cols is None:  # the capacity from the first block's line length
                per_line = max(1.0, done / max(line_no, 1))
                cols = _Columns(len(names), int(size / per_line * 1.05) + 16)
            cols.append(arr)
    data = cols.finish() if cols is not None else [np.empty(0) for _ in names]
    n = data[0].size
    if n < 2:
        raise RecordingError(f"{src}: needs at least 2 samples; got {n}.")
    chans = dict(zip(names, data, strict=True))
    if has_time:
        t = chans.pop(tname)
        factor = time_factor(src, units.get(tname, ""))
        if factor != 1.0:
            t *= factor
    else:
        t = time_base(src, n, fs, "'time' column")
    units.pop(tname, None)
    return checked(src, t, chans, units, time_checked=True)  # rows checked above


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
