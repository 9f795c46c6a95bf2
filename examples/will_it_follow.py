"""Will the slave follow this motion at this panel thickness, and by how much will it trail?

For panels of 1 to 6 mm (with the paper's 2.5 mm of pads), the clamp's parameters come
from the paper's measured tables (fits of Tables 1 and 2; the 1 mm panel, a 3.5 mm gap,
extrapolates them below the 5 mm they start at); a machine moving the master back and
forth at 3 Hz over 4 mm, and a feed at 20 mm/s, are simulated with the exact stick-slip
model.

Run: python examples/will_it_follow.py
"""

from __future__ import annotations

import numpy as np

from magclamp import simulate, steady_state
from magclamp.magnets import gap_parameters
from magclamp.motions import ramp


def main() -> list[dict[str, float]]:
    rows = []
    print(
        f"{'panel':>6} {'K N/m':>8} {'F_k N':>6}  {'regime':<11} {'X/Y':>5} {'max err':>8} "
        f"{'feed err':>9}"
    )
    for panel in (1e-3, 2.54e-3, 4e-3, 6e-3):
        gp = gap_parameters(panel)
        p = gp.params
        st = steady_state(p, 4e-3, 3.0)
        feed = ramp(0.020, 1.0, 10_000.0)
        err = simulate(p, feed.t, feed.r1).error[-2000:]  # the last 0.2 s of the feed
        rows.append(
            {
                "panel": panel,
                "stiffness": p.stiffness,
                "friction": p.friction_force,
                "ratio": st.amplitude_simulated / 4e-3,
                "max_error": st.max_error,
                "feed_error": float(np.mean(err)),
            }
        )
        print(
            f"{panel * 1e3:5.2f}mm {p.stiffness:8.0f} {p.friction_force:6.2f}  "
            f"{st.regime:<11} {st.amplitude_simulated / 4e-3:5.2f} "
            f"{st.max_error * 1e3:6.2f}mm {np.mean(err) * 1e3:7.2f}mm"
        )
    print(
        "X/Y: slave over master amplitude at 4 mm, 3 Hz; max err: largest |r2 - r1| there; "
        "feed err: mean r2 - r1 at 20 mm/s (negative: the slave trails)."
    )
    return rows


if __name__ == "__main__":
    main()
