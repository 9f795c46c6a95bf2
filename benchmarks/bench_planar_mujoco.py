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
2. creep of a held load (0.6 mu_s N, 0.5 M_max,s, inside the limit surface) over 10 s;
3. speed on the rotating case of ``bench_planar.py`` (issue 19): 60 s of x (2 mm, 2 Hz)
   with rotation (0.01 rad, 1.3 Hz) on its clamp (50 mm pad, I = 2e-3 kg m^2,
   K_theta = 20 N m/rad, mu N = 11.3 N: MuJoCo has one friction coefficient), the hinge
   spring's rest angle following the master; ours with the ellipsoid (MuJoCo's own
   elliptic cone with torsion) and the exact disc, and how far MuJoCo's slave is from ours.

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


def mujoco_model(  # type: ignore[no-untyped-def]
    damping: float = C,
    radius: float = R,
    inertia: float = INERTIA,
    kt: float = KT,
    rot_damping: float = 0.0,
):
    import mujoco

    mut = 2 / 3 * radius * MU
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
          <joint type="hinge" axis="0 0 1" stiffness="{kt}" damping="{rot_damping}"/>
          <geom type="cylinder" size="{radius} 0.005" friction="{MU} {mut} 0" condim="4"/>
          <inertial pos="0 0 0" mass="{M}" diaginertia="{inertia / 2} {inertia / 2} {inertia}"/>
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


def mujoco_rotating(t: np.ndarray, master: np.ndarray, cth: float) -> tuple[float, np.ndarray]:
    mujoco, m, d = mujoco_model(radius=0.05, inertia=2e-3, kt=20.0, rot_damping=cth)
    z = float(d.qpos[2])
    d.qpos[:] = [master[0, 0], 0.0, z, master[0, 2]]
    out = np.empty((t.size, 2))
    vm = np.vstack([np.diff(master, axis=0) / np.diff(t)[:, None], np.zeros((1, 3))])
    t0 = time.perf_counter()
    for k in range(t.size):
        out[k] = d.qpos[0], d.qpos[3]
        m.qpos_spring[0] = master[k, 0]
        m.qpos_spring[3] = master[k, 2]
        d.qfrc_applied[0] = C * vm[k, 0]
        d.qfrc_applied[3] = cth * vm[k, 2]
        mujoco.mj_step(m, d)
    return time.perf_counter() - t0, out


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
    # 3. the rotating case of bench_planar.py
    rot = np.column_stack([x, 0 * t, 0.01 * np.sin(2 * np.pi * 1.3 * t)])
    print("the rotating case (x 2 mm at 2 Hz, rotation 0.01 rad at 1.3 Hz), 60 s at 10 kHz")
    mine = {}
    for contact in ("ellipsoid", "disc"):
        q = PlanarParameters.from_clamp(
            c, inertia=2e-3, rotational_stiffness=20.0, contact_radius=0.05, contact=contact
        )
        simulate_planar(q, t[:100], rot[:100])
        best_t = np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            res = simulate_planar(q, t, rot)
            best_t = min(best_t, time.perf_counter() - t0)
        mine[contact] = (best_t, res)
        print(f"  magclamp.planar, {contact:9s}         {best_t * 1e3:9.1f} ms")
    cth = mine["disc"][1].params.rotational_damping
    t_rot, mj_rot = mujoco_rotating(t, rot, cth)
    t_ell, r_ell = mine["ellipsoid"]
    print(
        f"  MuJoCo, Python loop (mj_step)     {t_rot * 1e3:9.1f} ms   "
        f"ratio {t_rot / t_ell:6.1f}x our ellipsoid, {t_rot / mine['disc'][0]:6.1f}x our disc"
    )
    dx = np.abs(mj_rot[:, 0] - r_ell.pose[:, 0]).max()
    dth = np.abs(mj_rot[:, 1] - r_ell.pose[:, 2]).max()
    print(
        f"  MuJoCo against our ellipsoid: max |x diff| {dx * 1e6:.1f} um, "
        f"max |theta diff| {dth * 1e3:.3f} mrad"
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
