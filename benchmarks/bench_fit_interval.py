"""Is the hand fit's friction interval the right width? Each lab's own truth, by repetition.

The calibration benchmark (``bench_calibration.py``) judges the interval across labs, where
each lab's error mixes the noise, the integration pipeline and the identification. Here
the question is narrower and has an exact answer by Monte Carlo: one lab (a true clamp and
one hand motion, synthesised by the independent reference integrator without noise), the
same recording ``reps`` times with fresh 1 % accelerometer noise, each fitted by
``validate --fit friction`` at the true stiffness and damping. The spread of the fitted
friction over the repetitions is the lab's true standard error; the interval's is its
half-width over its t quantile. Printed per lab: the true spread, the fits' bias, the
ratio of the mean estimated variance to the true one (as a ratio of standard deviations),
and the share of the 90 % intervals that hold the true friction, for the library's rule
(``validation.serial_covariance``) and for independent residuals (``s^2 (J'J)^-1``, what
``scipy.optimize.curve_fit`` would report).

Run: ``python benchmarks/bench_fit_interval.py [labs] [reps] [first]`` (default 8, 30 and
1000: the clamps of the development labs; about 10 minutes on 2 processes).
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

MASS = 0.67


def _truth(seed: int) -> tuple[float, float, float]:
    """The lab's clamp, drawn as ``bench_calibration`` draws it."""
    rng = np.random.default_rng(seed)
    k = 14967.0 * math.exp(rng.normal(0, 0.08))
    c = 0.909 * math.exp(rng.normal(0, 0.25))
    return k, c, max(rng.normal(11.3, 1.0), 1.0)


def _fit(args: tuple[int, int]) -> dict[str, float]:
    """One repetition: the lab's clean recording, fresh noise, the fit and its interval."""
    from scipy import stats

    import magclamp.validation as v
    from magclamp import ClampParameters
    from magclamp.recordings import Recording
    from magclamp.synth import synth_hand

    seed, rep = args
    k, c, fk = _truth(seed)
    truth = ClampParameters(MASS, k, c, fk)
    clean = synth_hand(truth, duration=3.0, fs=5000.0, seed=seed, integrator="reference",
                       noise=0.0)  # fmt: skip
    rec = clean.recording
    rng = np.random.default_rng([seed, rep])
    # 1 % of each channel's peak, as synth_hand adds it
    noisy = {n: y + 0.01 * float(np.max(np.abs(y))) * rng.standard_normal(y.size)
             for n, y in rec.channels.items()}  # fmt: skip
    seen: dict[str, np.ndarray] = {}
    rule = v.serial_covariance

    def spy(jac, residuals):  # type: ignore[no-untyped-def]
        seen["jac"], seen["res"] = np.asarray(jac), np.asarray(residuals)
        return rule(jac, residuals)

    v.serial_covariance = spy
    try:
        val = v.validate(Recording(rec.t, noisy, dict(rec.units), rec.source),
                         truth.with_(friction_force=8.0), sensitivity=clean.sensitivity,
                         fit=("friction",))  # fmt: skip
    finally:
        v.serial_covariance = rule
    assert val.fit is not None
    f_hat = val.fit.params.friction_force
    lo, hi = val.fit.intervals["friction"]
    n_eff = val.fit.effective_samples
    sd = (hi - lo) / (2 * float(stats.t.ppf(0.975, max(n_eff - 1, 1))))
    j, e = seen["jac"][:, 0], seen["res"]
    sd_iid = math.sqrt(float(e @ e) / (e.size - 1) / float(j @ j))
    q90, q90_iid = float(stats.t.ppf(0.95, max(n_eff - 1, 1))), float(stats.norm.ppf(0.95))
    return {
        "seed": seed, "fk": fk, "f": f_hat, "sd": sd, "sd_iid": sd_iid,
        "held": float(abs(f_hat - fk) <= q90 * sd),
        "held_iid": float(abs(f_hat - fk) <= q90_iid * sd_iid),
    }  # fmt: skip


def main() -> None:
    from magclamp.parallel import run_tasks

    labs = int(sys.argv[1]) if len(sys.argv) > 1 else 8
    reps = int(sys.argv[2]) if len(sys.argv) > 2 else 30
    first = int(sys.argv[3]) if len(sys.argv) > 3 else 1000
    t0 = time.perf_counter()
    out = run_tasks(_fit, [(first + i, r) for i in range(labs) for r in range(reps)],
                    engine="processes", workers=2)  # fmt: skip
    took = time.perf_counter() - t0
    print(f"{labs} labs (seeds {first}-{first + labs - 1}) x {reps} noise draws, fitted at the "
          f"true stiffness and damping: {took:.0f} s on 2 processes")  # fmt: skip
    print("  lab    true sd    bias   rule: sd ratio  held 90 %   independent: sd ratio  held")
    ratios, ratios_iid, held, held_iid = [], [], [], []
    for i in range(labs):
        rows = [r for r in out if r["seed"] == first + i]
        f = np.array([r["f"] for r in rows])
        true_sd = float(np.std(f, ddof=1))
        rat = math.sqrt(np.mean([r["sd"] ** 2 for r in rows])) / true_sd
        rat_iid = math.sqrt(np.mean([r["sd_iid"] ** 2 for r in rows])) / true_sd
        h, hi = np.mean([r["held"] for r in rows]), np.mean([r["held_iid"] for r in rows])
        ratios.append(rat)
        ratios_iid.append(rat_iid)
        held += [r["held"] for r in rows]
        held_iid += [r["held_iid"] for r in rows]
        print(f"  {first + i}  {true_sd:.4f} N  {np.mean(f) - rows[0]['fk']:+.4f} N   "
              f"{rat:13.2f}  {h:9.0%}   {rat_iid:20.2f}  {hi:5.0%}")  # fmt: skip
    gm = math.exp(float(np.mean(np.log(ratios))))
    gm_iid = math.exp(float(np.mean(np.log(ratios_iid))))
    print(f"  all: sd ratio (geometric mean) {gm:.2f}, held {np.mean(held):.1%}; independent "
          f"residuals {gm_iid:.2f}, held {np.mean(held_iid):.1%} (the sd ratio of {reps} draws "
          f"is known to +-{1 / math.sqrt(2 * (reps - 1)):.0%} a lab)")  # fmt: skip


if __name__ == "__main__":
    main()
