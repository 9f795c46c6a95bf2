"""The planar slave against MuJoCo, the physics engine a user would otherwise pick.

The same slave in MuJoCo: a cylinder pad (R = 40 mm) on a plane with elliptic-cone and
torsional friction (condim 4, mu = 0.17, torsional mu 2/3 R mu), normal load mu N / mu
from gravity along the panel normal, slide joints x, y, z and a hinge about z; the
magnets are joint springs (K, K, K_theta) whose rest positions follow the master every
step (qpos_spring), the damping relative to the master as dof damping plus
qfrc_applied = C v_master; timestep 1e-4 s, implicitfast. Two measurements in one
process (issue 11; MuJoCo's creep of held objects is its issue 3328):

1. speed and accuracy on 60 s of 2 mm, 2 Hz master motion along x (stick-slip), against
   the exact 1-D kernel (``simulate(model="coulomb")``) as the reference;
2. creep of a held load (0.6 mu_s N, 0.5 M_max,s, inside the limit surface) over 10 s.

MuJoCo's loop is Python (one mj_step per sample, the master written in between), the way
a MuJoCo user drives a prescribed master; its time is reported with and without that loop
overhead (a bare mj_step loop of the same length).
"""

from __future__ import annotations

import time

import numpy as np

from magclamp import ClampParameters, simulate
from magclamp.planar import PlanarParameters, simulate_planar

M, K, C, FK = 0.67, 14967.0, 0.909, 11.3
INERTIA, KT, R, MU = 1.2e-3, 30.0, 0.04, 0.17


def mujoco_model(damping: float = C):  # type: ignore[no-untyped-def]
    import mujoco

    mut = 2 / 3 * R * MU
    xml = f"""
    <mujoco>
      <option timestep="1e-4" gravity="0 0 -{FK / MU / M}" cone="elliptic"
              integrator="implicitfast"/>
      <worldbody>
        <geom type="plane" size="1 1 0.1" friction="{MU} {mut} 0" condim="4"/>
        <body pos="0 0 0.005">
          <joint type="slide" axis="1 0 0" stiffness="{K}" damping="{damping}"/>
          <joint type="slide" axis="0 1 0" stiffness="{K}" damping="{damping}"/>
          <joint type="slide" axis="0 0 1"/>
          <joint type="hinge" axis="0 0 1" stiffness="{KT}"/>
          <geom type="cylinder" size="{R} 0.005" friction="{MU} {mut} 0" condim="4"/>
          <inertial pos="0 0 0" mass="{M}" diaginertia="{INERTIA / 2} {INERTIA / 2} {INERTIA}"/>
        </body>
      </worldbody>
    </mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    for _ in range(3000):  # settle onto the panel
        mujoco.mj_step(m, d)
    d.qvel[:] = 0.0
    return mujoco, m, d


def mujoco_follow(t: np.ndarray, x: np.ndarray) -> tuple[float, float, np.ndarray]:
    mujoco, m, d = mujoco_model()
    z = float(d.qpos[2])
    d.qpos[:] = [x[0], 0.0, z, 0.0]
    out = np.empty_like(x)
    vm = np.r_[np.diff(x) / np.diff(t), 0.0]
    t0 = time.perf_counter()
    for k in range(x.size):
        out[k] = d.qpos[0]
        m.qpos_spring[0] = x[k]
        d.qfrc_applied[0] = C * vm[k]
        mujoco.mj_step(m, d)
    loop = time.perf_counter() - t0
    t0 = time.perf_counter()
    for _ in range(x.size):
        mujoco.mj_step(m, d)
    bare = time.perf_counter() - t0
    return loop, bare, out


def mujoco_creep(x0: float, th0: float, seconds: float = 10.0) -> tuple[float, float]:
    mujoco, m, d = mujoco_model()
    d.qpos[0], d.qpos[3] = x0, th0
    for _ in range(round(seconds / m.opt.timestep)):
        mujoco.mj_step(m, d)
    return float(d.qpos[0] - x0), float(d.qpos[3] - th0)


def main() -> None:
    try:
        import mujoco
    except ImportError:
        print("mujoco is not installed (pip install -e '.[dev]'): benchmark skipped")
        return
    c = ClampParameters(M, K, C, FK)
    p = PlanarParameters.from_clamp(
        c, inertia=INERTIA, rotational_stiffness=KT, contact_radius=R, rotational_damping=0.0
    )
    t = np.arange(600_001) / 1e4
    x = 2e-3 * np.sin(2 * np.pi * 2.0 * t)
    master = np.column_stack([x, 0 * t, 0 * t])
    simulate_planar(p, t[:100], master[:100])
    ref = simulate(c, t, x, model="coulomb").r2
    t0 = time.perf_counter()
    ours = simulate_planar(p, t, master)
    t_ours = time.perf_counter() - t0
    t_mj, t_bare, mj = mujoco_follow(t, x)
    amp = 0.5 * (ref.max() - ref.min())
    print(f"planar slave vs MuJoCo {mujoco.__version__}, 60 s at 10 kHz, stick-slip along x")
    print(
        f"  magclamp.planar.simulate_planar   {t_ours * 1e3:9.1f} ms   "
        f"max |x - exact 1-D| {np.abs(ours.pose[:, 0] - ref).max() / amp:.2e} of the amplitude"
    )
    print(
        f"  MuJoCo, Python loop (mj_step)     {t_mj * 1e3:9.1f} ms   ratio {t_mj / t_ours:6.1f}x"
        f"   max |x - exact 1-D| {np.abs(mj - ref).max() / amp:.2e} of the amplitude"
    )
    print(
        f"  MuJoCo, bare mj_step loop         {t_bare * 1e3:9.1f} ms   "
        f"ratio {t_bare / t_ours:6.1f}x"
    )
    fs_n = p.static_friction
    x0, th0 = 0.6 * fs_n / K, 0.5 * (2 / 3 * fs_n * R) / KT
    tt = np.arange(100_001) / 1e4
    held = simulate_planar(p, tt, np.zeros((tt.size, 3)), initial_pose=[x0, 0.0, th0])
    dx, dth = mujoco_creep(x0, th0)
    print("held load (0.6 mu_s N, 0.5 M_max,s) over 10 s")
    print(
        f"  magclamp: drift x {abs(held.pose[-1, 0] - x0) * 1e6:.3g} um, "
        f"theta {abs(held.pose[-1, 2] - th0):.3g} rad"
    )
    print(
        f"  MuJoCo:   drift x {abs(dx) * 1e6:.3g} um ({abs(dx) / 10 * 1e6:.3g} um/s), "
        f"theta {abs(dth):.3g} rad"
    )


if __name__ == "__main__":
    main()
