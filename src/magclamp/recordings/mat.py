"""MATLAB recordings (scipy.io): variables by name, time from ``time``/``t`` or ``fs``/``Fs``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import RecordingError
from .base import Recording, checked, time_base

__all__ = ["read_mat", "write_mat"]


def read_mat(path: Path, *, fs: float | None = None) -> Recording:
    """Read the numeric vectors of a MAT file as channels."""
    from scipy import io

    src = str(path)
    try:
        d = io.loadmat(path, squeeze_me=True)
    except Exception as exc:
        raise RecordingError(
            f"{src}: not a readable MATLAB file ({type(exc).__name__})."
        ) from None
    arrays = {k: np.asarray(v) for k, v in d.items() if not k.startswith("__")}
    rate = next((float(arrays.pop(k)) for k in ("fs", "Fs") if k in arrays), fs)
    tkey = next((k for k in ("time", "t") if k in arrays), None)
    chans = {
        k: v.astype(float)
        for k, v in arrays.items()
        if k != tkey and v.ndim == 1 and v.size > 1 and np.issubdtype(v.dtype, np.number)
    }
    if tkey is not None:
        t = arrays[tkey].astype(float).ravel()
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
