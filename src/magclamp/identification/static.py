"""Eq. (8): the static stiffness from a spring-balance reading (light: no signal stack)."""

from __future__ import annotations

import math

from .._validation import check_scalar

__all__ = ["static_stiffness"]


def static_stiffness(force: float, displacement: float, mass: float) -> dict[str, float]:
    """Eq. (8): stiffness from a spring-balance reading, and the natural frequency.

    Parameters
    ----------
    force : float
        Lateral force in N, > 0.
    displacement : float
        Lateral displacement in m it produced, > 0.
    mass : float
        Slave mass in kg, > 0.

    Returns
    -------
    dict
        ``stiffness`` (N/m), ``omega_n`` (rad/s), ``frequency`` (Hz).

    Examples
    --------
    >>> d = static_stiffness(43.51, 0.003, 0.67)
    >>> round(d["stiffness"]), round(d["omega_n"], 2)
    (14503, 147.13)
    """
    f = check_scalar("force", force, "N", gt=0.0)
    x = check_scalar("displacement", displacement, "m", gt=0.0)
    mm = check_scalar("mass", mass, "kg", gt=0.0)
    k = f / x
    wn = math.sqrt(k / mm)
    return {
        "stiffness": k,
        "omega_n": wn,
        "frequency": wn / (2 * math.pi),
        "force": f,
        "displacement": x,
        "mass": mm,
    }
