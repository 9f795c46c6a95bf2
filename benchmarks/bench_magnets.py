"""The whole clamp (9 x 9 = 81 magnet pairs): axial force and lateral stiffness at 50 gaps.

magclamp's Bessel-integral sums against magpylib.getFT (the stiffness by a central
difference of magpylib's lateral force), each meshing's error measured against magclamp
(converged to ~1e-12), in one process. The ratio is quoted at the coarsest meshing whose
error is within 1e-3, i.e. at equal or better accuracy for magclamp.
"""

from __future__ import annotations

import time

import magpylib as magpy
import numpy as np

from magclamp.magnets import MagnetLayout, magnet_forces

D = H = 12.7e-3
J = 1.3
GAPS = np.linspace(4e-3, 20e-3, 50)


def magpylib_clamp(lay, meshing, ds=2e-5):
    src = [
        magpy.magnet.Cylinder(dimension=(D, H), polarization=(0, 0, J), position=(*m.position, 0))
        for m in lay.master
    ]

    def force(dx):
        tgt = [
            magpy.magnet.Cylinder(
                dimension=(D, H),
                polarization=(0, 0, J),
                position=[(m.position[0] + dx, m.position[1], -(H + g)) for g in GAPS],
            )
            for m in lay.slave
        ]
        f, _ = magpy.getFT(src, tgt, meshing=meshing)
        return np.asarray(f).sum(axis=(0, 2))  # (sources, path, targets, 3) -> (gaps, 3)

    f0 = force(0.0)
    k = -(force(ds)[:, 0] - force(-ds)[:, 0]) / (2 * ds)
    return f0[:, 2], k


def main() -> None:
    lay = MagnetLayout.clamp(D, H, J)
    magnet_forces(lay, GAPS)
    t0 = time.perf_counter()
    reps = 20
    for _ in range(reps):
        ours = magnet_forces(lay, GAPS)
    t_ours = (time.perf_counter() - t0) / reps
    print(f"clamp, 81 pairs, 50 gaps ({GAPS[0] * 1e3:g}-{GAPS[-1] * 1e3:g} mm): F_z and K_r")
    print(f"  magclamp.magnet_forces        {t_ours * 1e3:9.2f} ms")
    quoted = None
    for meshing in (500, 2000):
        t0 = time.perf_counter()
        fz, k = magpylib_clamp(lay, meshing)
        t_mp = time.perf_counter() - t0
        err = max(
            np.max(np.abs(fz / ours.axial_force - 1)),
            np.max(np.abs(k / ours.lateral_stiffness - 1)),
        )
        print(
            f"  magpylib.getFT meshing={meshing:<5}  {t_mp * 1e3:9.1f} ms   max rel diff "
            f"{err:.1e}   ratio {t_mp / t_ours:7.0f}x"
        )
        if quoted is None and err <= 1e-3:
            quoted = (meshing, t_mp / t_ours)
    if quoted:
        print(f"  at equal accuracy (1e-3, meshing {quoted[0]}): magclamp {quoted[1]:.0f}x faster")


if __name__ == "__main__":
    main()
