"""Units at the edges: parse command-line quantities with pint into SI floats."""

from __future__ import annotations

import functools
import math
from typing import Any

from .errors import InputError

__all__ = ["parse_quantity"]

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
}


@functools.cache
def _registry() -> Any:
    import pint

    return pint.UnitRegistry()


def parse_quantity(text: str, kind: str, name: str) -> float:
    """Parse ``text`` (a bare SI number or a number with a unit) into an SI float.

    Parameters
    ----------
    text : str
        E.g. ``"5mm"``, ``"14.967kN/m"``, ``"3 Hz"`` or ``"0.002"``.
    kind : str
        A key of ``SI_UNITS``: the quantity's physical kind.
    name : str
        Option name for the error message, e.g. ``"--stiffness"``.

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
    """
    unit = SI_UNITS[kind]
    s = str(text).strip()
    try:
        value = float(s)
    except ValueError:
        value = None
    if value is None:
        import pint

        ureg = _registry()
        try:
            q = ureg.Quantity(s)
            value = float(q.to(unit).magnitude)
        except pint.DimensionalityError:
            raise InputError(
                f"{name} expects a {kind.replace('_', ' ')} in {unit}; got {s!r} "
                f"({q.dimensionality})."
            ) from None
        except Exception:
            raise InputError(
                f"{name}: cannot read {s!r} as a {kind.replace('_', ' ')} (e.g. 1.5 or 1.5{unit})."
            ) from None
    if not math.isfinite(value):
        raise InputError(f"{name} must be finite; got {s!r}.")
    return value
