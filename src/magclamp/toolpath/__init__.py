"""Toolpaths: G-code, polylines, robot segment lists and pockets, and their time laws.

A reader turns a program into a :class:`Toolpath` (moves in SI with their source line);
:func:`plan` turns a toolpath into a sampled master pose under feed and acceleration
limits; :func:`follow` runs the slave along it and answers: does it follow, how far off,
where, and how fast may the program run; :func:`optimize_feeds` gives every line the
fastest feed that keeps the slave within tolerance.
"""

from __future__ import annotations

from .follow import FollowResult, follow
from .gcode import parse_gcode, read_gcode
from .geometry import Arc, Dwell, Line, Toolpath
from .optimize import FeedChange, OptimizeResult, optimize_feeds
from .timelaw import CORNERS, Trajectory, plan
from .writers import rewrite_gcode_feeds, rewrite_polyline_feeds, write_gcode

__all__ = [
    "CORNERS",
    "Arc",
    "Dwell",
    "FeedChange",
    "FollowResult",
    "Line",
    "OptimizeResult",
    "Toolpath",
    "Trajectory",
    "follow",
    "optimize_feeds",
    "parse_gcode",
    "plan",
    "read_gcode",
    "rewrite_gcode_feeds",
    "rewrite_polyline_feeds",
    "write_gcode",
]
