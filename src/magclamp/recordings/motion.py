"""A channel of a recording read as the master's motion along a line."""

from __future__ import annotations

from pathlib import Path

from ..motions import MasterMotion
from .base import channel_si
from .registry import read_recording

__all__ = ["read_motion_channel"]


def read_motion_channel(
    path: Path | str, channel: str | None, *, fs: float | None = None
) -> MasterMotion:
    """Read one channel of a recording as a master motion (displacement in m)."""
    rec = read_recording(path, fs=fs)
    name, x = channel_si(rec, channel, "displacement", check_clipping=False)
    return MasterMotion(rec.t, x, f"{rec.source}, channel {name}")
