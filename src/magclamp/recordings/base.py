"""What every format shares: the :class:`Recording`, its checks, units and sensitivities.

Each file format is a module of its own (:mod:`magclamp.recordings.registry` lists
them); a reader builds its channels and hands them to :func:`checked`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError, RecordingError

__all__ = [
    "SI_OF_KIND",
    "STANDARD_GRAVITY",
    "Recording",
    "channel_si",
    "checked",
    "parse_sensitivity",
    "refuse_clipped",
    "time_base",
    "time_factor",
]

SI_OF_KIND = {
    "acceleration": "m/s^2",
    "force": "N",
    "displacement": "m",
    "velocity": "m/s",
    "angle": "rad",
}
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
    left_out : dict of str to str
        Channels the file holds that are not on this time base (a LabVIEW file's
        side measurement of five samples), each with the reason.
    """

    t: NDArray[np.float64]
    channels: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)
    source: str = ""
    #: Channels of the file left out, with the reason (not on this time base).
    left_out: dict[str, str] = field(default_factory=dict)

    @property
    def fs(self) -> float:
        """Mean sample rate in Hz."""
        from ..sampling import sample_rate

        return sample_rate(self.t)

    def channel(self, name: str | None) -> tuple[str, NDArray[np.float64]]:
        """Return ``(name, samples)`` of a channel; ``None`` picks the only channel.

        Parameters
        ----------
        name : str or None
            Channel name; None picks the only channel.
        """
        if name is None:
            if len(self.channels) != 1:
                raise RecordingError(
                    f"{self.source}: choose a channel (`channel`); it holds "
                    f"{', '.join(self.channels) or 'none'}."
                )
            name = next(iter(self.channels))
        if name in self.left_out:
            raise RecordingError(f"{self.source}: channel {name!r} {self.left_out[name]}.")
        if name not in self.channels:
            raise RecordingError(
                f"{self.source}: no channel {name!r}; it holds {', '.join(self.channels)}."
            )
        return name, self.channels[name]


def checked(
    src: str,
    t: NDArray[np.float64],
    chans: dict[str, NDArray[np.float64]],
    units: dict[str, str],
    *,
    time_checked: bool = False,
    left_out: dict[str, str] | None = None,
) -> Recording:
    """The checks every reader shares; ``time_checked`` skips the time checks already done.

    Raises
    ------
    RecordingError
        Fewer than 2 samples, time not finite or not increasing, no channel, a channel of
        the wrong length or with a non-finite sample.
    """
    if t.size < 2:
        raise RecordingError(f"{src}: needs at least 2 samples; got {t.size}.")
    if not time_checked:  # generated from a sample interval, or checked by the reader
        if not np.isfinite(t).all():
            raise RecordingError(
                f"{src}: time is not finite at sample {int(np.flatnonzero(~np.isfinite(t))[0])}."
            )
        bad = np.flatnonzero(~(np.diff(t) > 0))
        if bad.size:
            raise RecordingError(
                f"{src}: time not strictly increasing at sample {int(bad[0]) + 1}."
            )
    if not chans:
        raise RecordingError(f"{src}: no channel besides time.")
    for name, x in chans.items():
        if x.size != t.size:
            raise RecordingError(
                f"{src}: channel {name!r} has {x.size} samples, time {t.size} (truncated?)."
            )
        nf = np.flatnonzero(~np.isfinite(x))
        if nf.size:
            raise RecordingError(
                f"{src}: channel {name!r}, sample {int(nf[0])}: {float(x[nf[0]])} is not finite."
            )
    return Recording(t, chans, units, src, dict(left_out or {}))


def time_factor(src: str, unit: str) -> float:
    """Seconds per unit of a time column's header unit (``ms``, ``us``, ``min``; none: s)."""
    if not unit or unit.lower() in ("s", "sec", "seconds"):
        return 1.0
    import pint

    from ..units import registry

    try:
        return float(registry().Quantity(1.0, _pint_unit(unit)).to("s").magnitude)
    except (pint.UndefinedUnitError, pint.DimensionalityError, ValueError, TypeError):
        raise RecordingError(
            f"{src}: the time column is in {unit!r}, not a unit of time."
        ) from None


def time_base(src: str, n: int, fs: float | None, what: str) -> NDArray[np.float64]:
    """``n`` sample times at ``fs`` Hz, or a refusal naming what the file lacks."""
    if fs is None:
        raise RecordingError(f"{src}: no {what}; give the sample rate (`fs`).")
    return np.arange(n) / fs


