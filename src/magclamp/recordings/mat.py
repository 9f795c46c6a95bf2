"""MATLAB recordings (scipy.io): variables by name, time from ``time``/``t`` or ``fs``/``Fs``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import RecordingError
from .base import Recording, checked, time_base

__all__ = ["read_mat", "write_mat"]


def _time_key(src: str, arrays: dict[str, np.ndarray], time: str | None) -> str | None:
    """The time vector: named, called time/t, or the one strictly increasing vector."""
    if time is not None:
        if time not in arrays:
            raise RecordingError(f"{src}: no vector {time!r}; it holds {', '.join(arrays)}.")
        return time
    for k in arrays:
        if k.lower() in ("time", "t", "times", "timestamp", "time_s"):
            return k
    sizes = {v.size for v in arrays.values()}
    rising = [
        k
        for k, v in arrays.items()
        if len(sizes) == 1 and v.size > 2 and bool(np.all(np.diff(v) > 0))
    ]
    return rising[0] if len(rising) == 1 else None


def read_mat(path: Path, *, fs: float | None = None, time: str | None = None) -> Recording:
    """Read the numeric vectors of a MAT file as channels.

    The time vector is ``time`` when given, else one called ``time`` or ``t`` (any
    case), else the one strictly increasing vector; without one, ``fs`` (a variable or
    the argument) gives the time base. Complex data is refused, not cut to its real part.
    """
    from scipy import io

    src = str(path)
    try:
        d = io.loadmat(path, squeeze_me=True)
    except Exception as exc:
        raise RecordingError(
            f"{src}: not a readable MATLAB file ({type(exc).__name__})."
        ) from None
    arrays = {k: np.asarray(v) for k, v in d.items() if not k.startswith("__")}
    rate = fs
    for k in ("fs", "Fs", "FS"):
        if k in arrays:
            v = arrays.pop(k)
            if v.ndim != 0 or not np.issubdtype(v.dtype, np.number) or np.iscomplexobj(v):
                raise RecordingError(f"{src}: '{k}' must be one real number (the sample rate).")
            rate = float(v)
            if not (math.isfinite(rate) and rate > 0):
                raise RecordingError(f"{src}: '{k}' must be a finite rate > 0; got {rate!r}.")
    numeric = {
        k: v
        for k, v in arrays.items()
        if v.ndim == 1 and v.size > 1 and np.issubdtype(v.dtype, np.number)
    }
    for k, v in numeric.items():
        if np.iscomplexobj(v):
            raise RecordingError(f"{src}: variable {k!r} is complex; magclamp reads real signals.")
    tkey = _time_key(src, numeric, time)
    chans = {k: v.astype(float) for k, v in numeric.items() if k != tkey}
    if tkey is not None:
        t = numeric[tkey].astype(float).ravel()
    else:
        size = max((v.size for v in chans.values()), default=0)
        t = time_base(src, size, rate, "'time' variable or 'fs'")
    return checked(src, t, chans, dict.fromkeys(chans, ""))


def write_mat(rec: Recording, path: Path) -> bytes:
    """The bytes of ``rec`` as a MAT file: ``time`` and one vector per channel."""
    import io as _io

    from scipy import io

    buf = _io.BytesIO()
    io.savemat(buf, {"time": rec.t, **rec.channels})
    return buf.getvalue()
