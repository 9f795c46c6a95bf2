"""NI TDMS recordings (npTDMS).

Sample interval from ``wf_increment``, unit from ``unit_string``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import RecordingError
from .base import Recording, checked, time_base

__all__ = ["read_tdms", "write_tdms"]


def read_tdms(path: Path, *, fs: float | None = None) -> Recording:
    """Read a TDMS file; channel names clash across groups become ``group/channel``."""
    from nptdms import TdmsFile

    src = str(path)
    with open(path, "rb") as fh:
        if fh.read(4) != b"TDSm":
            raise RecordingError(f"{src}: not a readable TDMS file (no TDSm lead-in).")
    try:
        f = TdmsFile.read(path)
    except Exception as exc:
        raise RecordingError(f"{src}: not a readable TDMS file ({type(exc).__name__}).") from None
    chans: dict[str, NDArray[np.float64]] = {}
    units: dict[str, str] = {}
    dt = None
    for g in f.groups():
        for c in g.channels():
            raw = np.asarray(c[:])
            if not (np.issubdtype(raw.dtype, np.number) or raw.dtype == np.bool_):
                what = "text" if raw.dtype.kind in "OUS" else str(raw.dtype)
                raise RecordingError(f"{src}: channel {c.name!r} holds {what}, not samples.")
            if np.iscomplexobj(raw):
                raise RecordingError(f"{src}: channel {c.name!r} is complex, not a time signal.")
            x = raw.astype(np.float64, copy=False)  # no copy when stored as float64
            key = c.name if c.name not in chans else f"{g.name}/{c.name}"
            chans[key] = x
            units[key] = str(c.properties.get("unit_string", "")).strip()
            inc = c.properties.get("wf_increment")
            if inc is not None:
                if dt is not None and not math.isclose(float(inc), dt, rel_tol=1e-9):
                    raise RecordingError(f"{src}: channels have different sample intervals.")
                dt = float(inc)
    if not chans:
        raise RecordingError(f"{src}: the TDMS file holds no channel.")
    n = {x.size for x in chans.values()}
    if len(n) != 1:
        raise RecordingError(f"{src}: channels have different lengths {sorted(n)} (truncated?).")
    size = n.pop()
    del f  # the arrays kept are the file's own buffers; nothing else of it is needed
    t = np.arange(size, dtype=np.float64) * dt if dt else time_base(src, size, fs, "wf_increment")
    return checked(src, t, chans, units, time_checked=True)


def write_tdms(rec: Recording, path: Path) -> bytes:
    """The bytes of ``rec`` as a one-segment TDMS file (group ``recording``)."""
    import io

    from nptdms import ChannelObject, TdmsWriter

    dt = float(rec.t[1] - rec.t[0])
    b = io.BytesIO()
    with TdmsWriter(b) as wr:
        wr.write_segment(
            [
                ChannelObject(
                    "recording",
                    k,
                    v,
                    properties={
                        "wf_increment": dt,
                        "wf_start_offset": float(rec.t[0]),
                        "unit_string": rec.units.get(k, ""),
                    },
                )
                for k, v in rec.channels.items()
            ]
        )
    return b.getvalue()
