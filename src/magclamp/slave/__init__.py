"""The 1-D slave: transfer functions, exact steady state, shooting and simulation.

The paper's base-excited model (Eq. 1-7) and its exact Coulomb-friction solutions. The
compiled kernels (:mod:`magclamp.slave._kernels`) are pure array functions; the classes
and functions here validate inputs and assemble result objects around them.
"""

from __future__ import annotations

from ..motions import MasterMotion
from .periodic import PeriodicOrbit, periodic_orbit
from .simulation import MODELS, BatchResult, Events, SimulationResult, simulate, simulate_batch
from .steady import (
    AmplitudeSweep,
    DenHartogSolution,
    RegimeMap,
    SteadyState,
    amplitude_sweep,
    den_hartog,
    nonstop_boundary,
    regime_map,
    steady_state,
)
from .transfer import (
    LinearisedFriction,
    equivalent_transfer_function,
    frequency_response,
    linearised_friction,
    transfer_function,
)

__all__ = [
    "MODELS",
    "AmplitudeSweep",
    "BatchResult",
    "DenHartogSolution",
    "Events",
    "LinearisedFriction",
    "MasterMotion",
    "PeriodicOrbit",
    "RegimeMap",
    "SimulationResult",
    "SteadyState",
    "amplitude_sweep",
    "den_hartog",
    "equivalent_transfer_function",
    "frequency_response",
    "linearised_friction",
    "nonstop_boundary",
    "periodic_orbit",
    "regime_map",
    "simulate",
    "simulate_batch",
    "steady_state",
    "transfer_function",
]
