"""The compiled pass over a sampled signal that :func:`magclamp.grid.check_time` makes."""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def scan_grid(t: np.ndarray, u: np.ndarray) -> tuple[int, int, int, float]:
    """One pass over a sampled signal.

    Returns the first index where ``t`` is not finite, where ``u`` is not finite, where
    ``t`` fails to increase (each -1 when none), and the largest deviation of a step
    from the mean step.
    """
    n = t.shape[0]
    bad_t = -1
    bad_u = -1
    bad_inc = -1
    dt = (t[n - 1] - t[0]) / (n - 1)
    dev = 0.0
    for k in range(n):
        if bad_t < 0 and not math.isfinite(t[k]):
            bad_t = k
        if bad_u < 0 and not math.isfinite(u[k]):
            bad_u = k
        if k > 0:
            h = t[k] - t[k - 1]
            if bad_inc < 0 and not h > 0.0:
                bad_inc = k
            dev = max(dev, abs(h - dt))
    return bad_t, bad_u, bad_inc, dev
