"""The probability of following (issue 36): distributions in, a probability out.

The oracle of the probability: with only the friction coefficient uncertain and the max
error rising with it, the program is followed exactly when mu < mu*, the coefficient at
which the point verdict flips, so P = Phi((mu* - mean) / sd); mu* is found here by
bisection on the point verdict (``follow`` at a fixed coefficient), independently of the
sampler.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from magclamp.cli import main
from magclamp.errors import InputError
from magclamp.planar import PlanarParameters
from magclamp.toolpath import TimeLaw, follow, read_gcode
from magclamp.uncertainty import jeffreys, probability_of_following, read_uncertainty

ROOT = Path(__file__).resolve().parents[1]
POCKET = ROOT / "examples" / "pocket.nc"
PANEL = 2.54e-3
#: Near the boundary: the pocket's max error at mu = 0.17 is 1.153 mm at this panel.
TOL = 1.13e-3


class PanelClamp:
    """The clamp of the panel at a sampled friction coefficient (picklable)."""

    def __call__(self, values):
        return PlanarParameters.for_panel(
            PANEL, friction_coefficient=values["friction_coefficient"]
        )[0]


def _follows(mu: float, path) -> bool:
    res = follow(path, PanelClamp()({"friction_coefficient": mu}), TimeLaw(), tolerance=None)
    return res.max_error <= TOL and not res.lost_coupling


@pytest.mark.serial  # starts worker processes
def test_the_probability_is_phi_of_the_flip_point(tmp_path):
    path = read_gcode(POCKET)
    lo, hi = 0.12, 0.22
    assert _follows(lo, path) and not _follows(hi, path)
    for _ in range(12):  # the flip point to 2.4e-5
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _follows(mid, path) else (lo, mid)
    mu_star = 0.5 * (lo + hi)
    truth = float(stats.norm.cdf((mu_star - 0.17) / 0.01))
    spec = tmp_path / "mu.toml"
    spec.write_text("[friction_coefficient]\nnormal = {mean = 0.17, sd = 0.01}\n")
    res = probability_of_following(path, PanelClamp(), read_uncertainty(spec), TimeLaw(), TOL,
                                   samples=160, engine="processes", workers=2)  # fmt: skip
    lo_p, hi_p = res.probability_interval
    assert lo_p <= truth <= hi_p, (truth, res.probability, res.probability_interval)
    assert 0.05 < truth < 0.95  # the tolerance is near the boundary: a real test
    # the draws that followed are those below the flip point, up to the bisection's width
    mu = res.values["friction_coefficient"]
    clear = np.abs(mu - mu_star) > 1e-4
    assert np.array_equal(res.outcomes[clear], (mu < mu_star)[clear])
    top = res.influence[0]
    assert top["input"] == "friction_coefficient" and top["rank_correlation"] > 0.99
    q = res.max_error_quantiles
    assert q["5"] < q["50"] < q["95"]


def test_jeffreys_is_never_0_or_1_and_covers():
    # the estimate of 0 of n is not 0; the interval's coverage of a true p is near 95 %
    assert 0 < jeffreys(0, 50)[0] < 0.02 and 0.98 < jeffreys(50, 50)[0] < 1
    rng = np.random.default_rng(4)
    p, n = 0.3, 200
    ks = rng.binomial(n, p, size=2000)
    cover = np.mean([jeffreys(int(k), n)[1][0] <= p <= jeffreys(int(k), n)[1][1] for k in ks])
    assert 0.93 < cover < 0.97  # 2000 draws: the binomial error of 95 % is 0.005


def test_the_max_error_interval_holds_the_next_run_at_its_rate():
    # oracle: for samples of U(0, 1) the chance that a new draw falls inside an interval
    # is its length, so the mean of q95 - q5 over many samples is the interval's coverage:
    # 0.90 exactly for ranks p (n + 1) (uniform ranks of n + 1 exchangeable draws); numpy's
    # default ranks give 27.9 / 33 = 0.845 for 32 samples. 20 000 samples of 32: standard
    # error of the mean length 0.0004
    from magclamp.uncertainty import predictive_quantiles

    u = np.random.default_rng(3).uniform(size=(20_000, 32))
    q = np.array([predictive_quantiles(row, (0.05, 0.95)) for row in u])
    assert np.mean(q[:, 1] - q[:, 0]) == pytest.approx(0.90, abs=0.002)
    lin = np.quantile(u, [0.05, 0.95], axis=1)
    assert np.mean(lin[1] - lin[0]) == pytest.approx(27.9 / 33, abs=0.002)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("[stiffnes]\nnormal = {mean = 1, sd = 1}\n", r"\[stiffnes\]: not an option"),
        ('[panel]\nnormal = {mean = "2.5mm"}\n', r"normal = \{mean = ..., sd = ...\}"),
        ('[panel]\nuniform = ["2.7mm", "2.4mm"]\n', "rising values"),
        ('[panel]\nuniform = ["2.4mm", "2.7kg"]\n', "panel"),
        ('[panel]\nnormal = {mean = "2.5mm", sd = "-1mm"}\n', "sd must be > 0"),
        ("", "names no uncertain input"),
    ],
)
def test_bad_uncertainty_files_are_refused_naming_the_table(tmp_path, text, match):
    p = tmp_path / "u.toml"
    p.write_text(text)
    with pytest.raises(InputError, match=match):
        read_uncertainty(p)


def test_the_cli_refuses_what_would_change_nothing_and_a_missing_tolerance(tmp_path, capsys):
    u = tmp_path / "u.toml"
    u.write_text("[friction_coefficient]\nnormal = {mean = 0.17, sd = 0.01}\n")
    assert main(["follow", str(POCKET), "--panel", "2.54mm", "--uncertainty", str(u)]) == 2
    assert "needs --tolerance" in capsys.readouterr().err
    params = tmp_path / "p.json"
    params.write_text(json.dumps({"mass": 0.67, "stiffness": 14967.0, "damping": 0.909,
                                  "friction_force": 11.3}))  # fmt: skip
    argv = ["follow", str(POCKET), "--params", str(params), "--panel", "2.54mm",
            "--tolerance", "1.1mm",
            "--uncertainty", str(u), "--engine", "serial", "--samples", "4"]  # fmt: skip
    assert main(argv) == 2
    assert "[friction_coefficient] changes nothing" in capsys.readouterr().err


def _identification(tmp_path: Path, friction: float) -> tuple[Path, np.ndarray]:
    """An identification's JSON with a known covariance (the paper's clamp), and it."""
    from magclamp.uncertainty.spec import IDENTIFIED

    cov = np.array([[4e4, -10.0, 5.0], [-10.0, 0.01, 0.0], [5.0, 0.0, 0.04]])
    ident = {"stiffness": 14967.0, "damping": 0.909, "friction_force": friction, "mass": 0.67,
             "covariance": {a: {b: cov[i, j] for j, b in enumerate(IDENTIFIED)}
                            for i, a in enumerate(IDENTIFIED)}}  # fmt: skip
    u = tmp_path / "ident.json"
    u.write_text(json.dumps(ident))
    return u, cov


def test_an_identification_s_covariance_is_sampled_jointly(tmp_path, capsys):
    # identify's JSON as the uncertainty: its three estimates drawn from their joint
    # normal; the sample covariance of 4000 draws against the file's (a round trip)
    from magclamp.uncertainty.spec import IDENTIFIED

    u, cov = _identification(tmp_path, 11.3)
    unc = read_uncertainty(u)
    draws = unc.sample(4000, seed=3)
    got = np.cov(np.array([draws[k] for k in IDENTIFIED]))
    scale = np.sqrt(np.outer(np.diag(cov), np.diag(cov)))
    assert np.all(np.abs(got - cov) <= 0.1 * scale)  # 4000 draws: correlations to ~0.03
    slot = tmp_path / "slot.nc"
    slot.write_text("G21 G90\nG1 X40 F3000\nG1 Y5\nG1 X0\n")
    argv = ["follow", str(slot), "--params", str(u), "--panel", "2.54mm", "--tolerance", "2mm",
            "--uncertainty",
            str(u), "--engine", "serial", "--samples", "6", "--json"]  # fmt: skip
    assert main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["samples"] == 6 and 0 < d["probability"] < 1
    assert {x["input"] for x in d["influence"]} == set(IDENTIFIED)
    assert d["warnings"] == []  # the point clamp is the identification's centre itself
    lo, hi = d["probability_interval"]
    assert lo <= d["probability"] <= hi and math.isfinite(d["max_error_quantiles"]["50"])


def test_a_hand_test_s_fit_replaces_the_identification_s_friction(tmp_path, capsys):
    # the paper's procedure: stiffness and damping from an impact (identify), the friction
    # from a hand test (validate --fit friction). The fit's JSON after the identification's:
    # its friction and covariance replace the identification's row and column, the others
    # stay (round trip of both files), and 20 000 draws have the fit's spread (sd of an sd
    # estimate from 20 000 normal draws: 0.5 %)
    from magclamp import ClampParameters
    from magclamp.synth import synth_hand
    from magclamp.uncertainty.spec import IDENTIFIED
    from magclamp.validation import validate

    u, cov = _identification(tmp_path, 7.0)
    truth = ClampParameters(0.67, 14967.0, 0.909, 11.3)
    hand = synth_hand(truth, duration=3.0, fs=5000.0, seed=2)
    fit = validate(hand.recording, truth.with_(friction_force=8.0),
                   sensitivity=hand.sensitivity, fit=("friction",))  # fmt: skip
    h = tmp_path / "hand.json"
    h.write_text(json.dumps(fit.as_dict(), default=float))
    assert fit.fit is not None
    f_hat, var = fit.fit.fitted["friction"], fit.fit.covariance["friction_force"]["friction_force"]
    lo, hi = fit.fit.intervals["friction"]  # the interval is the covariance's: t quantile
    assert fit.fit.basis == "noise"  # white synthetic noise, a model that fits
    q = stats.t.ppf(0.975, fit.fit.degrees_of_freedom)
    assert (hi - lo) / 2 == pytest.approx(q * math.sqrt(var), rel=1e-9)
    unc = read_uncertainty(u, h)
    assert unc.mean is not None and unc.covariance is not None
    assert unc.mean.tolist() == [14967.0, 0.909, pytest.approx(f_hat, rel=1e-12)]
    want = cov.copy()
    want[2, :] = want[:, 2] = 0.0
    want[2, 2] = var
    assert np.allclose(unc.covariance, want, rtol=1e-12, atol=0)
    draws = unc.sample(20_000, seed=5)["friction_force"]
    assert np.std(draws) == pytest.approx(math.sqrt(var), rel=0.02)
    # refused: a fit with nothing to lay it on, two identifications, a fit of nothing
    for files, match in (((h,), "give identify's JSON first"),
                         ((u, u), "a second identification")):  # fmt: skip
        with pytest.raises(InputError, match=match):
            read_uncertainty(*files)
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps({"fit": {"fitted": {"friction": 1.0}}}))
    with pytest.raises(InputError, match="no fit with a `covariance`"):
        read_uncertainty(u, bare)
    mu = tmp_path / "mu.toml"
    mu.write_text("[panel]\nuniform = ['2.4mm', '2.7mm']\n")
    with pytest.raises(InputError, match=r"\[panel\] is given twice"):
        read_uncertainty(u, mu, mu)
    assert [d.name for d in read_uncertainty(u, h, mu).inputs] == ["panel"]
    # the command line takes them repeated
    slot = tmp_path / "slot.nc"
    slot.write_text("G21 G90\nG1 X40 F3000\nG1 Y5\nG1 X0\n")
    argv = ["follow", str(slot), "--params", str(u), "--panel", "2.54mm", "--tolerance", "2mm",
            "--uncertainty", str(u), "--uncertainty", str(h), "--engine", "serial",
            "--samples", "4", "--json"]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr()
    d = json.loads(out.out)
    assert d["samples"] == 4 and {x["input"] for x in d["influence"]} == set(IDENTIFIED)
    # --params is the identification the fit replaced the friction of: the point verdict
    # is of the fit's friction too (one clamp; the sources say so), and nothing is doubted
    assert d["sources"]["parameters"] == f"{u} (friction force of {u} + {h})"
    assert d["warnings"] == [] and "warning" not in out.err
    (tmp_path / "at_fit").mkdir()
    u_fit, _ = _identification(tmp_path / "at_fit", f_hat)  # the same clamp, written out
    assert main(["follow", str(slot), "--params", str(u_fit), *argv[4:8], "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["max_error"] == d["max_error"]
    # the clamp of the panel's tables is not the identification's (7 N): the verdict and
    # the probability are of different clamps, said in the JSON and on stderr, both values
    assert main([*argv[:2], *argv[4:]]) == 0  # argv without --params
    out = capsys.readouterr()
    d = json.loads(out.out)
    said = f"against {f_hat:.5g} N"
    assert len(d["warnings"]) == 1 and said in d["warnings"][0], d["warnings"]
    assert f"warning: the point verdict's clamp is not the centre of {u} + {h}" in out.err
    assert main([*argv[:8], "--uncertainty", str(h), "--json"]) == 2
    assert "give identify's JSON first" in capsys.readouterr().err


@pytest.mark.serial  # minutes of optimisation and sampling: alone on the machine
def test_optimize_with_confidence_holds_it_on_a_fresh_sample(tmp_path, capsys):
    # issue 36: optimize --confidence --uncertainty: the program written follows with at
    # least the confidence; checked here by follow --uncertainty on the written file with
    # another seed (samples neither run chose), against the point-optimised program
    slot = tmp_path / "slot.nc"
    slot.write_text("G21 G90\nG0 X0 Y0\nG1 X40 F3000\nG1 Y5\nG1 X0\nG1 Y10\nG1 X40\n")
    u = tmp_path / "mu.toml"
    u.write_text("[friction_coefficient]\nnormal = {mean = 0.17, sd = 0.01}\n")
    base = [str(slot), "--panel", "2.54mm", "--tolerance", "1.3mm", "--above-program",
            "--max-feed", "12m/min"]  # fmt: skip
    sure, point = tmp_path / "sure.nc", tmp_path / "point.nc"
    assert main(["optimize", *base, "--uncertainty", str(u), "--confidence", "90%",
                 "--samples", "60", "--out", str(sure), "--json"]) == 0  # fmt: skip
    d = json.loads(capsys.readouterr().out)
    assert d["meets_confidence"] and d["probability_interval"][0] >= 0.9
    assert d["optimized_to"] < 1.3e-3 and d["tolerance"] == pytest.approx(1.3e-3)
    assert d["warnings"] == []  # the point clamp (mu 0.17 by default) is the centre
    cert = json.loads((tmp_path / "sure.nc.certificate.json").read_text())
    assert cert["probability"]["confidence"] == pytest.approx(0.9)
    assert main(["optimize", *base, "--out", str(point), "--json"]) == 0
    fast = json.loads(capsys.readouterr().out)
    assert fast["cycle_time"] < d["cycle_time"]  # the confidence costs time

    def check(program: Path) -> dict:
        argv = ["follow", str(program), "--panel", "2.54mm", "--tolerance", "1.3mm",
                "--uncertainty", str(u), "--samples", "60", "--seed", "77", "--json"]  # fmt: skip
        assert main(argv) == 0
        return json.loads(capsys.readouterr().out)

    fresh, loose = check(sure), check(point)
    assert fresh["probability_interval"][1] >= 0.9  # consistent with at least 90 %
    assert fresh["probability"] > 0.85 and loose["probability"] < fresh["probability"]
    assert loose["probability_interval"][0] < 0.9  # the point optimum does not show it
