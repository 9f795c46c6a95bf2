"""Toolpaths: G-code, polylines, robot segment lists and pockets, and their time laws.

A reader turns a program into a :class:`Toolpath` (moves in SI with their source line);
:func:`plan` turns a toolpath into a sampled master pose under feed and acceleration
limits; :func:`follow` runs the slave along it and answers: does it follow, how far off,
where, and how fast may the program run.
"""

from __future__ import annotations

from .follow import FollowResult, follow
from .gcode import parse_gcode, read_gcode
from .geometry import Arc, Dwell, Line, Toolpath
from .timelaw import CORNERS, Trajectory, plan

__all__ = [
    "CORNERS",
    "Arc",
    "Dwell",
    "FollowResult",
    "Line",
    "Toolpath",
    "Trajectory",
    "follow",
    "parse_gcode",
    "plan",
    "read_gcode",
]
