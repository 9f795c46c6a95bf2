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
    """Read one channel of a recording as a master motion (displacement in m).

    Parameters
    ----------
    path : path-like
        A recording in any format of :data:`magclamp.recordings.FORMATS`.
    channel : str or None
        The displacement channel (None: the only channel).
    fs : float, optional
        Sample rate in Hz, for formats that do not store their time base.

    Returns
    -------
    MasterMotion
    """
    rec = read_recording(path, fs=fs)
    name, x = channel_si(rec, channel, "displacement", check_clipping=False)
    return MasterMotion(rec.t, x, f"{rec.source}, channel {name}")
