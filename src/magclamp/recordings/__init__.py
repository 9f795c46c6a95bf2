"""Recordings: channels on one time base, one module per file format behind one registry.

:func:`read_recording` picks the reader by suffix (:data:`FORMATS`); :func:`channel_si`
turns a channel into SI with its declared unit or a sensor sensitivity.
"""

from __future__ import annotations

from .base import SI_OF_KIND, STANDARD_GRAVITY, Recording, channel_si, parse_sensitivity
from .motion import read_motion_channel
from .registry import FORMATS, SUFFIXES, Format, format_for, read_recording, write_recording

__all__ = [
    "FORMATS",
    "SI_OF_KIND",
    "STANDARD_GRAVITY",
    "SUFFIXES",
    "Format",
    "Recording",
    "channel_si",
    "format_for",
    "parse_sensitivity",
    "read_motion_channel",
    "read_recording",
    "write_recording",
]
