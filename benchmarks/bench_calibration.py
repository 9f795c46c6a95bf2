"""Is the probability of following calibrated? 200 virtual labs (issue 36).

Each lab is a true clamp drawn around the paper's (stiffness x LN(0, 0.08), damping x
LN(0, 0.25), kinetic friction N(11.3 N, 1.0 N)). Its two recordings are synthesised by
the independent reference integrator (``solve_ivp`` with event-located stick-slip
transitions, not the kernel that ``follow`` runs), with 1 % noise and 16-bit quantisation:

- an impact test of the slave hung free of the panel (no friction): ``identify`` gives
  the stiffness and damping with their joint covariance;
- a hand test on the panel (master pushed and pulled): ``validate --fit friction`` gives
  the friction force with its variance (the accelerometers' noise carried through the
  measurement, ``validation.noise_covariance``; the residuals' serial correlation,
  ``validation.serial_covariance``, where the noise does not explain the residuals).

The lab's uncertainty is then the joint normal of the three (identify's covariance, and
the friction's interval as its standard deviation), and ``probability_of_following``
predicts the probability that the slot program is followed within a tolerance near the
boundary (the nominal clamp's max error). The truth: ``follow`` with the true clamp.

Printed: the reliability diagram (predicted against observed frequency in bins), the
Brier score against that of the point verdict (the identified clamp's own verdict, 0 or
1), and the coverage of the predicted 90 % interval of the max error (5-95 %).

Run: ``python benchmarks/bench_calibration.py [labs] [samples] [first]`` (default 200, 48
and :data:`FIRST_LAB`; ``first`` is the first lab's seed, for a further set of labs).
"""

from __future__ import annotations

import itertools
import math
import sys
import time
from dataclasses import dataclass

import numpy as np

PANEL = 5.04e-3  # the paper's gap whose hand test the paper shows
MASS = 0.67
#: The labs' seeds, apart from those of the 90 labs (noise seeds 0-89, clamps 1000-1089)
#: on which the hand fit's interval rule (``validation.serial_covariance``) was chosen,
#: and from the 200 (10 000-10 199) that showed the first rule's intervals too wide
#: (98 % coverage): these labs are held out from both choices. A second held-out set,
#: 30 000-30 199, was run on 21 Dec with the rule unchanged, to be reported pooled with
#: the first (decided before it ran: the 400 labs' coverage judged against 87-93 %); it
#: was 96.5 %, too wide. The hand fit's variance then came from the accelerometers' noise
#: (``validation.noise_covariance``, checked on the development labs 1000-1007 by
#: ``bench_fit_interval.py``), and a third held-out set, 40 000-40 199, is the one it is
#: judged on (decided before it ran: against the issue's 86-94 % for 200 labs).
FIRST_LAB = 40_000
SLOT = "G21 G90\nG0 X0 Y0\nG1 X40 F3000\nG1 Y5\nG1 X0\nG1 Y10\nG1 X40\n"


@dataclass(frozen=True)
class Clamp:
    """The planar clamp of a 1-D clamp at the panel, linear wrench (picklable)."""

    def __call__(self, values: dict[str, float]):  # type: ignore[no-untyped-def]
        from magclamp import ClampParameters
        from magclamp.planar import PlanarParameters

        c = ClampParameters(MASS, values["stiffness"], max(values["damping"], 0.0),
                            max(values["friction_force"], 0.0))  # fmt: skip
        return PlanarParameters.for_panel(PANEL, clamp=c, wrench="linear")[0]


