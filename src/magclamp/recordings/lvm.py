"""LabVIEW LVM recordings (lvm-read): the text format NI writes beside TDMS.

The first data segment is read; time comes from the ``X_Value`` column when the file has
one (``X_Columns`` One or Multi), otherwise from ``X0`` and ``Delta_X``. Decimal commas
(``Decimal_Separator ,``) are read as the file declares; units from ``Y_Unit_Label``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import RecordingError
from .base import Recording, checked

__all__ = ["read_lvm"]


def read_lvm(path: Path, *, fs: float | None = None) -> Recording:
    """Read the first segment of an LVM file.

    Only the text is parsed (``lvm_read.read_str``): no pickle is read or written beside
    the file, unlike ``lvm_read.read``.
    """
    import lvm_read

    src = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
        data = lvm_read.read_str(text)
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{src}: cannot read as LVM text ({exc}).") from None
    except Exception as exc:  # lvm_read raises ValueError and others on bad layouts
        raise RecordingError(f"{src}: not a readable LVM file ({exc}).") from None
    seg = data.get(0)
    if not isinstance(seg, dict) or "data" not in seg:
        raise RecordingError(f"{src}: holds no LVM data segment.")
    arr = np.asarray(seg["data"], dtype=np.float64)
    names = [str(n).strip() for n in seg.get("Channel names", [])]
    if arr.ndim != 2 or arr.shape[0] < 2:
        raise RecordingError(f"{src}: needs at least 2 samples; got {arr.shape[0]}.")
    if names and names[-1] == "Comment":  # free text, not a channel
        names = names[:-1]
    if arr.shape[1] < len(names):
        raise RecordingError(
            f"{src}: {len(names)} channels named, {arr.shape[1]} columns of data."
        )
    arr = arr[:, : len(names)]
    labels = [str(u).strip() for u in seg.get("Y_Unit_Label", [])]
    t: NDArray[np.float64]
    if names and names[0] == "X_Value":
        t, names, arr = arr[:, 0].copy(), names[1:], arr[:, 1:]
        time_checked = False
    else:
        dx = _header_number(src, seg, "Delta_X", None)
        x0 = _header_number(src, seg, "X0", 0.0) or 0.0
        if dx is None or not np.isfinite(dx) or dx <= 0:
            if fs is None:
                raise RecordingError(f"{src}: no Delta_X; give the sample rate (`fs`).")
            dx = 1.0 / fs
        t = np.arange(arr.shape[0], dtype=np.float64) * float(dx) + float(
            x0 if np.isfinite(x0) else 0.0
        )
        time_checked = True
    if len(set(names)) != len(names):
        raise RecordingError(f"{src}: channel names repeat: {names}.")
    # the header's sample count of each channel: a side measurement written beside the
    # signals (five impedance readings after a shock test) is not on their time base
    counts = list(seg.get("Samples") or [])
    left_out = {}
    for j, n in enumerate(names):
        c = counts[j] if j < len(counts) else None
        if isinstance(c, (int, float)) and np.isfinite(c) and 0 <= c < arr.shape[0]:
            left_out[n] = (
                f"holds {int(c)} samples, not the {arr.shape[0]} of the time base: it was left out"
            )
    if left_out and len(left_out) == len(names):
        raise RecordingError(f"{src}: no channel spans the time base ({arr.shape[0]} rows).")
    chans = {n: arr[:, j].copy() for j, n in enumerate(names) if n not in left_out}
    units = {n: (labels[j] if j < len(labels) else "") for j, n in enumerate(names)}
    units = {n: u for n, u in units.items() if n in chans}
    return checked(src, t, chans, units, time_checked=time_checked, left_out=left_out)


def _header_number(src: str, seg: dict, key: str, default: float | None) -> float | None:  # type: ignore[type-arg]
    """A header field's first value as a number, or a refusal naming the field."""
    v = (seg.get(key) or [default])[0]
    if v is None or isinstance(v, int | float):
        return v
    try:
        return float(str(v).replace(",", "."))
    except ValueError:
        raise RecordingError(f"{src}: the header's {key} is {v!r}, not a number.") from None
