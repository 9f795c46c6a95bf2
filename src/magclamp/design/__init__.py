"""Inverse design: which magnets and pad let this program run at this feed on every panel.

A spec (:mod:`.spec`) names the fixed part (the program, its feed and tolerance, the
panel range, the slave's mass model), the free variables (grade, diameter, height,
magnets per set, set radius, pad radius, friction coefficient), the objective (lightest
slave, smallest attraction, largest margin) and the constraints. :func:`search` answers
with every design it evaluated, the best one and the Pareto front of mass against
margin, each certified on a 4x finer grid of panels, and the paper's clamp judged alike.
"""

from __future__ import annotations

from .evaluate import evaluate, layout_of, slave_mass
from .search import DesignResult, search
from .spec import VARIABLES, DesignSpec, parse_design_spec, read_design_spec

__all__ = [
    "VARIABLES",
    "DesignResult",
    "DesignSpec",
    "evaluate",
    "layout_of",
    "parse_design_spec",
    "read_design_spec",
    "search",
    "slave_mass",
]
