"""Units at the edges: parse command-line quantities with pint into SI floats."""

from __future__ import annotations

import functools
import math
import re
from typing import Any

from .errors import InputError

__all__ = ["GRAVITY_KINDS", "as_gravity", "parse_quantity", "registry"]

#: SI unit of each kind of quantity the command line takes, as pint understands it.
SI_UNITS = {
    "length": "m",
    "mass": "kg",
    "time": "s",
    "frequency": "Hz",
    "force": "N",
    "stiffness": "N/m",
    "damping": "N*s/m",
    "velocity": "m/s",
    "flux_density": "T",
    "angle": "rad",
    "inertia": "kg*m**2",
    "rotational_stiffness": "N*m/rad",
    "rotational_damping": "N*m*s/rad",
    "acceleration": "m/s**2",
    "jerk": "m/s**3",
    "ratio": "dimensionless",
    "density": "kg/m**3",
}


#: A quantity starts with its number.
_NUMBER_FIRST = re.compile(r"^[-+]?(\d|\.\d)")
#: Powers that would make pint compute for ever (``9**9**9``) or overflow.
_POWERS = re.compile(r"(\*\*|\^)[^*^]*(\*\*|\^)|(\*\*|\^)\s*\(?\s*[-+]?\d{3,}")
_ANGLES = ("radian", "revolution", "degree", "turn", "cycle", "revolutions_per_minute")
#: ``g`` alone (not ``kg``, ``gf`` or ``g0``): standard gravity where an acceleration is read.
_BARE_G = re.compile(r"(?<![A-Za-z_])g(?![A-Za-z_0-9])")
#: Kinds in which a bare ``g`` is standard gravity (9.80665 m/s^2), never the gram.
GRAVITY_KINDS = ("acceleration", "jerk")


def as_gravity(text: str) -> str:
    """``text`` with each bare ``g`` written as pint's standard gravity ``g_0``.

    The one place where ``g`` becomes gravity: accelerations on the command line
    (``--accel 0.2g``), sensitivities (``10mV/g``) and unit labels of recordings
    (``slave [g]``). A mass keeps its gram (``--mass 670g``).

    Examples
    --------
    >>> as_gravity("10mV/g"), as_gravity("0.2 g"), as_gravity("2kg")
    ('10mV/g_0', '0.2 g_0', '2kg')
    """
    return _BARE_G.sub("g_0", text)


def unit_text(text: str, name: str) -> str:
    """A unit expression for pint, or a refusal: the one guard every unit string passes.

    At most 64 characters, no power of a power and no power of three digits or more
    (pint would compute ``9**9**9`` for ever), ``^`` read as ``**``.

    Parameters
    ----------
    text : str
        The unit as given (an option, a file header, a channel label).
    name : str
        Where it came from, for the message.
    """
    s = str(text).strip()
    if _unreadable(s):
        raise InputError(f"{name}: cannot read the unit {s[:64]!r} (powers of powers or huge).")
    return s.replace("^", "**")


def _unreadable(s: str) -> bool:
    """Text pint could compute for ever on: over 64 characters, or such powers."""
    return len(s) > 64 or _POWERS.search(s) is not None


def _is_angular(q: Any) -> bool:
    """Whether a quantity's units carry an angle (rpm, rad/s, deg/s, rev/s)."""
    return any(a in str(q.units) for a in _ANGLES)


@functools.cache
def registry() -> Any:
    """The one unit registry, its parsed definitions cached on disk by pint itself.

    Parsing pint's definitions costs 0.6 s a process (most of a one-line command); with
    ``cache_folder=":auto:"`` a later process loads them in 0.04 s. Where no cache can be
    written, the registry is built without one.
    """
    import pint

    try:
        return pint.UnitRegistry(cache_folder=":auto:")
    except Exception:  # an unwritable cache folder: build it every time
        return pint.UnitRegistry()


def parse_quantity(
    text: str, kind: str, name: str, *, gt: float | None = None, ge: float | None = None
) -> float:
    """Parse ``text`` (a bare SI number or a number with a unit) into an SI float.

    Parameters
    ----------
    text : str
        E.g. ``"5mm"``, ``"14.967kN/m"``, ``"3 Hz"`` or ``"0.002"``.
    kind : str
        A key of ``SI_UNITS``: the quantity's physical kind.
    name : str
        Option name for the error message, e.g. ``"--stiffness"``.
    gt, ge : float, optional
        Bounds in SI the value must exceed (or reach): checked here, so that
        ``--opt=-value`` and ``--opt -value`` meet the same refusal.

    Returns
    -------
    float
        The value in SI units.

    Raises
    ------
    InputError
        If ``text`` is not a number, has an unknown unit, or a unit of another dimension.

    Examples
    --------
    >>> parse_quantity("14.967kN/m", "stiffness", "--stiffness")
    14967.0
    >>> parse_quantity("5mm", "length", "--amplitude")
    0.005
    >>> parse_quantity("300rpm", "frequency", "--frequency")  # 5 turns a second
    5.0
    """
    unit = SI_UNITS[kind]
    s = str(text).strip()
    if kind in GRAVITY_KINDS:
        s = as_gravity(s)
    what = kind.replace("_", " ")
    eg = "1.5" if unit in ("", "dimensionless") else f"1.5 or 1.5{unit}"
    if "," in s:
        raise InputError(f"{name}: {s!r} has a comma; write a decimal point (2.54mm, not 2,54mm).")
    if not _NUMBER_FIRST.match(s):
        raise InputError(f"{name}: {s!r} has no number; give one, e.g. {eg}.")
    if _unreadable(s):
        raise InputError(f"{name}: cannot read {s[:64]!r} as a {what} (e.g. {eg}).")
    try:
        value = float(s)
    except ValueError:
        value = None
    if value is None and kind == "ratio" and s.endswith("%"):
        try:
            value = float(s[:-1]) / 100.0
        except ValueError:
            value = None
    if value is None:
        import pint

        ureg = registry()
        try:
            q = ureg.Quantity(s)
            if kind == "frequency" and _is_angular(q):
                # rpm, rad/s, deg/s: an angular rate; pint's radian is dimensionless, so
                # 300 rpm would come out as 31.4 "Hz" (rad/s): f = omega / (2 pi)
                value = float(q.to("rad/s").magnitude) / (2.0 * math.pi)
            else:
                value = float(q.to(unit).magnitude)
        except pint.DimensionalityError:
            raise InputError(
                f"{name} expects a {what} in {unit}; got {s!r} ({q.dimensionality})."
            ) from None
        except Exception:
            raise InputError(f"{name}: cannot read {s!r} as a {what} (e.g. {eg}).") from None
    if not math.isfinite(value):
        raise InputError(f"{name} must be finite; got {s!r}.")
    if gt is not None and not value > gt:
        raise InputError(f"{name} must be > {gt:g} {unit}; got {s!r}.")
    if ge is not None and not value >= ge:
        raise InputError(f"{name} must be >= {ge:g} {unit}; got {s!r}.")
    return value
