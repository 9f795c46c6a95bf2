"""Recordings: sampled channels with a time base, and their readers.

CSV: a header row, a ``time`` column in s (or a sample rate given instead) and one
column per channel, chosen by name. Further formats (NI TDMS, UFF 58, MATLAB) come
with the identification tools.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .errors import RecordingError

if TYPE_CHECKING:
    from .motions import MasterMotion

__all__ = ["Recording", "read_csv", "read_csv_channel"]


@dataclass(frozen=True)
class Recording:
    """Channels sampled on one time base.

    Attributes
    ----------
    t : ndarray
        Sample times in s, strictly increasing.
    channels : dict of str to ndarray
        Samples of each channel, in the units the file declares (SI if none).
    source : str
        Where it was read from.
    """

    t: NDArray[np.float64]
    channels: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    source: str = ""

    def channel(self, name: str | None) -> tuple[str, NDArray[np.float64]]:
        """Return ``(name, samples)`` of a channel; ``None`` picks the only channel."""
        if name is None:
            if len(self.channels) != 1:
                raise RecordingError(
                    f"{self.source}: choose a channel with --channel; it holds "
                    f"{', '.join(self.channels) or 'none'}."
                )
            name = next(iter(self.channels))
        if name not in self.channels:
            raise RecordingError(
                f"{self.source}: no channel {name!r}; it holds {', '.join(self.channels)}."
            )
        return name, self.channels[name]


def read_csv(path: Path, *, fs: float | None = None) -> Recording:
    """Read a CSV recording.

    Parameters
    ----------
    path : Path
        File with a header row; a ``time`` column in s unless ``fs`` is given.
    fs : float, optional
        Sample rate in Hz when the file has no ``time`` column.

    Returns
    -------
    Recording

    Raises
    ------
    RecordingError
        Empty or unreadable file, non-numeric or non-finite cell (with its row), no time
        base, time not strictly increasing, fewer than two samples.
    """
    src = str(path)
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except FileNotFoundError:
        raise RecordingError(f"{src}: no such file.") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{src}: cannot read as CSV text ({exc}).") from None
    rows = [r for r in rows if any(c.strip() for c in r)]
    if not rows:
        raise RecordingError(f"{src}: empty file.")
    head = [h.strip() for h in rows[0]]
    if len(set(head)) != len(head) or any(not h for h in head):
        raise RecordingError(f"{src}: header row must name every column once; got {head}.")
    data = np.empty((len(rows) - 1, len(head)))
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != len(head):
            raise RecordingError(f"{src}: row {i} has {len(r)} cells, the header {len(head)}.")
        for j, c in enumerate(r):
            try:
                v = float(c)
            except ValueError:
                raise RecordingError(f"{src}: row {i}, column {head[j]!r}: {c!r} is not a "
                                     "number.") from None
            if not math.isfinite(v):
                raise RecordingError(f"{src}: row {i}, column {head[j]!r}: {c!r} is not finite.")
            data[i - 2, j] = v
    if data.shape[0] < 2:
        raise RecordingError(f"{src}: needs at least 2 samples; got {data.shape[0]}.")
    cols = {h: data[:, j].copy() for j, h in enumerate(head)}
    if "time" in cols:
        t = cols.pop("time")
        bad = np.flatnonzero(~(np.diff(t) > 0))
        if bad.size:
            raise RecordingError(f"{src}: time not strictly increasing at row {int(bad[0]) + 3}.")
    elif fs is not None:
        t = np.arange(data.shape[0]) / fs
    else:
        raise RecordingError(f"{src}: no 'time' column; give the sample rate with --fs.")
    if not cols:
        raise RecordingError(f"{src}: no channel besides time.")
    return Recording(t, cols, src)


def read_csv_channel(path: Path, channel: str | None, *, fs: float | None = None) -> MasterMotion:
    """Read one channel of a CSV file as a master motion (displacement in m)."""
    from .motions import MasterMotion

    rec = read_csv(path, fs=fs)
    name, x = rec.channel(channel)
    return MasterMotion(rec.t, x, f"{rec.source}, channel {name}")
