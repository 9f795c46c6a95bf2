"""Identification: synthesise-and-identify round trips, formats, bad files."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.io

from magclamp import ClampParameters, paper
from magclamp.errors import InputError, RecordingError
from magclamp.identification import Integration, identify, integrate, static_stiffness
from magclamp.recordings import channel_si, parse_sensitivity, read_recording, write_recording
from magclamp.synth import synth_impact

MASS = paper.MASS


def _identify(test, **kw):
    return identify(
        test.recording,
        MASS,
        hammer="hammer",
        sensitivity=test.accel_sensitivity,
        hammer_sensitivity=test.hammer_sensitivity,
        **kw,
    )


@pytest.mark.parametrize("row", paper.TABLE1, ids=lambda r: f"{r.gap * 1e3:g}mm")
def test_round_trip_table1_rows_at_1_percent_noise(row):
    # issue 4: omega_n within 0.1 %, zeta 3 %, stiffness 0.3 %, damping 3 %
    p = ClampParameters(mass=MASS, stiffness=row.stiffness, damping=row.damping)
    res = _identify(synth_impact(p, noise=0.01, seed=11))
    assert res.decay == "viscous" and res.method == "nls"
    assert res.omega_n == pytest.approx(p.omega_n, rel=1e-3)
    assert res.zeta == pytest.approx(p.zeta, rel=0.03)
    assert res.stiffness == pytest.approx(p.stiffness, rel=3e-3)
    assert res.damping == pytest.approx(p.damping, rel=0.03)
    assert res.friction_force == 0.0
    lo, hi = res.intervals["stiffness"]
    assert lo < res.stiffness < hi


@pytest.mark.parametrize("row", paper.TABLE1[:4], ids=lambda r: f"{r.gap * 1e3:g}mm")
def test_round_trip_with_coulomb_friction(row):
    # issue 4: friction_force within 10 %; a 200 N hit gives >= 10 cycles before the stop
    p = ClampParameters(
        mass=MASS, stiffness=row.stiffness, damping=row.damping, friction_force=0.3
    )
    # the decay made by the independent solve_ivp integrator: decay-fit fits the kernel's
    # free decay, so a recording of the kernel's own would be no evidence
    res = _identify(synth_impact(p, noise=0.01, seed=5, peak_force=200.0, integrator="reference"))
    assert res.decay in ("mixed", "coulomb")
    assert res.friction_force == pytest.approx(0.3, rel=0.10)
    assert res.omega_n == pytest.approx(p.omega_n, rel=1e-3)
    lo, hi = res.intervals["friction_force"]
    assert lo < 0.3 < hi or abs(res.friction_force - 0.3) < 0.01


def test_plate_in_place_decay_of_about_one_cycle():
    # the paper's impact test with the plate (Fig. 14): F_k = 11.3 N stops the slave
    # within about a cycle, no clean sinusoid, and the log decrement fails; the
    # friction-aware fit must not (measured: F_k 11.39 N, K within 0.3 %)
    p = ClampParameters(mass=MASS, stiffness=14966.0, damping=0.909, friction_force=11.3)
    test = synth_impact(
        p, noise=0.01, seed=2, peak_force=500.0, full_scale=5.0, integrator="reference"
    )
    res = _identify(test)
    assert res.decay in ("coulomb", "mixed")
    assert res.friction_force == pytest.approx(11.3, rel=0.03)
    assert res.stiffness == pytest.approx(14966.0, rel=0.01)
    assert any("cycles" in w for w in res.warnings)
    with pytest.raises(RecordingError, match="too short"):
        _identify(test, method="paper")
    # issue 10: the Hilbert envelope of this decay reported 3907 Hz; under 3 cycles it is
    # refused, pointing at the friction-aware fit
    with pytest.raises(RecordingError, match=r"Hilbert envelope .*1\.6 cycles.*`method` auto"):
        _identify(test, method="hilbert")


def test_pure_coulomb_decay_is_recognised():
    p = ClampParameters(mass=MASS, stiffness=14967.0, damping=0.0, friction_force=0.3)
    res = _identify(synth_impact(p, noise=0.01, seed=2, peak_force=200.0, integrator="reference"))
    assert res.decay == "coulomb"
    assert res.friction_force == pytest.approx(0.3, rel=0.05)


def test_every_method_on_a_clean_viscous_decay():
    p = ClampParameters(mass=MASS, stiffness=14967.0, damping=0.909)
    res = _identify(synth_impact(p, noise=0.01, seed=4, peak_force=200.0), method="all")
    others = res.hits[0].others
    for name in ("nls", "logdec", "hilbert", "frf", "decay-fit", "paper"):
        est = others[name]
        assert not isinstance(est, str), est
        assert est.omega_n == pytest.approx(p.omega_n, rel=1e-3), name
        assert est.zeta == pytest.approx(p.zeta, rel=0.03), name
    assert others["frf"].info["modal_mass"] == pytest.approx(MASS, rel=0.02)


def test_paper_method_is_applied_as_printed():
    # Eq. (11) gives sqrt(4 pi^2 + delta^2) / T, which is omega_n, and Eq. (12) divides it by
    # sqrt(1 - zeta^2) once more: the printed procedure overestimates omega_n by that factor
    p = ClampParameters(mass=MASS, stiffness=14967.0, damping=0.909)
    est = (
        _identify(synth_impact(p, noise=0.0, seed=0, peak_force=200.0), method="paper")
        .hits[0]
        .estimate
    )
    d, period = est.info["delta"], est.info["period"]
    assert est.zeta == pytest.approx(d / math.sqrt(4 * math.pi**2 + d**2), rel=1e-12)
    assert est.omega_d == pytest.approx(math.sqrt(4 * math.pi**2 + d**2) / period, rel=1e-12)
    assert est.omega_n == pytest.approx(est.omega_d / math.sqrt(1 - est.zeta**2), rel=1e-12)
    assert est.stiffness == pytest.approx(est.omega_n**2 * MASS, rel=1e-12)
    # and against the clamp that made the recording, not the printed equations: at
    # zeta = 0.05 the procedure lands high by the extra 1/sqrt(1 - zeta^2) = 1.00125
    heavy = p.with_(damping=0.05 * 2 * math.sqrt(p.stiffness * MASS))
    rec = synth_impact(heavy, noise=0.0, seed=0, peak_force=200.0)
    high = _identify(rec, method="paper").omega_n
    assert high == pytest.approx(heavy.omega_n / math.sqrt(1 - 0.05**2), rel=3e-4)
    assert high != pytest.approx(heavy.omega_n, rel=8e-4)


def test_several_hits_and_warnings():
    p = ClampParameters(mass=MASS, stiffness=7870.0, damping=0.6869)
    res = _identify(synth_impact(p, noise=0.01, seed=9, hits=3, duration=3.0))
    assert len(res.hits) == 3
    assert res.omega_n == pytest.approx(p.omega_n, rel=1e-3)
    d = res.as_dict()
    assert len(d["hits"]) == 3
    for key in (
        "omega_n",
        "omega_d",
        "zeta",
        "stiffness",
        "damping",
        "friction_force",
        "decay",
        "method",
        "hits",
        "confidence_intervals",
        "warnings",
    ):
        assert key in d
    dbl = _identify(synth_impact(p, noise=0.01, seed=9, double_hit=0.05))
    assert any("double hit" in w for w in dbl.warnings)


def test_a_hand_driven_recording_is_not_an_impact_test():
    from magclamp.magnets import paper_gap_parameters
    from magclamp.synth import synth_hand

    hand = synth_hand(paper_gap_parameters(5.04e-3).params, seed=1, duration=4.0)
    with pytest.raises(RecordingError, match="is this an impact test"):
        identify(hand.recording, MASS, channel="slave", sensitivity=hand.sensitivity)


def test_identify_without_hammer_channel():
    p = ClampParameters(mass=MASS, stiffness=14967.0, damping=0.909)
    test = synth_impact(p, noise=0.01, seed=1)
    res = identify(test.recording, MASS, channel="slave", sensitivity=test.accel_sensitivity)
    assert res.omega_n == pytest.approx(p.omega_n, rel=1e-3)


@pytest.mark.parametrize("ext", ["csv", "tdms", "uff", "mat"])
def test_formats_round_trip(tmp_path, ext):
    p = ClampParameters(mass=MASS, stiffness=14967.0, damping=0.909)
    test = synth_impact(p, noise=0.01, seed=1, duration=2.0)
    path = tmp_path / f"hit.{ext}"
    if ext == "mat":
        scipy.io.savemat(path, {"time": test.recording.t, **test.recording.channels})
    else:
        write_recording(test.recording, path)
    rec = read_recording(path)
    assert rec.fs == pytest.approx(10_000.0, rel=1e-9)
    for k, v in test.recording.channels.items():
        np.testing.assert_allclose(rec.channels[k], v, rtol=0, atol=1e-8)
    if ext != "mat":
        assert rec.units["slave"] == "V"
    res = identify(
        rec,
        MASS,
        hammer="hammer",
        sensitivity=test.accel_sensitivity,
        hammer_sensitivity=test.hammer_sensitivity,
    )
    assert res.omega_n == pytest.approx(p.omega_n, rel=1e-3)


def test_sensitivities_and_units():
    # 10 mV/g = 0.010 V / 9.80665 m/s^2; 0.23 mV/N
    assert parse_sensitivity("10mV/g", "acceleration") == pytest.approx(0.010 / 9.80665)
    assert parse_sensitivity("0.23mV/N", "force") == pytest.approx(0.23e-3)
    from magclamp.recordings import Recording

    rec = Recording(np.arange(4) / 10.0, {"a": np.array([1.0, 2.0, 3.0, 4.0])}, {"a": "g"}, "x")
    assert channel_si(rec, "a", "acceleration")[1][0] == pytest.approx(9.80665)
    volts = Recording(rec.t, rec.channels, {"a": "V"}, "x")
    with pytest.raises(RecordingError, match="give its sensitivity"):
        channel_si(volts, "a", "acceleration")
    with pytest.raises(RecordingError, match="not a unit of acceleration"):
        channel_si(Recording(rec.t, rec.channels, {"a": "N"}, "x"), "a", "acceleration")


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "empty file"),
        (b"\x00\x01garbage", "not a readable"),
    ],
)
@pytest.mark.parametrize("ext", ["tdms", "mat"])
def test_bad_binary_files(tmp_path, content, message, ext):
    path = tmp_path / f"bad.{ext}"
    path.write_bytes(content)
    with pytest.raises(RecordingError, match=message):
        read_recording(path)


def test_bad_uff_and_unknown_format(tmp_path):
    bad = tmp_path / "bad.uff"
    bad.write_text("not a universal file\n")
    with pytest.raises(RecordingError, match="UFF"):
        read_recording(bad)
    other = tmp_path / "x.wav"
    other.write_text("x")
    with pytest.raises(RecordingError, match="unknown format"):
        read_recording(other)


def test_clipped_and_no_impact(tmp_path):
    p = ClampParameters(mass=MASS, stiffness=14967.0, damping=0.909)
    test = synth_impact(p, noise=0.01, seed=1, duration=1.0, full_scale=0.05)
    with pytest.raises(RecordingError, match="clipped"):
        _identify(test)
    from magclamp.recordings import Recording

    rng = np.random.default_rng(0)
    t = np.arange(10_000) / 10_000.0
    noise_only = Recording(
        t,
        {"hammer": rng.normal(0, 1e-4, t.size), "slave": rng.normal(0, 1e-4, t.size)},
        {"hammer": "V", "slave": "V"},
        "noise.csv",
    )
    with pytest.raises(RecordingError, match=r"noise\.csv: no impact found"):
        identify(noise_only, MASS, hammer="hammer", sensitivity=1e-3, hammer_sensitivity=1e-3)
    dead = Recording(t, {"slave": np.full(t.size, 0.02)}, {"slave": "V"}, "dead.csv")
    with pytest.raises(RecordingError, match="constant"):
        identify(dead, MASS, sensitivity=1e-3)


def test_integration_without_drift():
    # a 20 Hz, 1 mm motion that starts and ends at rest (as a recording with a pre-trigger
    # does), its acceleration analytic, with a DC offset that naive integration turns into
    # a parabola. Measured: the frequency-domain method recovers it to 1e-3 of the
    # amplitude; the time-domain chain (scipy's short padding, which validation of hand
    # motion needs) to 1.6e-3, from its edge transients: 2e-3 stated for it
    fs, amp, tf = 10_000.0, 1e-3, 0.5
    t = np.arange(40_000) / fs
    w = 2 * np.pi * 20.0
    ph = np.clip(np.minimum(t, t[-1] - t) / tf, 0.0, 1.0)
    sgn = np.where(t < t[-1] / 2, 1.0, -1.0) * (ph < 1)
    s = 0.5 * (1 - np.cos(np.pi * ph))
    ds = sgn * 0.5 * np.pi / tf * np.sin(np.pi * ph)
    dds = 0.5 * (np.pi / tf) ** 2 * np.cos(np.pi * ph) * (ph < 1)
    x = amp * np.sin(w * t) * s
    a = amp * (-(w**2) * np.sin(w * t) * s + 2 * w * np.cos(w * t) * ds + np.sin(w * t) * dds)
    for st, tol in ((Integration("highpass", 2.0, 2), 2e-3), (Integration("fft", 2.0), 1e-3)):
        _, xi = integrate(t, a + 0.05, st)
        assert np.max(np.abs(xi - x)) < tol * amp, st


def test_static_stiffness_eq8():
    d = static_stiffness(43.51, 3e-3, 0.67)  # the paper: 14503 N/m, omega_n = 147.13 rad/s
    assert d["stiffness"] == pytest.approx(14503.33, abs=0.01)
    assert d["omega_n"] == pytest.approx(147.13, abs=0.005)


def test_synthetic_tests_from_the_reference_integrator_are_the_kernels():
    # the kernel and the independent solve_ivp integrator make the same impact test to
    # below the ADC's step (16 bits on +-5 V); a typo in an integrator name is refused
    p = ClampParameters(mass=MASS, stiffness=14966.0, damping=0.909, friction_force=11.3)
    a, b = (
        synth_impact(p, seed=2, peak_force=500.0, full_scale=5.0, integrator=i)
        for i in ("kernel", "reference")
    )
    assert np.array_equal(a.recording.channels["slave"], b.recording.channels["slave"])
    with pytest.raises(InputError, match="integrator"):
        synth_impact(p, integrator="rk4")


@pytest.mark.serial  # forks worker processes: in the main pytest process
def test_hits_analysed_in_worker_processes_give_the_serial_result():
    # a round trip between two ways of running the same analysis: every estimate, interval
    # and warning bit for bit, in the order of the hits. In a fresh interpreter: this one
    # may have started numba's threads (simulate_batch), and then identify stays serial
    import json
    import subprocess
    import sys

    code = """
