"""UFF 58 recordings (pyuff): channels by ``id1`` or response entity name.

Units come from the ordinate label or, failing that, the ordinate data type.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import RecordingError
from .base import Recording, checked

__all__ = ["UFF_TYPES", "read_uff", "write_uff"]

#: Ordinate labels that say nothing (pyuff writes "NONE" by default).
_NO_LABEL = ("", "NONE", "-", "UNKNOWN", "N/A")
#: UFF 58 ordinate data types (ordinate_spec_data_type) and their SI unit.
UFF_TYPES = {8: "m", 11: "m/s", 12: "m/s^2", 13: "N", 9: "N", 4: "N"}


def read_uff(path: Path, *, fs: float | None = None) -> Recording:
    """Read the UFF 58 data sets of a universal file."""
    import pyuff

    src = str(path)
    try:
        sets = pyuff.UFF(str(path)).read_sets()
    except Exception as exc:
        raise RecordingError(f"{src}: not a readable UFF file ({type(exc).__name__}).") from None
    if isinstance(sets, dict):
        sets = [sets]
    sets = [s for s in sets if s.get("type") == 58]
    if not sets:
        raise RecordingError(f"{src}: holds no UFF 58 data set.")
    chans: dict[str, NDArray[np.float64]] = {}
    units: dict[str, str] = {}
    t = None
    for s in sets:
        name = str(s.get("id1") or s.get("rsp_ent_name") or f"set{len(chans) + 1}").strip()
        x = np.asarray(s["data"])
        if np.iscomplexobj(x):
            raise RecordingError(
                f"{src}: data set {name!r} is complex (a spectrum), not a time signal."
            )
        chans[name] = x.astype(float)
        lab = str(s.get("ordinate_axis_units_lab", "")).strip()
        if lab.upper() in _NO_LABEL:  # pyuff's default label: the data type says it
            lab = ""
        units[name] = lab or UFF_TYPES.get(int(s.get("ordinate_spec_data_type", 0)), "")
        ts = np.asarray(s["x"], dtype=np.float64)
        if t is None:
            t = ts
        elif ts.shape != t.shape or not np.allclose(ts, t, rtol=1e-9, atol=0.0):
            raise RecordingError(
                f"{src}: data set {name!r} has its own time base ({ts.size} samples from "
                f"{ts[0]:g} s, step {ts[1] - ts[0]:g} s, against {t.size} from {t[0]:g} s, "
                f"step {t[1] - t[0]:g} s); magclamp reads channels sampled together."
            )
    assert t is not None
    return checked(src, t, chans, units)


def write_uff(rec: Recording, path: Path) -> bytes:
    """The bytes of ``rec`` as UFF 58 data sets, one per channel."""
    import os
    import tempfile

    import pyuff

    dt = float(rec.t[1] - rec.t[0])
    sets = [
        pyuff.prepare_58(
            func_type=1,
            rsp_node=1,
            rsp_dir=1,
            ref_node=1,
            ref_dir=1,
            data=v,
            x=rec.t,
            abscissa_min=float(rec.t[0]),
            abscissa_inc=dt,
            abscissa_spacing=1,
            ord_data_type=4,
            id1=k,
            rsp_ent_name=k,
            ref_ent_name=k,
            ordinate_spec_data_type=0,
            ordinate_axis_units_lab=rec.units.get(k, ""),
            abscissa_spec_data_type=17,
            abscissa_axis_units_lab="s",
            orddenom_spec_data_type=0,
            z_axis_spec_data_type=0,
            orddenom_axis_units_lab="",
            z_axis_axis_units_lab="",
        )
        for k, v in rec.channels.items()
    ]
    fd, tmp = tempfile.mkstemp(suffix=path.suffix)  # pyuff writes to a path only
    os.close(fd)
    try:
        pyuff.UFF(tmp).write_sets(sets, mode="overwrite")
        return Path(tmp).read_bytes()
    finally:
        Path(tmp).unlink(missing_ok=True)
