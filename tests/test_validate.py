"""Validation on synthetic hand-driven recordings with Coulomb friction."""

from __future__ import annotations

import json

import numpy as np
import pytest

from magclamp.cli import main
from magclamp.errors import InputError
from magclamp.identification import Integration, displacement_filter, integrate
from magclamp.magnets import paper_gap_parameters
from magclamp.recordings import write_recording
from magclamp.synth import synth_hand
from magclamp.validation import validate


@pytest.fixture(scope="module", params=[5.04e-3, 7.55e-3], ids=["5.04mm", "7.55mm"])
def hand(request, once_per_run):
    # the slave moved by the independent solve_ivp integrator (slave/reference.py), not
    # by the kernel that validate() scores: evidence that does not come from the code it
    # checks (the two agree to 1e-14 of the acceleration on these recordings anyway);
    # 15 s of solve_ivp each, made once per run for both workers
    p = paper_gap_parameters(request.param).params
    test = once_per_run(
        f"hand-{request.param}", lambda _: synth_hand(p, seed=3, integrator="reference")
    )
    return p, test


def test_stick_slip_model_explains_the_recording(hand):
    # issue 5: with the true parameters the stick-slip model reaches R^2 >= 0.97 on
    # displacement; the paper's equivalent model markedly lower (measured on this
    # recording: 0.9948 vs 0.9473 at 5.04 mm, 0.9961 vs 0.8982 at 7.55 mm)
    p, test = hand
    res = validate(test.recording, p, sensitivity=test.sensitivity)
    co, eq, no = (res.scores[k] for k in ("coulomb", "equivalent", "none"))
    assert co.r_squared >= 0.97
    assert eq.r_squared < co.r_squared - 0.04
    assert no.r_squared < co.r_squared - 0.04
    assert co.r_squared_acceleration > 0.85 > eq.r_squared_acceleration
    d = res.as_dict()
    assert set(d["models"]) == {"none", "equivalent", "coulomb"}
    for k in ("r_squared", "nrmse", "r_squared_acceleration"):
        assert k in d["models"]["coulomb"]
    for k in (
        "equivalent_damping",
        "equivalent_amplitude",
        "equivalent_frequency",
        "stick_fraction",
        "max_error",
        "integration",
    ):
        assert k in d
    assert 0 < d["stick_fraction"] < 1 and d["stuck_fraction"] == d["stick_fraction"]


def test_fit_recovers_friction_and_stiffness(hand):
    # started 30 % low; the fit sees the slave only through integration, which biases it a
    # little: measured within 5 % (friction) and 3 % (stiffness) on these recordings
    p, test = hand
    start = p.with_(friction_force=0.7 * p.friction_force, stiffness=0.9 * p.stiffness)
    res = validate(
        test.recording, start, sensitivity=test.sensitivity, fit=("friction", "stiffness")
    )
    assert res.fit is not None
    assert res.fit.fitted["friction"] == pytest.approx(p.friction_force, rel=0.06)
    assert res.fit.fitted["stiffness"] == pytest.approx(p.stiffness, rel=0.03)
    assert res.scores["coulomb-fitted"].r_squared > res.scores["coulomb"].r_squared
    # the 95 % intervals hold the truth: the errors above (measured 1.1 % and 1.2 % of the
    # friction) are ten times what intervals treating the smooth residuals as independent
    # gave (+-0.1 to 0.3 %); the residuals are worth a few hundred samples of 150 000
    # (measured 186 and 372)
    for name, true in (("friction", p.friction_force), ("stiffness", p.stiffness)):
        lo, hi = res.fit.intervals[name]
        assert lo < true < hi, (name, lo, true, hi)
    assert 10 < res.fit.effective_samples < test.recording.t.size / 20