import json
from magclamp import ClampParameters, paper
from magclamp.identification import identify
from magclamp.parallel import start_method
from magclamp.synth import synth_impact
p = ClampParameters(mass=paper.MASS, stiffness=14967.0, damping=0.909, friction_force=0.05)
t = synth_impact(p, noise=0.01, seed=4, hits=4, duration=1.5, double_hit=0.05)
kw = dict(hammer="hammer", sensitivity=t.accel_sensitivity,
          hammer_sensitivity=t.hammer_sensitivity)
assert start_method() == "fork"
one, two = (identify(t.recording, paper.MASS, workers=w, **kw) for w in (1, 2))
print(json.dumps([one.as_dict(), two.as_dict()]))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    one, two = json.loads(out.stdout)
    assert len(one["hits"]) == 4 and any("double hit" in w for w in one["warnings"])
    assert one == two


def _two_hit_free_decay(p, gap=4.0, fs=10_000.0, noise=0.01, seed=3):
    """A record of two hits ``gap`` s apart, no hammer channel: the analytic impulse
    response of the linear clamp, x = A exp(-sigma t) sin(omega_d t), twice, superposed
    (the second hit arrives while the first still rings at exp(-sigma gap))."""
    from magclamp.recordings import Recording

    t = np.arange(int((2 * gap + 0.2) * fs)) / fs
    sig, wd = p.zeta * p.omega_n, p.omega_d
    a = np.zeros_like(t)
    for t0 in (0.2, 0.2 + gap):
        s = np.clip(t - t0, 0.0, None)
        on = t >= t0
        a += np.where(on, np.exp(-sig * s) * ((sig**2 - wd**2) * np.sin(wd * s)
                                              - 2 * sig * wd * np.cos(wd * s)), 0.0)  # fmt: skip
    a *= 0.01 / wd  # a 10 mm/s impulse velocity
    a += noise * np.abs(a).max() * np.random.default_rng(seed).standard_normal(t.size)
    return Recording(t, {"slave": a}, {"slave": "m/s^2"}, "two hits, analytic")


