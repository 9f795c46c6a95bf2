"""The planar slave's view, drawn on axes it is given (``PlanarResult.plot``)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["draw_batch", "draw_planar"]


def draw_planar(res: Any, ax: Any) -> None:
    """Master and slave paths in the plane (mm), the static dead band around the end."""
    mm = 1e3
    ax.plot(res.master[:, 0] * mm, res.master[:, 1] * mm, color="C0", lw=1.0, label="master")
    ax.plot(res.pose[:, 0] * mm, res.pose[:, 1] * mm, color="C3", lw=1.0, label="slave")
    band = res.params.static_dead_band * mm
    phi = np.linspace(0.0, 2.0 * np.pi, 181)
    end = res.master[-1, :2] * mm
    ax.plot(end[0] + band * np.cos(phi), end[1] + band * np.sin(phi), color="C2", ls="--",
            lw=0.8, label="static dead band at the end")  # fmt: skip
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"max error {res.max_error * mm:.3g} mm", fontsize=10)


def draw_batch(res: Any, ax: Any) -> None:
    """Each case's in-plane distance from the master (mm) against time."""
    mm = 1e3
    for i, r in enumerate(res.results):
        dist = np.hypot(r.error[:, 0], r.error[:, 1])
        ax.plot(r.t, dist * mm, lw=0.8, label=f"case {i}" if i < 10 else None)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("distance slave - master (mm)")
    if len(res) <= 10:
        ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"{len(res)} cases: max error {res.max_error.max() * mm:.3g} mm", fontsize=10)
