"""The 1-D master motions, where the slave's users first looked for them.

They live on the ground floor (:mod:`magclamp.motions`, :mod:`magclamp.grid`) and the
recorded ones in :mod:`magclamp.recordings`; this module re-exports them.
"""

from __future__ import annotations

from ..grid import MAX_SAMPLES, sample_grid
from ..motions import MasterMotion, chirp, hand_motion, ramp, sine
from ..recordings.motion import read_motion_channel

__all__ = [
    "MAX_SAMPLES",
    "MasterMotion",
    "chirp",
    "hand_motion",
    "ramp",
    "read_motion_channel",
    "sample_grid",
    "sine",
]