def test_two_hits_without_hammer_each_found():
    # issue 20, point 2: the demo's impact_5mm.tdms without --hammer fitted one decay over
    # both hits: zeta 0.00105 for 0.00454. Oracle: the analytic impulse response's zeta
    row = next(r for r in paper.TABLE1 if r.gap == pytest.approx(5e-3))
    p = ClampParameters(mass=MASS, stiffness=row.stiffness, damping=row.damping)
    rec = _two_hit_free_decay(p)
    res = identify(rec, MASS, channel="slave")
    assert len(res.hits) == 2
    assert [h.impact.time for h in res.hits] == pytest.approx([0.2, 4.2], abs=2e-3)
    assert res.zeta == pytest.approx(p.zeta, rel=0.03)
    assert res.damping == pytest.approx(p.damping, rel=0.03)
    assert res.r_squared > 0.95
    # the second hit's record starts with the first still ringing: said, not hidden
    assert any("still vibrating" in w for w in res.warnings)


@pytest.mark.parametrize(
    ("band", "duration"), [(None, 1.5), ((20.0, 30.0), 3.0)], ids=["whole", "band 20-30 Hz"]
)
def test_intervals_hold_the_truth_at_their_stated_rate(band, duration):
    # issue 21, point 5: on repeated noise a 95 % interval must hold the true value about
    # 95 % of the time. A band-pass had made them ~20x too narrow (the fit's residual is
    # the band's share of the noise only): 7 % coverage for a 10 Hz band. 40 noise draws
    # of one clamp (Table 1, 5 mm, 23.8 Hz); under the stated rate the count of hits is
    # Binomial(40, 0.95): P(<= 33) = 0.003. The 50 % interval (the same, 0.674 / 1.960 as
    # wide) must not hold it much more often either: Binomial(40, 0.5), P(<= 11) = P(>= 29)
    # = 0.003 (intervals too wide would pass the first check alone)
    row = paper.TABLE1[0]
    p = ClampParameters(mass=MASS, stiffness=row.stiffness, damping=row.damping)
    shrink = 0.6745 / 1.9600
    hits95 = dict.fromkeys(("stiffness", "damping"), 0)
    hits50 = dict(hits95)
    for seed in range(40):
        res = _identify(synth_impact(p, noise=0.01, seed=1000 + seed, duration=duration),
                        band=band)  # fmt: skip
        for q in hits95:
            lo, hi = res.intervals[q]
            est, truth = getattr(res, q), getattr(p, q)
            hits95[q] += lo <= truth <= hi
            hits50[q] += est - shrink * (est - lo) <= truth <= est + shrink * (hi - est)
    assert min(hits95.values()) >= 34, hits95
    assert all(12 <= h <= 28 for h in hits50.values()), hits50


