"""Recordings: sampled channels on one time base, their readers, units and sensitivities.

Formats (by extension): CSV (``.csv``: a header row, a ``time`` column in s or ``fs``
given, headers ``name`` or ``name [unit]``), NI TDMS (``.tdms``, npTDMS: sample interval
from ``wf_increment``, unit from ``unit_string``), UFF 58 (``.uff``/``.unv``, pyuff:
channels by ``id1`` or response entity name, units from the ordinate label or data
type), MATLAB (``.mat``, scipy.io: variables by name, time from ``time``/``t`` or
``fs``/``Fs``).
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .errors import InputError, RecordingError

if TYPE_CHECKING:
    from .motions import MasterMotion

__all__ = [
    "Recording",
    "channel_si",
    "parse_sensitivity",
    "read_csv",
    "read_motion_channel",
    "read_recording",
]

#: UFF 58 ordinate data types (ordinate_spec_data_type) and their SI unit.
UFF_TYPES = {8: "m", 11: "m/s", 12: "m/s^2", 13: "N", 9: "N", 4: "N"}
SI_OF_KIND = {"acceleration": "m/s^2", "force": "N", "displacement": "m", "velocity": "m/s"}
STANDARD_GRAVITY = 9.80665


@dataclass(frozen=True)
class Recording:
    """Channels sampled on one time base.

    Attributes
    ----------
    t : ndarray
        Sample times in s, strictly increasing.
    channels : dict of str to ndarray
        Samples of each channel, in the units the file declares.
    units : dict of str to str
        Declared unit of each channel ("" where the file declares none: SI assumed).
    source : str
        Where it was read from.
    """

    t: NDArray[np.float64]
    channels: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)
    source: str = ""

    @property
    def fs(self) -> float:
        """Mean sample rate in Hz."""
        from .signals import sample_rate

        return sample_rate(self.t)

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


def _checked(src: str, t: NDArray[np.float64], chans: dict[str, NDArray[np.float64]],
             units: dict[str, str], *, time_checked: bool = False) -> Recording:
    if t.size < 2:
        raise RecordingError(f"{src}: needs at least 2 samples; got {t.size}.")
    if not time_checked:  # generated from a sample interval, or checked by the reader
        if not np.isfinite(t).all():
            raise RecordingError(f"{src}: time is not finite at sample "
                                 f"{int(np.flatnonzero(~np.isfinite(t))[0])}.")
        bad = np.flatnonzero(~(np.diff(t) > 0))
        if bad.size:
            raise RecordingError(f"{src}: time not strictly increasing at sample "
                                 f"{int(bad[0]) + 1}.")
    if not chans:
        raise RecordingError(f"{src}: no channel besides time.")
    for name, x in chans.items():
        if x.size != t.size:
            raise RecordingError(f"{src}: channel {name!r} has {x.size} samples, time {t.size} "
                                 "(truncated?).")
        nf = np.flatnonzero(~np.isfinite(x))
        if nf.size:
            raise RecordingError(f"{src}: channel {name!r}, sample {int(nf[0])}: {x[nf[0]]!r} "
                                 "is not finite.")
    return Recording(t, chans, units, src)


def _time_base(src: str, n: int, fs: float | None, what: str) -> NDArray[np.float64]:
    if fs is None:
        raise RecordingError(f"{src}: no {what}; give the sample rate with --fs.")
    return np.arange(n) / fs


_HEAD = re.compile(r"^\s*(?P<name>[^\[\]]+?)\s*(\[(?P<unit>[^\]]*)\])?\s*$")


def read_csv(path: Path, *, fs: float | None = None) -> Recording:
    """Read a CSV recording (see the module docstring); errors name the row and column."""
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
    names, units = [], {}
    for h in rows[0]:
        m = _HEAD.match(h)
        if not m:
            raise RecordingError(f"{src}: cannot read header cell {h!r}.")
        names.append(m["name"])
        units[m["name"]] = (m["unit"] or "").strip()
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
                raise RecordingError(f"{src}: row {i}, column {names[j]!r}: {c!r} is not a "
                                     "number.") from None
            if not math.isfinite(v):
                raise RecordingError(f"{src}: row {i}, column {names[j]!r}: {c!r} is not "
                                     "finite.")
            data[i - 2, j] = v
    if data.shape[0] < 2:
        raise RecordingError(f"{src}: needs at least 2 samples; got {data.shape[0]}.")
    cols = {h: data[:, j].copy() for j, h in enumerate(names)}
    if "time" in cols:
        t = cols.pop("time")
        bad = np.flatnonzero(~(np.diff(t) > 0))
        if bad.size:
            raise RecordingError(f"{src}: time not strictly increasing at row {int(bad[0]) + 3}.")
    else:
        t = _time_base(src, data.shape[0], fs, "'time' column")
    units.pop("time", None)
    return _checked(src, t, cols, units, time_checked=True)  # rows checked above


def _read_tdms(path: Path, fs: float | None) -> Recording:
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
            x = np.asarray(c[:], dtype=np.float64)  # no copy when stored as float64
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
    t = np.arange(size, dtype=np.float64) * dt if dt else _time_base(src, size, fs,
                                                                     "wf_increment")
    return _checked(src, t, chans, units, time_checked=True)


def _read_uff(path: Path, fs: float | None) -> Recording:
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
            raise RecordingError(f"{src}: data set {name!r} is complex (a spectrum), "
                                 "not a time signal.")
        chans[name] = x.astype(float)
        lab = str(s.get("ordinate_axis_units_lab", "")).strip()
        units[name] = lab or UFF_TYPES.get(int(s.get("ordinate_spec_data_type", 0)), "")
        if t is None:
            t = np.asarray(s["x"], dtype=np.float64)
    assert t is not None
    return _checked(src, t, chans, units)


def _read_mat(path: Path, fs: float | None) -> Recording:
    from scipy import io

    src = str(path)
    try:
        d = io.loadmat(path, squeeze_me=True)
    except Exception as exc:
        raise RecordingError(
            f"{src}: not a readable MATLAB file ({type(exc).__name__}).") from None
    arrays = {k: np.asarray(v) for k, v in d.items() if not k.startswith("__")}
    rate = next((float(arrays.pop(k)) for k in ("fs", "Fs") if k in arrays), fs)
    tkey = next((k for k in ("time", "t") if k in arrays), None)
    chans = {k: v.astype(float) for k, v in arrays.items()
             if k != tkey and v.ndim == 1 and v.size > 1 and np.issubdtype(v.dtype, np.number)}
    if tkey is not None:
        t = arrays[tkey].astype(float).ravel()
    else:
        size = max((v.size for v in chans.values()), default=0)
        t = _time_base(src, size, rate, "'time' variable or 'fs'")
    return _checked(src, t, chans, dict.fromkeys(chans, ""))


def read_recording(path: Path | str, *, fs: float | None = None) -> Recording:
    """Read a recording, the format chosen by the file's extension.

    Parameters
    ----------
    path : Path or str
        ``.csv``, ``.tdms``, ``.uff``/``.unv`` or ``.mat``.
    fs : float, optional
        Sample rate in Hz, for files without a time base.

    Returns
    -------
    Recording

    Raises
    ------
    RecordingError
        The file is missing, empty, truncated, not of its declared format, has no
        channel, non-finite samples, or time that does not increase; the message names
        the file and what is wrong.
    """
    p = Path(path)
    if not p.exists():
        raise RecordingError(f"{p}: no such file.")
    if p.is_dir():
        raise RecordingError(f"{p}: is a folder, not a recording.")
    if p.stat().st_size == 0:
        raise RecordingError(f"{p}: empty file.")
    ext = p.suffix.lower()
    if ext == ".csv":
        return read_csv(p, fs=fs)
    if ext == ".tdms":
        return _read_tdms(p, fs)
    if ext in (".uff", ".unv"):
        return _read_uff(p, fs)
    if ext == ".mat":
        return _read_mat(p, fs)
    raise RecordingError(f"{p}: unknown format {ext!r}; expected .csv, .tdms, .uff, .unv, .mat.")


def _pint_unit(text: str) -> str:
    # "g" on its own is standard gravity in a sensitivity or a unit label, not the gram
    return re.sub(r"(?<![A-Za-z_])g(?![A-Za-z_0-9])", "g_0", text.replace("^", "**"))


def parse_sensitivity(text: str, kind: str, name: str = "--sensitivity") -> float:
    """Sensitivity such as ``10mV/g`` or ``0.23mV/N`` in V per SI unit of ``kind``.

    Examples
    --------
    >>> round(parse_sensitivity("10mV/g", "acceleration"), 8)
    0.00101972
    >>> parse_sensitivity("0.23mV/N", "force")
    0.00023
    """
    import pint

    from .units import _registry

    ureg = _registry()
    target = f"V/({SI_OF_KIND[kind].replace('^', '**')})"
    try:
        q = ureg.Quantity(_pint_unit(text.strip()))
        v = float(q.to(target).magnitude)
    except pint.DimensionalityError:
        raise InputError(f"{name} expects volts per {SI_OF_KIND[kind]}; got {text!r}.") from None
    except Exception:
        raise InputError(f"{name}: cannot read {text!r} (e.g. 10mV/g).") from None
    if not v > 0:
        raise InputError(f"{name} must be > 0; got {text!r}.")
    return v


def channel_si(rec: Recording, name: str | None, kind: str, *, sensitivity: float | None = None,
               check_clipping: bool = True) -> tuple[str, NDArray[np.float64]]:
    """A channel converted to SI (``kind``: acceleration, force, displacement, velocity).

    Parameters
    ----------
    rec : Recording
    name : str or None
        Channel name (None: the only channel).
    kind : str
        Physical quantity the channel measures.
    sensitivity : float, optional
        V per SI unit (see :func:`parse_sensitivity`); the channel is then taken in volts.
    check_clipping : bool
        Refuse a channel whose extreme value repeats in a flat top (an overloaded sensor).

    Returns
    -------
    name, samples : str, ndarray
    """
    import pint

    from .units import _registry

    key, x = rec.channel(name)
    unit = rec.units.get(key, "")
    if sensitivity is not None:
        if unit and unit.lower() not in ("v", "volt", "volts"):
            raise RecordingError(f"{rec.source}: channel {key!r} is in {unit!r}, not volts; "
                                 "drop the sensitivity.")
        out = x / sensitivity
    elif not unit:
        out = x.copy()
    elif unit.lower() in ("v", "volt", "volts"):
        raise RecordingError(f"{rec.source}: channel {key!r} is in volts; give its sensitivity.")
    else:
        try:
            factor = float(_registry().Quantity(1.0, _pint_unit(unit)).to(
                SI_OF_KIND[kind].replace("^", "**")).magnitude)
        except (pint.DimensionalityError, pint.UndefinedUnitError, ValueError):
            raise RecordingError(f"{rec.source}: channel {key!r} is in {unit!r}, not a unit of "
                                 f"{kind}.") from None
        out = x * factor
    if check_clipping:
        _refuse_clipped(rec.source, key, x)
    return key, out


def _refuse_clipped(src: str, key: str, x: NDArray[np.float64]) -> None:
    if np.ptp(x) == 0:
        raise RecordingError(f"{src}: channel {key!r} is constant ({x[0]:g}): a dead or "
                             "unconnected sensor.")
    for extreme in (x.max(), x.min()):
        if extreme == 0:
            continue
        at = x == extreme
        runs = np.diff(np.flatnonzero(np.diff(np.r_[False, at, False])))[::2]
        if runs.size and runs.max() >= 4:
            i = int(np.flatnonzero(at)[0])
            raise RecordingError(f"{src}: channel {key!r} is clipped (overloaded): "
                                 f"{int(runs.max())} samples stuck at {extreme:g} from "
                                 f"sample {i}.")


def read_motion_channel(path: Path, channel: str | None, *, fs: float | None = None
                     ) -> MasterMotion:
    """Read one channel of a recording as a master motion (displacement in m)."""
    from .motions import MasterMotion

    rec = read_recording(path, fs=fs)
    name, x = channel_si(rec, channel, "displacement", check_clipping=False)
    return MasterMotion(rec.t, x, f"{rec.source}, channel {name}")
