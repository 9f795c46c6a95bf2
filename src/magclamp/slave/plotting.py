"""The 1-D slave's views, drawn on axes they are given (``SimulationResult.plot`` ...)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["draw_batch", "draw_simulation", "draw_steady_state"]


def draw_simulation(res: Any, ax: Any) -> None:
    """Master and slave displacement (mm) against time, the stuck spans shaded."""
    mm = 1e3
    ax.plot(res.t, res.r1 * mm, color="C0", lw=0.9, label="master $r_1$")
    ax.plot(res.t, res.r2 * mm, color="C3", lw=0.9, label="slave $r_2$")
    stuck = np.asarray(res.stuck, dtype=bool)
    if stuck.any():
        edges = np.flatnonzero(np.diff(np.r_[0, stuck.astype(np.int8), 0]))
        for a, b in zip(edges[::2], edges[1::2], strict=True):
            ax.axvspan(res.t[a], res.t[min(b, res.t.size - 1)], color="0.9", lw=0)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("displacement (mm)")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"{res.model}: max error {res.max_error * mm:.3g} mm", fontsize=10)


def draw_steady_state(res: Any, ax: Any) -> None:
    """The slave's steady amplitude by each method (mm), beside the master's."""
    mm = 1e3
    rows = [
        ("master", res.master_amplitude),
        ("exact (Den Hartog)", res.amplitude_exact),
        ("periodic orbit", res.amplitude_simulated),
        ("equivalent damping", res.amplitude_equivalent),
        ("Eq. (6) as printed", res.amplitude_paper_formula),
    ]
    names = [n for n, v in rows if v is not None]
    values = [v * mm for _, v in rows if v is not None]
    ax.barh(names, values, color=["C0"] + ["C3"] * (len(values) - 1))
    ax.invert_yaxis()
    ax.set_xlabel("amplitude (mm)")
    ax.set_title(f"{res.regime} at {res.frequency:g} Hz", fontsize=10)


def draw_batch(res: Any, ax: Any) -> None:
    """Each case's error ``r2 - r1`` (mm) against time."""
    mm = 1e3
    for i, e in enumerate(res.r2 - res.r1):
        ax.plot(res.t, e * mm, lw=0.8, label=f"case {i}" if i < 10 else None)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("error $r_2 - r_1$ (mm)")
    if len(res.r1) <= 10:
        ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"{len(res.r1)} cases: max error {res.max_error.max() * mm:.3g} mm", fontsize=10)
