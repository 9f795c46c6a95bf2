"""Linear models: magclamp.simulate against scipy.signal.lsim and control.forced_response.

600,000 samples (60 s at 10 kHz); every method measured in this process the same way, best
of 3 after a warm-up; the answers must agree to 1e-9 relative. Prints the ratios.
"""

from __future__ import annotations

import control
import numpy as np
import scipy.signal

from magclamp import ClampParameters, simulate
from timing import best


def main() -> None:
    p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.909)
    t = np.arange(600_000) / 10_000.0
    u = 2e-3 * np.sin(2 * np.pi * 3.0 * t) + 0.5e-3 * np.sin(2 * np.pi * 31.0 * t)
    num, den = [p.damping, p.stiffness], [p.mass, p.damping, p.stiffness]
    t_ours, res = best(lambda: simulate(p, t, u, "none", initial_position=0.0))
    t_lsim, (_, y_lsim, _) = best(lambda: scipy.signal.lsim((num, den), u, t))
    tf = control.tf(num, den)
    t_ctrl, r_ctrl = best(lambda: control.forced_response(tf, t, u))
    scale = np.max(np.abs(y_lsim))
    err_lsim = np.max(np.abs(res.r2 - y_lsim)) / scale
    err_ctrl = np.max(np.abs(res.r2 - r_ctrl.outputs)) / scale
    assert err_lsim < 1e-9 and err_ctrl < 1e-9, (err_lsim, err_ctrl)
    print(f"linear model, {t.size} samples (60 s at 10 kHz)")
    print(f"  magclamp.simulate(model='none')   {t_ours * 1e3:9.2f} ms")
    for name, tt, err in (
        ("scipy.signal.lsim", t_lsim, err_lsim),
        ("control.forced_response", t_ctrl, err_ctrl),
    ):
        print(
            f"  {name:<33} {tt * 1e3:9.2f} ms   ratio {tt / t_ours:7.1f}x   max rel diff {err:.1e}"
        )


if __name__ == "__main__":
    main()
