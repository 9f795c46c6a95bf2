"""The planar kernel against the exact 1-D kernel on the same samples (issue 19: <= 40x).

60 s at 10 kHz (600 000 samples) on the clamp of issue 19: the paper's 0.67 kg,
14 967 N/m, 0.909 N s/m, mu_k N = 11.3 N, mu_s N = 13 N, a 50 mm pad, I = 2e-3 kg m^2,
K_theta = 20 N m/rad. Master: 2 mm at 2 Hz along x; with y, 1.5 mm at 1.7 Hz; with
rotation, 0.01 rad at 1.3 Hz: stick-slip throughout. Every contact model (disc, annulus
R_i = 20 mm, three pads at 50 mm, ellipsoid), every row against
``simulate(model="coulomb")`` on the x motion, all compiled and warmed first, every
contender best of 3 in one process.
"""

from __future__ import annotations

import math

import numpy as np

from magclamp import ClampParameters, simulate
from magclamp.planar import PlanarParameters, simulate_planar, simulate_planar_batch
from timing import best

REPEAT = 3
CLAMP = ClampParameters(0.67, 14967.0, 0.909, 11.3, static_friction_force=13.0)
CONTACTS = {
    "disc": {},
    "annulus": {"inner_radius": 0.02},
    "pads": {"pads": tuple((0.05 * math.cos(a), 0.05 * math.sin(a)) for a in (0, 2.1, 4.2))},
    "ellipsoid": {},
}


def params(contact: str) -> PlanarParameters:
    return PlanarParameters.from_clamp(
        CLAMP,
        inertia=2e-3,
        rotational_stiffness=20.0,
        contact_radius=0.05,
        contact=contact,
        **CONTACTS[contact],
    )


def masters(t: np.ndarray) -> dict[str, np.ndarray]:
    x = 2e-3 * np.sin(2 * np.pi * 2.0 * t)
    y = 1.5e-3 * np.sin(2 * np.pi * 1.7 * t + 0.4)
    th = 0.01 * np.sin(2 * np.pi * 1.3 * t)
    z = np.zeros_like(t)
    return {
        "x only": np.column_stack([x, z, z]),
        "x and y": np.column_stack([x, y, z]),
        "x, rotation": np.column_stack([x, z, th]),
        "x, y, rotation": np.column_stack([x, y, th]),
    }


def main() -> None:
    t = np.arange(600_001) / 1e4
    ms = masters(t)
    x = ms["x only"][:, 0]
    simulate(CLAMP, t[:100], x[:100], model="coulomb")
    t1, one = best(lambda: simulate(CLAMP, t, x, model="coulomb"))
    print(f"planar vs 1-D kernel, 600000 samples (60 s at 10 kHz), stick-slip, best of {REPEAT}")
    print(f"  magclamp.simulate(model='coulomb'), x     {t1 * 1e3:9.2f} ms")
    worst = 0.0
    for contact in CONTACTS:
        p = params(contact)
        for name, m in ms.items():
            simulate_planar(p, t[:100], m[:100])  # compiled before timing
            tp, r = best(lambda p=p, m=m: simulate_planar(p, t, m))
            extra = ""
            if name == "x only" and contact != "pads":
                extra = f"   max |x - 1-D| {np.abs(r.pose[:, 0] - one.r2).max() * 1e6:.3f} um"
            worst = max(worst, tp / t1)
            print(
                f"  {contact:9s} {name:15s}                 {tp * 1e3:9.2f} ms   "
                f"ratio {tp / t1:6.1f}x{extra}{'' if r.converged else '  NOT CONVERGED'}"
            )
    print(f"  worst ratio {worst:.1f}x (goal <= 40x)")
    # a batch of 8 cases (10 s each, friction scattered) in threads against one by one
    n = 100_001
    plist = [
        PlanarParameters.from_clamp(
            ClampParameters(0.67, 14967.0, 0.909, fk),
            inertia=2e-3,
            rotational_stiffness=20.0,
            contact_radius=0.05,
        )
        for fk in np.linspace(6.0, 14.0, 8)
    ]
    sub = ms["x, y, rotation"][:n]
    t_one, _ = best(lambda: [simulate_planar(q, t[:n], sub) for q in plist])
    t_b1, _ = best(lambda: simulate_planar_batch(plist, t[:n], sub, workers=1))
    t_bn, _ = best(lambda: simulate_planar_batch(plist, t[:n], sub))
    print(f"planar batch, 8 cases of 10 s at 10 kHz with rotation, best of {REPEAT}")
    print(f"  one by one                           {t_one * 1e3:9.2f} ms")
    print(f"  simulate_planar_batch, 1 thread      {t_b1 * 1e3:9.2f} ms")
    print(
        f"  simulate_planar_batch, all threads   {t_bn * 1e3:9.2f} ms   "
        f"{t_one / t_bn:4.2f}x over one by one"
    )


if __name__ == "__main__":
    main()
