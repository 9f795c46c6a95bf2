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


def test_fit_rejects_unknown_names(hand):
    p, test = hand
    with pytest.raises(InputError, match="`fit` takes"):
        validate(test.recording, p, sensitivity=test.sensitivity, fit=("mass",))