def test_serial_covariance_of_an_ar1_regression():
    # oracle: a line fitted to AR(1) noise, whose estimates' covariance is exact,
    # B X' Sigma X B with Sigma_ij = rho^|i-j| / (1 - rho^2). Treated as independent the
    # variance is (1 + rho)/(1 - rho) = 19 times too small. Newey-West truncated at the
    # residuals' first lag of no correlation is known to understate a strong correlation a
    # little (measured: 0.79-0.80 of the exact variance on these draws); the bounds say
    # "about right", the naive variance is at 0.05
    from scipy import signal, stats

    from magclamp.validation import serial_covariance

    rng = np.random.default_rng(1)
    n, rho, reps = 4000, 0.9, 200
    x = np.column_stack([np.ones(n), np.linspace(0.0, 1.0, n)])
    b = np.linalg.inv(x.T @ x)
    lag = np.abs(np.subtract.outer(np.arange(n), np.arange(n)))
    exact = b @ x.T @ (rho**lag / (1 - rho**2)) @ x @ b
    ratio, held, worth = [], 0, []
    for _ in range(reps):
        e = signal.lfilter([1.0], [1.0, -rho], rng.normal(size=n))
        beta = np.linalg.lstsq(x, e, rcond=None)[0]
        cov, n_eff = serial_covariance(-x, e - x @ beta)  # residual y - X beta
        ratio.append(np.diag(cov) / np.diag(exact))
        worth.append(n / n_eff)
        q = stats.t.ppf(0.975, n_eff - 2)
        held += int(np.all(np.abs(beta) <= q * np.sqrt(np.diag(cov))))
    assert 0.65 < np.mean(ratio) < 1.1
    # both parameters' intervals together: at least 0.95^2 = 0.90 if exact; measured 86.5 %
    # (binomial sd of 200 draws: 2.4 %); the naive intervals held in 17.5 %
    assert held / reps > 0.8
    # one sample in (1 + rho)/(1 - rho) = 19 counts (measured median 15)
    assert np.median(worth) == pytest.approx((1 + rho) / (1 - rho), rel=0.3)
    with pytest.raises(InputError, match="jac"):
        serial_covariance(np.ones((3, 1)), np.ones(4))


