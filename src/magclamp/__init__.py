"""magclamp: motion models of magnetic master-slave clamps.

The slave module is dragged across the far side of a panel by the master's magnets.
magclamp implements the base-excited model of Mahmud, Mayer & Baron (2015), its
equivalent-damping linearisation (with the paper's misprint corrected), the exact
steady state with Coulomb friction (Den Hartog / Hundal) and an exact, fast
stick-slip simulator. SI units throughout.
"""

from __future__ import annotations

__version__ = "0.1.0"

from typing import TYPE_CHECKING

from ._lazy import attach
from .errors import (
    InputError,
    MagclampError,
    ModelNotAvailableError,
    ParameterError,
    RecordingError,
)

if TYPE_CHECKING:
    from .metrics import nrmse, r_squared
    from .parameters import ClampParameters
    from .sampling import DominantComponent, dominant_component
    from .slave import (
        BatchResult,
        DenHartogSolution,
        Events,
        LinearisedFriction,
        PeriodicOrbit,
        RegimeMap,
        SimulationResult,
        SteadyState,
        den_hartog,
        equivalent_transfer_function,
        frequency_response,
        linearised_friction,
        nonstop_boundary,
        periodic_orbit,
        regime_map,
        simulate,
        simulate_batch,
        steady_state,
        transfer_function,
    )

__getattr__, __dir__ = attach(
    __name__,
    {
        "nrmse": ".metrics",
        "r_squared": ".metrics",
        "ClampParameters": ".parameters",
        "DominantComponent": ".sampling",
        "dominant_component": ".sampling",
        "BatchResult": ".slave",
        "DenHartogSolution": ".slave",
        "Events": ".slave",
        "LinearisedFriction": ".slave",
        "PeriodicOrbit": ".slave",
        "RegimeMap": ".slave",
        "SimulationResult": ".slave",
        "SteadyState": ".slave",
        "den_hartog": ".slave",
        "equivalent_transfer_function": ".slave",
        "frequency_response": ".slave",
        "linearised_friction": ".slave",
        "nonstop_boundary": ".slave",
        "periodic_orbit": ".slave",
        "regime_map": ".slave",
        "simulate": ".slave",
        "simulate_batch": ".slave",
        "steady_state": ".slave",
        "transfer_function": ".slave",
    },
    (
        "design",
        "grid",
        "identification",
        "magnets",
        "motions",
        "planar",
        "recordings",
        "slave",
        "sweep",
        "toolpath",
    ),
)

__all__ = [
    "BatchResult",
    "ClampParameters",
    "DenHartogSolution",
    "DominantComponent",
    "Events",
    "InputError",
    "LinearisedFriction",
    "MagclampError",
    "ModelNotAvailableError",
    "ParameterError",
    "PeriodicOrbit",
    "RecordingError",
    "RegimeMap",
    "SimulationResult",
    "SteadyState",
    "__version__",
    "den_hartog",
    "dominant_component",
    "equivalent_transfer_function",
    "frequency_response",
    "linearised_friction",
    "nonstop_boundary",
    "nrmse",
    "periodic_orbit",
    "r_squared",
    "regime_map",
    "simulate",
    "simulate_batch",
    "steady_state",
    "transfer_function",
]