def _lab(args: tuple[int, int, float]) -> dict[str, float] | str:
    """One lab: identify, predict, and the truth. A string says why the lab failed."""
    from dataclasses import replace

    from magclamp import ClampParameters
    from magclamp.identification import identify
    from magclamp.synth import synth_hand, synth_impact
    from magclamp.toolpath import TimeLaw, follow, parse_gcode
    from magclamp.uncertainty import Uncertainty, probability_of_following
    from magclamp.validation import validate

    seed, samples, tol = args
    rng = np.random.default_rng(seed)
    k = 14967.0 * math.exp(rng.normal(0, 0.08))
    c = 0.909 * math.exp(rng.normal(0, 0.25))
    fk = max(rng.normal(11.3, 1.0), 1.0)
    truth = ClampParameters(MASS, k, c, fk)
    try:
        imp = synth_impact(truth.with_(friction_force=0.0), noise=0.01, seed=seed, hits=1,
                           duration=1.2, fs=5000.0, integrator="reference")  # fmt: skip
        ident = identify(imp.recording, MASS, hammer="hammer", sensitivity=imp.accel_sensitivity,
                         hammer_sensitivity=imp.hammer_sensitivity)  # fmt: skip
        if ident.covariance is None:
            return "identify gave no covariance"
        hand = synth_hand(truth, duration=3.0, fs=5000.0, seed=seed, integrator="reference")
        start = ClampParameters(MASS, ident.stiffness, ident.damping, 8.0)
        val = validate(hand.recording, start, sensitivity=hand.sensitivity, fit=("friction",))
        assert val.fit is not None
        f_hat = val.fit.params.friction_force
    except Exception as exc:  # a lab whose recordings do not identify: counted, shown
        return f"lab {seed}: {type(exc).__name__}: {exc}"
    from scipy import stats

    # the fit's variance, as ``follow --uncertainty hand.json`` reads it
    sd_f = math.sqrt(val.fit.covariance["friction_force"]["friction_force"])
    q90 = float(stats.t.ppf(0.95, val.fit.degrees_of_freedom))
    cov = np.array(ident.covariance, dtype=float)
    cov[2, :] = cov[:, 2] = 0.0
    cov[2, 2] = sd_f**2
    mean = np.array([ident.stiffness, ident.damping, f_hat])
    unc = Uncertainty((), identification={"lab": seed}, mean=mean, covariance=cov,
                      source=f"lab {seed}")  # fmt: skip
    path = parse_gcode(SLOT)
    law = TimeLaw()
    make = Clamp()
    prob = probability_of_following(path, make, unc, law, tol, samples=samples, seed=seed)
    at_mean = dict(zip(("stiffness", "damping", "friction_force"), mean, strict=True))
    point = replace(follow(path, make(at_mean), law), tolerance=tol)
    true_run = replace(follow(path, make({"stiffness": k, "damping": c, "friction_force": fk}),
                              law), tolerance=tol)  # fmt: skip
    q = prob.max_error_quantiles
    return {
        "p": prob.probability,
        "point": float(point.verdict == "follows"),
        "truth": float(true_run.verdict == "follows"),
        "covered": float(q["5"] <= true_run.max_error <= q["95"]),
        "f_covered": float(abs(f_hat - fk) <= q90 * sd_f),
        "noise_basis": float(val.fit.basis == "noise"),
        "k_err": (ident.stiffness - k) / k,
        "f_err": (f_hat - fk) / fk,
    }


def main() -> None:
    from magclamp import ClampParameters
    from magclamp.parallel import run_tasks
    from magclamp.toolpath import TimeLaw, follow, parse_gcode

    labs = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    samples = int(sys.argv[2]) if len(sys.argv) > 2 else 48
    first = int(sys.argv[3]) if len(sys.argv) > 3 else FIRST_LAB
    nominal = Clamp()({"stiffness": 14967.0, "damping": 0.909, "friction_force": 11.3})
    tol = follow(parse_gcode(SLOT), nominal, TimeLaw()).max_error  # the boundary
    del ClampParameters
    t0 = time.perf_counter()
    out = run_tasks(_lab, [(first + s, samples, tol) for s in range(labs)],
                    engine="processes", workers=2)  # fmt: skip
    took = time.perf_counter() - t0
    ok = [r for r in out if isinstance(r, dict)]
    failed = [r for r in out if isinstance(r, str)]
    print(f"{labs} virtual labs, {samples} samples each, tolerance {tol * 1e3:.4f} mm (the "
          f"nominal clamp's max error on the slot), seeds {first}-{first + labs - 1}: "
          f"{took:.0f} s on 2 processes")  # fmt: skip
    if failed:
        print(f"{len(failed)} labs did not identify:")
        for why in failed:
            print(f"  {why}")
    p = np.array([r["p"] for r in ok])
    y = np.array([r["truth"] for r in ok])
    pt = np.array([r["point"] for r in ok])
    cov = np.array([r["covered"] for r in ok])
    print("reliability (predicted probability bin: labs, mean predicted, observed frequency)")
    edges = np.linspace(0, 1, 6)
    for a, b in itertools.pairwise(edges):
        m = (p >= a) & ((p < b) if b < 1 else (p <= b))
        if m.any():
            print(
                f"  {a:.1f}-{b:.1f}: {int(m.sum()):3d} labs, {p[m].mean():.3f}, {y[m].mean():.3f}"
            )
    brier, brier_point = float(np.mean((p - y) ** 2)), float(np.mean((pt - y) ** 2))
    print(f"Brier score: {brier:.4f} (the point verdict's: {brier_point:.4f})")
    print(f"coverage of the 90 % interval of max error: {cov.mean():.1%} of {len(ok)} labs "
          "(calibrated: 86-94 % for 200)")  # fmt: skip
    fc = np.array([r["f_covered"] for r in ok])
    nb = np.mean([r["noise_basis"] for r in ok])
    print(f"the hand fit's 90 % interval of the friction held the truth in {fc.mean():.1%} "
          f"(from the accelerometers' noise in {nb:.0%} of labs, else the residuals)")  # fmt: skip
    ke = np.array([r["k_err"] for r in ok])
    fe = np.array([r["f_err"] for r in ok])
    print(
        f"identification errors: stiffness {np.mean(ke):+.2%} +- {np.std(ke):.2%}, "
        f"friction {np.mean(fe):+.2%} +- {np.std(fe):.2%}"
    )


if __name__ == "__main__":
    main()