def test_noise_covariance_is_the_measurement_s_linear_algebra():
    # oracle: with no friction the slave is linear, so the noise's effect on least-squares
    # estimates is exact linear algebra, P (s1^2 G L L' G' + s2^2 L L') P' with P =
    # pinv(J'J) J', L the integration pipeline (baseline, FFT integration) as a matrix, one
    # column per unit impulse, and G the filtered slave's response to the master, by
    # columns of finite differences (linear to 1e-14 here). 1500 draws estimate a variance
    # to +-3.7 % (sd, sqrt(2 / 1500)) and this correlation (0.54) to +-0.02; measured
    # within 1.5 % and 0.01 with 4000 draws
    from magclamp import ClampParameters
    from magclamp.slave import simulate
    from magclamp.validation import HAND_INTEGRATION as integ
    from magclamp.validation import noise_covariance

    fs, n = 200.0, 600
    t = np.arange(n) / fs
    r1 = 0.004 * np.sin(2 * np.pi * 1.3 * t) * np.sin(np.pi * t / 3.0)
    p = ClampParameters(0.67, 14967.0, 0.909, 0.0)

    def seen(r):  # the simulated slave as the fit compares it
        return displacement_filter(t, simulate(p, t, r, "coulomb").r2, integ)

    n0 = max(8, n // 100)  # validate's baseline: the mean of the first 1 %
    eye = np.eye(n)
    lmat = np.column_stack([integrate(t, e - e[:n0].mean(), integ)[1] for e in eye])
    base = seen(r1)
    gmat = np.column_stack([(seen(r1 + 1e-6 * e) - base) / 1e-6 for e in eye])
    jac = np.column_stack([np.sin(2 * np.pi * 0.7 * t), t - t.mean()])
    proj = np.linalg.pinv(jac.T @ jac) @ jac.T
    s1, s2 = 0.02, 0.03
    a1, a2 = proj @ gmat @ lmat, proj @ lmat
    exact = s1**2 * a1 @ a1.T + s2**2 * a2 @ a2.T
    nc = noise_covariance(t, r1, p, jac, (s1, s2), integ, draws=1500, seed=1)
    assert nc.draws == 1500 and nc.residual_power.shape == (1500,)
    assert np.diag(nc.covariance) == pytest.approx(np.diag(exact), rel=0.12)

    def corr(c):
        return c[0, 1] / np.sqrt(c[0, 0] * c[1, 1])

    assert corr(nc.covariance) == pytest.approx(corr(exact), abs=0.08)
    # the same seed gives the same covariance (a recording's intervals are reproducible)
    again = noise_covariance(t, r1, p, jac, (s1, s2), integ, draws=1500, seed=1)
    assert np.array_equal(again.covariance, nc.covariance)
    with pytest.raises(InputError, match="jac"):
        noise_covariance(t, r1, p, jac[:10], (s1, s2), integ)


def test_noise_draws_the_simulator_refuses_are_drawn_again(monkeypatch):
    # lab 40 016 of bench_calibration: a draw's master grazed the friction threshold as it
    # turned (the spring's force within 0.04 % of it) and the stick-slip kernel refused,
    # which had failed the whole fit. Injected here: every 20th simulation refused, the
    # draws are made up to the number asked for and the refusals counted (a round trip);
    # every 4th, more than an eighth of the draws, is the kernel's error
    import magclamp.validation as v
    from magclamp import ClampParameters

    fs, n = 200.0, 600
    t = np.arange(n) / fs
    r1 = 0.004 * np.sin(2 * np.pi * 1.3 * t)
    p = ClampParameters(0.67, 14967.0, 0.909, 0.0)
    jac = np.column_stack([np.sin(2 * np.pi * 0.7 * t)])
    real = v.simulate
    for every, draws in ((20, 64), (4, 64)):
        calls = [0]

        def flaky(*a, every=every, calls=calls, **kw):
            calls[0] += 1
            if calls[0] % every == 0:
                raise InputError("the stick-slip solution does not advance")
            return real(*a, **kw)

        monkeypatch.setattr(v, "simulate", flaky)
        if every == 4:
            with pytest.raises(InputError, match="does not advance"):
                v.noise_covariance(t, r1, p, jac, (0.02, 0.03), draws=draws)
            continue
        nc = v.noise_covariance(t, r1, p, jac, (0.02, 0.03), draws=draws)
        assert nc.draws == draws and np.all(nc.residual_power > 0)
        assert nc.refused == (calls[0] - 1) // every  # the first call: the base run
        assert nc.refused == 3


def test_noise_sd_of_white_noise_on_a_stick_slip_signal():
    # oracle: the standard deviation the noise was drawn with. The signal is a slave's
    # acceleration in stick-slip (a jump at each transition, 40 of them) at 5 kHz; the
    # median absolute deviation of 15 000 second differences is known to about +-1.3 %
    # (1.36 / sqrt(n) relative, for a normal's MAD)
    from magclamp.identification import noise_sd

    t = np.arange(15_000) / 5000.0
    phase = np.sin(2 * np.pi * 6.5 * t)
    a = np.where(phase > 0.3, 4.0 * np.sin(2 * np.pi * 24 * t), 0.0)  # stuck in between
    for sd in (0.01, 0.2):
        noisy = a + sd * np.random.default_rng(3).normal(size=t.size)
        assert noise_sd(noisy) == pytest.approx(sd, rel=0.06)
    assert noise_sd(a) < 0.01 * 0.06  # the signal alone is not taken for noise
    with pytest.raises(InputError, match="8 samples"):
        noise_sd(np.ones(5))


def test_displacement_filter_matches_integration():
    # what integrate() does to a displacement, applied to it directly (both methods)
    fs = 10_000.0
    t = np.arange(50_000) / fs
    x = 1e-3 * np.sin(2 * np.pi * 1.5 * t) * np.sin(np.pi * t / t[-1]) ** 2
    a = np.gradient(np.gradient(x, t), t)
    for st in (Integration("fft", 0.2), Integration("highpass", 0.2, 2)):
        xi = integrate(t, a, st)[1]
        xf = displacement_filter(t, x, st)
        assert np.max(np.abs(xi - xf)) < 2e-3 * np.max(np.abs(x)), st


def test_validate_cli(tmp_path, capsys):
    p = paper_gap_parameters(5.04e-3).params
    path = tmp_path / "hand.csv"
    write_recording(synth_hand(p, seed=1, duration=4.0).recording, path)
    png = tmp_path / "fig17.png"
    code = main(
        [
            "validate",
            str(path),
            "--sensitivity",
            "10mV/g",
            "--gap",
            "5.04mm",
            "--plot",
            str(png),
            "--json",
        ]
    )
    out = capsys.readouterr().out
    assert code == 0
    d = json.loads(out)
    assert d["models"]["coulomb"]["r_squared"] > 0.95
    assert png.read_bytes()[:4] == b"\x89PNG"
    params = tmp_path / "id.json"
    params.write_text(
        json.dumps({"mass": 0.67, "stiffness": 14966.0, "damping": 0.909, "friction_force": 11.3})
    )
    assert (
        main(["validate", str(path), "--sensitivity", "10mV/g", "--params", str(params), "--json"])
        == 0
    )
    capsys.readouterr()
    assert main(["validate", str(path), "--sensitivity", "10mV/g"]) == 2
    assert "give the clamp" in capsys.readouterr().err
    assert (
        main(
            [
                "validate",
                str(path),
                "--sensitivity",
                "10mV/g",
                "--gap",
                "5.04mm",
                "--fit",
                "colour",
            ]
        )
        == 2
    )
    assert "--fit takes" in capsys.readouterr().err
    # the text names what the intervals come from
    assert main(["validate", str(path), "--sensitivity", "10mV/g", "--params", str(params),
                 "--fit", "friction"]) == 0  # fmt: skip
    assert "(95 %, from the accelerometers' noise" in capsys.readouterr().out


def test_a_fit_that_misses_the_recording_says_so():
    # the noise's covariance holds only for a model that fits. At 1 % noise the residuals
    # of the true clamp are the noise's (their power within the draws'); at 0.1 % what the
    # integration does differently from the simulated slave's filter is the larger part
    # (measured 52 times the noise's mean power, beyond all 256 draws): the intervals fall
    # back to the residuals' serial correlation, and a warning says why. (A stiffness 40 %
    # low is not such a miss: the fit moves the friction with it, keeping the lag F/k,
    # and the residuals stay within the noise's; measured 3.2 times its mean, the draws'
    # largest 5.05.)
    from magclamp import ClampParameters

    truth = ClampParameters(0.67, 14967.0, 0.909, 11.3)
    good, bad = (
        validate(test.recording, truth.with_(friction_force=8.0),
                 sensitivity=test.sensitivity, fit=("friction",)).fit
        for test in (synth_hand(truth, duration=3.0, fs=5000.0, seed=2, noise=x)
                     for x in (0.01, 0.001))
    )  # fmt: skip
    assert good is not None and bad is not None
    assert good.basis == "noise" and not good.warnings and good.degrees_of_freedom == 255
    assert bad.basis == "residuals" and "misses part of the recording" in bad.warnings[0]
    for fit in (good, bad):
        lo, hi = fit.intervals["friction"]
        assert lo < truth.friction_force < hi


def test_noise_that_is_not_white_falls_back_and_says_it_may_be_the_noise():
    # the white noise is estimated at the finest scale; the same 1 % of each peak through
    # a 500 Hz anti-aliasing roll-off (4th-order Butterworth at fs 5 kHz) has little power
    # there, so the draws leave far less than the residuals carry (50-1390 times on six
    # draws of a reference-integrator recording, 21 Dec): the fit falls back to the
    # residuals' rule, and its warning names non-white noise as a cause beside the model
    from dataclasses import replace

    from scipy import signal

    from magclamp import ClampParameters

    truth = ClampParameters(0.67, 14967.0, 0.909, 11.3)
    test = synth_hand(truth, duration=3.0, fs=5000.0, seed=2, noise=0.0)
    rng = np.random.default_rng(4)
    b, a = signal.butter(4, 500.0, fs=5000.0)
    channels = {}
    for name in ("master", "slave"):
        x = np.asarray(test.recording.channels[name], float)
        w = signal.lfilter(b, a, rng.standard_normal(x.size))
        channels[name] = x + 0.01 * np.max(np.abs(x)) * w / np.std(w)
    rec = replace(test.recording, channels={**test.recording.channels, **channels})
    fit = validate(rec, truth.with_(friction_force=8.0), sensitivity=test.sensitivity,
                   fit=("friction",)).fit  # fmt: skip
    assert fit is not None and fit.basis == "residuals"
    assert "or the accelerometers' noise is not white" in fit.warnings[0]
    # no interval rule is claimed for such noise: this fit's, 10.32-11.25 N, misses the
    # truth 11.3 N narrowly (6 of 6 held on the reference recording); what is checked is
    # that the fit does not claim the noise basis for it, and says why


def test_fit_rejects_unknown_names(hand):
    p, test = hand
    with pytest.raises(InputError, match="`fit` takes"):
        validate(test.recording, p, sensitivity=test.sensitivity, fit=("mass",))