def _pint_unit(text: str) -> str:
    from ..units import as_gravity, unit_text

    # "g" on its own is standard gravity in a sensitivity or a unit label, not the gram
    return as_gravity(unit_text(text, "unit"))


def parse_sensitivity(text: str, kind: str, name: str = "--sensitivity") -> float:
    """Sensitivity such as ``10mV/g`` or ``0.23mV/N`` in V per SI unit of ``kind``.

    Parameters
    ----------
    text : str
        The sensitivity with its unit, e.g. ``"10mV/g"``.
    kind : str
        What the channel measures: ``"acceleration"``, ``"force"`` ...
    name : str
        Option name for messages.

    Examples
    --------
    >>> round(parse_sensitivity("10mV/g", "acceleration"), 8)
    0.00101972
    >>> parse_sensitivity("0.23mV/N", "force")
    0.00023
    >>> parse_sensitivity("0.00102", "acceleration")  # a bare number is SI, V/(m/s^2)
    0.00102
    """
    import pint

    from ..units import registry

    ureg = registry()
    target = f"V/({SI_OF_KIND[kind].replace('^', '**')})"
    try:  # a bare number is SI already (V per SI unit)
        v = float(text.strip())
    except ValueError:
        v = math.nan
    try:
        if math.isnan(v):
            v = float(ureg.Quantity(_pint_unit(text.strip())).to(target).magnitude)
    except pint.DimensionalityError:
        raise InputError(f"{name} expects volts per {SI_OF_KIND[kind]}; got {text!r}.") from None
    except Exception:
        raise InputError(f"{name}: cannot read {text!r} (e.g. 10mV/g).") from None
    if not (v > 0 and math.isfinite(v)):
        raise InputError(f"{name} must be finite and > 0; got {text!r}.")
    return v


def channel_si(
    rec: Recording,
    name: str | None,
    kind: str,
    *,
    sensitivity: float | None = None,
    check_clipping: bool = True,
) -> tuple[str, NDArray[np.float64]]:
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
        A new array, or a read-only view of the channel when it is in SI already.
    """
    import pint

    from ..units import registry

    key, x = rec.channel(name)
    unit = rec.units.get(key, "")
    if sensitivity is not None:
        if unit and unit.lower() not in ("v", "volt", "volts"):
            raise RecordingError(
                f"{rec.source}: channel {key!r} is in {unit!r}, not volts; drop the sensitivity."
            )
        out = x / sensitivity
    elif not unit:  # SI already: the samples themselves, read-only (no copy of an hour)
        out = x.view()
        out.flags.writeable = False
    elif unit.lower() in ("v", "volt", "volts"):
        raise RecordingError(f"{rec.source}: channel {key!r} is in volts; give its sensitivity.")
    else:
        factor = None
        # LabVIEW writes unit labels such as "Newtons": retry a label pint does not know in
        # lower case ("newtons"), never guessing further
        for label in dict.fromkeys((unit, unit.lower())):
            try:
                q = registry().Quantity(1.0, _pint_unit(label))
                factor = float(q.to(SI_OF_KIND[kind].replace("^", "**")).magnitude)
                break
            except pint.UndefinedUnitError:
                continue
            except (pint.DimensionalityError, ValueError):
                break
        if factor is None:
            raise RecordingError(
                f"{rec.source}: channel {key!r} is in {unit!r}, not a unit of {kind}."
            )
        out = x * factor
    if check_clipping:
        refuse_clipped(rec.source, key, x)
    return key, out


def refuse_clipped(src: str, key: str, x: NDArray[np.float64]) -> None:
    """Refuse a dead (constant) or clipped (flat-topped) channel."""
    if np.ptp(x) == 0:
        raise RecordingError(
            f"{src}: channel {key!r} is constant ({x[0]:g}): a dead or unconnected sensor."
        )
    for extreme in (x.max(), x.min()):
        if extreme == 0:
            continue
        at = x == extreme
        runs = np.diff(np.flatnonzero(np.diff(np.r_[False, at, False])))[::2]
        if runs.size and runs.max() >= 4:
            i = int(np.flatnonzero(at)[0])
            raise RecordingError(
                f"{src}: channel {key!r} is clipped (overloaded): "
                f"{int(runs.max())} samples stuck at {extreme:g} from "
                f"sample {i}."
            )
