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
and the share of the 90 % intervals that hold the true friction, for the library's
intervals (the accelerometers' noise carried through the measurement,
``validation.noise_covariance``, where the noise explains the residuals), for the
residuals' serial correlation (``validation.serial_covariance``, the library's rule until
21 Dec and its fallback), and for independent residuals (``s^2 (J'J)^-1``, what
``scipy.optimize.curve_fit`` would report).

Then, for the first lab, whether the first order that ``noise_covariance`` rests on holds:
16 fresh-noise recordings refitted against ``-pinv(J'J) J' de`` of the same noise.

Run: ``python benchmarks/bench_fit_interval.py [labs] [reps] [first]`` (default 8, 30 and
1000: the clamps of the development labs; about 20-40 minutes on 2 processes).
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
    sd = math.sqrt(val.fit.covariance["friction_force"]["friction_force"])
    q90 = float(stats.t.ppf(0.95, val.fit.degrees_of_freedom))
    # the residuals' rule (what the library used before the noise's, and falls back to)
    cov_res, n_eff = rule(seen["jac"], seen["res"])
    sd_res, q90_res = math.sqrt(cov_res[0, 0]), float(stats.t.ppf(0.95, max(n_eff - 1, 1)))
    j, e = seen["jac"][:, 0], seen["res"]
    sd_iid = math.sqrt(float(e @ e) / (e.size - 1) / float(j @ j))
    q90_iid = float(stats.norm.ppf(0.95))
    return {
        "seed": seed, "fk": fk, "f": f_hat, "sd": sd, "sd_res": sd_res, "sd_iid": sd_iid,
        "noise": float(val.fit.basis == "noise"),
        "held": float(abs(f_hat - fk) <= q90 * sd),
        "held_res": float(abs(f_hat - fk) <= q90_res * sd_res),
        "held_iid": float(abs(f_hat - fk) <= q90_iid * sd_iid),
    }  # fmt: skip


def _first_order(seed: int, reps: int = 16) -> tuple[float, float, float]:
    """Refits against the first-order shifts ``noise_covariance`` draws (one lab).

    Each repetition's noise is known, so the change of the fitted friction from the clean
    recording's fit can be had both ways: refitted (the nonlinear least squares itself)
    and as ``-pinv(J'J) J' de`` of that noise. Returns their correlation and rms values.
    """
    from magclamp import ClampParameters
    from magclamp.identification import displacement_filter, integrate
    from magclamp.recordings import Recording, channel_si
    from magclamp.slave import simulate
    from magclamp.synth import synth_hand
    from magclamp.validation import HAND_INTEGRATION as integ
    from magclamp.validation import fit_parameters

    k, c, fk = _truth(seed)
    truth = ClampParameters(MASS, k, c, fk)
    clean = synth_hand(truth, duration=3.0, fs=5000.0, seed=seed, integrator="reference",
                       noise=0.0)  # fmt: skip
    rec, sens = clean.recording, clean.sensitivity
    n = rec.t.size
    n0 = max(8, n // 100)

    def accel(r: Recording) -> list[np.ndarray]:
        out = []
        for name in ("master", "slave"):
            a = channel_si(r, name, "acceleration", sensitivity=sens)[1]
            out.append(a - a[:n0].mean())
        return out

    def disp(a: np.ndarray) -> np.ndarray:
        return integrate(rec.t, a, integ)[1]

    start = truth.with_(friction_force=8.0)
    a1c, a2c = accel(rec)
    r1c, r2c = disp(a1c), disp(a2c)
    base = fit_parameters(rec.t, r1c, r2c, start)
    p0 = base.params
    x0 = displacement_filter(rec.t, simulate(p0, rec.t, r1c, "coulomb").r2, integ)
    # the Jacobian as the fit takes it (forward difference, step 1e-3 of the friction)
    h = 1e-3 * p0.friction_force
    p1 = p0.with_(friction_force=p0.friction_force + h,
                  static_friction_force=p0.static_friction + h)  # fmt: skip
    jac = (displacement_filter(rec.t, simulate(p1, rec.t, r1c, "coulomb").r2, integ) - x0) / h
    refit, linear = [], []
    for rep in range(reps):
        rng = np.random.default_rng([seed, 100 + rep])
        noisy = {nm: y + 0.01 * float(np.max(np.abs(y))) * rng.standard_normal(y.size)
                 for nm, y in rec.channels.items()}  # fmt: skip
        a1, a2 = accel(Recording(rec.t, noisy, dict(rec.units), rec.source))
        e1, e2 = disp(a1 - a1c), disp(a2 - a2c)
        f = fit_parameters(rec.t, r1c + e1, r2c + e2, start).params.friction_force
        de = displacement_filter(rec.t, simulate(p0, rec.t, r1c + e1, "coulomb").r2,
                                 integ) - x0 - e2  # fmt: skip
        refit.append(f - p0.friction_force)
        linear.append(-float(jac @ de) / float(jac @ jac))
    r, li = np.array(refit), np.array(linear)
    return (
        float(np.corrcoef(r, li)[0, 1]),
        float(np.sqrt(np.mean(r**2))),
        float(np.sqrt(np.mean(li**2))),
    )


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
    print("  lab    true sd    bias    library: sd ratio  held 90 %   residuals' rule: ratio  "
          "held   independent: ratio  held")  # fmt: skip
    cols = {"": ([], []), "_res": ([], []), "_iid": ([], [])}
    for i in range(labs):
        rows = [r for r in out if r["seed"] == first + i]
        f = np.array([r["f"] for r in rows])
        true_sd = float(np.std(f, ddof=1))
        line = f"  {first + i}  {true_sd:.4f} N  {np.mean(f) - rows[0]['fk']:+.4f} N"
        for key, (ratios, held) in cols.items():
            rat = math.sqrt(np.mean([r["sd" + key] ** 2 for r in rows])) / true_sd
            ratios.append(rat)
            held += [r["held" + key] for r in rows]
            line += f"   {rat:12.2f}  {np.mean([r['held' + key] for r in rows]):8.0%}"
        print(line)
    names = {"": "library", "_res": "residuals' rule", "_iid": "independent residuals"}
    for key, (ratios, held) in cols.items():
        gm = math.exp(float(np.mean(np.log(ratios))))
        print(f"  {names[key]}: sd ratio (geometric mean) {gm:.2f}, held {np.mean(held):.1%}")
    share = np.mean([r["noise"] for r in out])
    print(f"  the library's interval came from the accelerometers' noise in {share:.0%} of fits "
          f"(the rest: the residuals'); the sd ratio of {reps} draws is known to "
          f"+-{1 / math.sqrt(2 * (reps - 1)):.0%} a lab")  # fmt: skip
    corr, rms_refit, rms_linear = _first_order(first)
    print(f"  first order (lab {first}, 16 draws): the refitted friction's change against "
          f"-pinv(J'J) J' de of the same noise: correlation {corr:.4f}, rms {rms_refit:.4f} "
          f"and {rms_linear:.4f} N")  # fmt: skip


if __name__ == "__main__":
    main()
