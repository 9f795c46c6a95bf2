"""The planar kernel against the exact 1-D kernel on the same samples (issue 11: <= 40x).

60 s at 10 kHz of 2 mm, 2 Hz master motion along x on the paper's clamp (stick-slip),
both compiled and warmed first; best of 5 in one process.
"""

from __future__ import annotations

import time

import numpy as np

from magclamp import ClampParameters, simulate
from magclamp.planar import PlanarParameters, simulate_planar, simulate_planar_batch


def best(fn, repeat=5):
    out = None
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    c = ClampParameters(0.67, 14967.0, 0.909, 11.3)
    p = PlanarParameters.from_clamp(
        c, inertia=1.2e-3, rotational_stiffness=30.0, contact_radius=0.04
    )
    t = np.arange(600_001) / 1e4
    x = 2e-3 * np.sin(2 * np.pi * 2.0 * t)
    master = np.column_stack([x, np.zeros_like(t), np.zeros_like(t)])
    simulate(c, t[:100], x[:100], model="coulomb")
    simulate_planar(p, t[:100], master[:100])
    t1, one = best(lambda: simulate(c, t, x, model="coulomb"))
    t2, pl = best(lambda: simulate_planar(p, t, master))
    diff = float(np.abs(pl.pose[:, 0] - one.r2).max())
    print("planar vs 1-D kernel, 600000 samples (60 s at 10 kHz), stick-slip, best of 5")
    print(f"  magclamp.simulate(model='coulomb')   {t1 * 1e3:9.2f} ms")
    print(
        f"  magclamp.planar.simulate_planar      {t2 * 1e3:9.2f} ms   ratio {t2 / t1:6.1f}x"
        f" (goal <= 40x)   max |x diff| {diff * 1e6:.3f} um"
    )
    # a batch of 8 cases (10 s each, friction scattered) in threads against one by one
    n = 100_001
    plist = [
        PlanarParameters.from_clamp(
            ClampParameters(0.67, 14967.0, 0.909, fk),
            inertia=1.2e-3,
            rotational_stiffness=30.0,
            contact_radius=0.04,
        )
        for fk in np.linspace(6.0, 14.0, 8)
    ]
    sub = master[:n]
    t_one, _ = best(lambda: [simulate_planar(q, t[:n], sub) for q in plist], repeat=3)
    t_b1, _ = best(lambda: simulate_planar_batch(plist, t[:n], sub, workers=1), repeat=3)
    t_bn, _ = best(lambda: simulate_planar_batch(plist, t[:n], sub), repeat=3)
    print("planar batch, 8 cases of 10 s at 10 kHz, best of 3")
    print(f"  one by one                           {t_one * 1e3:9.2f} ms")
    print(f"  simulate_planar_batch, 1 thread      {t_b1 * 1e3:9.2f} ms")
    print(
        f"  simulate_planar_batch, all threads   {t_bn * 1e3:9.2f} ms   "
        f"{t_one / t_bn:4.2f}x over one by one"
    )


if __name__ == "__main__":
    main()