def test_a_band_around_the_only_mode_names_no_other():
    # a clamp of one mode (Table 1, 5 mm: 23.8 Hz) identified in a band around it: the band
    # keeps every peak above the noise floor (it may be asked for a weak mode), and the
    # note had listed 21 of them as "modes"; it names the mode alone
    row = paper.TABLE1[0]
    p = ClampParameters(mass=MASS, stiffness=row.stiffness, damping=row.damping)
    res = _identify(synth_impact(p, noise=0.01, seed=1000, duration=3.0), band=(20.0, 30.0))
    assert res.stiffness == pytest.approx(p.stiffness, rel=3e-3)
    assert not any("modes" in w for w in res.warnings), res.warnings
    assert any("identified the mode at 24 Hz" in w for w in res.warnings), res.warnings


def test_the_joint_covariance_is_the_spread_of_repeated_identifications():
    # issue 36: identify reports the joint covariance of stiffness, damping and friction.
    # Oracle: 25 records of one clamp, each with its own noise, identified one by one;
    # the sample covariance of their estimates against the covariance each reports. For
    # 25 draws, s^2 / sigma^2 lies in [0.52, 1.64] with 95 % probability (chi-square, 24
    # degrees of freedom); the bounds below hold that with room for the delta method.
    p = ClampParameters(mass=MASS, stiffness=14967.0, damping=0.909)
    ests, covs = [], []
    for seed in range(25):
        res = _identify(synth_impact(p, noise=0.02, seed=300 + seed, duration=1.5))
        d = res.as_dict()["covariance"]
        keys = ("stiffness", "damping", "friction_force")
        covs.append(np.array([[d[a][b] for b in keys] for a in keys]))
        ests.append([res.stiffness, res.damping])
    reported = np.mean(covs, axis=0)
    assert np.allclose(reported, reported.T) and np.all(np.linalg.eigvalsh(reported) >= -1e-12)
    assert reported[2, 2] == 0.0  # a viscous decay: no friction estimated, none uncertain
    spread = np.cov(np.array(ests).T)
    for i in range(2):
        assert 0.45 < spread[i, i] / reported[i, i] < 1.9, (spread, reported)
