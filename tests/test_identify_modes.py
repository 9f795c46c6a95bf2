"""Identification on multi-mode recordings: a measured structure and an analytic one.

The measured recordings (pyFRF, MIT; see ``tests/data/pyfrf-hammer/README.md``) are of a
metal structure whose FRF has peaks near 900, 2640, 3670, 4130, 5030 and 5970 Hz; the
reference values are computed here from the raw samples by plain numpy (the FRF's peak and
its half-power bandwidth), not by magclamp's estimators.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from magclamp.errors import InputError, RecordingError
from magclamp.identification import identify
from magclamp.recordings import Recording, read_recording

DATA = __import__("pathlib").Path(__file__).parent / "data" / "pyfrf-hammer"


def _frf_peak(path, lo, hi):
    """The FRF |A/F| peak in [lo, hi] Hz and its half-power bandwidth (independent)."""
    d = np.loadtxt(path, delimiter=",", skiprows=1)
    t, f, a = d[:, 0], d[:, 1], d[:, 2]
    fs = 1.0 / (t[1] - t[0])
    n = 1 << 22
    freq = np.fft.rfftfreq(n, 1 / fs)
    h = np.abs(np.fft.rfft(a - a.mean(), n) / np.fft.rfft(f - f[:50].mean(), n))
    sel = (freq > lo) & (freq < hi)
    i = np.flatnonzero(sel)[np.argmax(h[sel])]
    half = h[i] / math.sqrt(2)
    j, k = i, i
    while h[j - 1] >= half:
        j -= 1
    while h[k + 1] >= half:
        k += 1
    return freq[i], (freq[k] - freq[j]) / (2 * freq[i])


def _identify(path, **kw):
    return identify(read_recording(path), 0.67, channel="accel", hammer="hammer", **kw)


@pytest.mark.parametrize("name", ["hit_1.csv", "hit_5.csv"])
def test_measured_multimode_hit_gives_the_first_mode(name):
    res = _identify(DATA / name)
    f_ref, zeta_ref = _frf_peak(DATA / name, 700, 1100)
    assert res.omega_n / (2 * math.pi) == pytest.approx(f_ref, rel=2e-3)
    # two independent estimates of one damping: the decay fit and the FRF's bandwidth
    assert 0 < res.zeta and res.zeta == pytest.approx(zeta_ref, rel=0.05)
    assert any("modes" in w and "900" in w for w in res.warnings)


def test_the_hits_agree_with_each_other():
    a, b = (_identify(DATA / n) for n in ("hit_1.csv", "hit_5.csv"))
    assert a.omega_n == pytest.approx(b.omega_n, rel=5e-4)
    assert a.zeta == pytest.approx(b.zeta, rel=0.1)


def test_asked_mode_and_band():
    f_ref, _ = _frf_peak(DATA / "hit_1.csv", 2400, 2900)
    for kw in ({"mode": 2}, {"band": (2500.0, 2800.0)}):
        res = _identify(DATA / "hit_1.csv", **kw)
        assert res.omega_n / (2 * math.pi) == pytest.approx(f_ref, rel=2e-3)
        # the note names the structure's clear peaks, the asked one second (900, 2640 Hz)
        note = next(w for w in res.warnings if "modes, at" in w)
        assert "identified mode 2 at" in note and "900" in note, note
    with pytest.raises(InputError, match="mode 40 does not exist"):
        _identify(DATA / "hit_1.csv", mode=40)
    with pytest.raises(RecordingError, match="no mode between"):
        _identify(DATA / "hit_1.csv", band=(100.0, 200.0))


def _three_modes(fs=5000.0, seconds=3.0):
    """An analytic impact response of three modes, the target (mode 1) not the largest."""
    t = np.arange(int(fs * seconds)) / fs
    hit = 0.2
    tau = np.clip(t - hit, 0, None)
    modes = [(30.0, 0.004, 1.0), (80.0, 0.003, 3.0), (137.0, 0.002, 1.5)]  # f, zeta, amp
    acc = np.zeros_like(t)
    for f, z, amp in modes:
        w = 2 * math.pi * f
        wd = w * math.sqrt(1 - z * z)
        acc += amp * np.exp(-z * w * tau) * np.sin(wd * tau) * (t >= hit)
    force = 50.0 * np.exp(-(((t - hit - 5e-4) / 2e-4) ** 2))
    acc += 1e-3 * np.random.default_rng(0).standard_normal(t.size)
    rec = Recording(
        t, {"slave": acc, "hammer": force}, {"slave": "m/s^2", "hammer": "N"}, "three modes"
    )
    return rec, modes


def test_synthetic_three_modes_recovers_the_asked_one():
    # issue 10: the asked mode to 0.2 % in frequency and 5 % in damping
    rec, modes = _three_modes()
    for k in (1, 2, 3):
        res = identify(rec, 0.67, hammer="hammer", mode=k)
        f, z, _ = modes[k - 1]
        assert res.omega_n / (2 * math.pi) == pytest.approx(f, rel=2e-3)
        assert res.zeta == pytest.approx(z, rel=0.05)


def test_every_result_says_how_well_its_decay_fit_explains_the_data():
    from magclamp import ClampParameters
    from magclamp.synth import synth_impact

    p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.909)
    test = synth_impact(p, noise=0.01, seed=3)
    res = identify(
        test.recording,
        0.67,
        hammer="hammer",
        sensitivity=test.accel_sensitivity,
        hammer_sensitivity=test.hammer_sensitivity,
    )
    # noise of 1 % of the peak on a decay A e^(-sigma t) sin(...) over T: the residual's
    # share is 1e-4 / mean(e^(-2 sigma t)) / 2 = 1e-4 * 4 sigma T / (1 - e^(-2 sigma T))
    h = res.hits[0]
    span = float(h.t[-1] - h.t[h.start])
    sigma = p.zeta * p.omega_n
    expected = 1e-4 * 4 * sigma * span / (1 - math.exp(-2 * sigma * span))
    assert 1 - res.r_squared == pytest.approx(expected, rel=0.2)
    assert res.as_dict()["r_squared"] == res.r_squared
    assert _identify(DATA / "hit_1.csv").r_squared > 0.8


@pytest.mark.parametrize("release", [0.0, 0.3])
def test_a_release_test_without_hammer_is_identified_like_an_impact(release):
    # a pluck: the slave let go at `release` (held still before, or from the first
    # sample), an analytic damped free vibration with 0.5 % noise
    fs, f, z = 5000.0, 24.0, 0.005
    t = np.arange(int(4 * fs)) / fs
    tau = np.clip(t - release, 0, None)
    w = 2 * math.pi * f
    acc = -(w**2) * 1e-3 * np.exp(-z * w * tau) * np.cos(w * math.sqrt(1 - z * z) * tau)
    acc = np.where(t >= release, acc, 0.0)
    acc += 0.005 * w**2 * 1e-3 * np.random.default_rng(1).standard_normal(t.size)
    rec = Recording(t, {"slave": acc}, {"slave": "m/s^2"}, "release test")
    res = identify(rec, 0.67)
    assert res.omega_n / (2 * math.pi) == pytest.approx(f, rel=2e-3)
    assert res.zeta == pytest.approx(z, rel=0.05)


SHM = DATA.parent / "shm-impact" / "Test_002_trimmed.lvm"


def test_measured_lvm_side_channels_of_five_samples_are_left_out_and_named():
    # the header declares 10 240 samples for the accelerations and 5 for the impedance
    # columns written beside them: the whole file was refused for their empty cells
    rec = read_recording(SHM)
    assert list(rec.channels) == ["Acceleration_0", "Acceleration_1"]
    assert rec.t.size == 10240 and rec.fs == pytest.approx(51200.0, rel=1e-5)
    assert rec.units == {"Acceleration_0": "m/s^2", "Acceleration_1": "m/s^2"}
    assert sorted(rec.left_out) == ["Untitled", "Untitled 1", "Untitled 2", "Untitled 3"]
    with pytest.raises(RecordingError, match="'Untitled' holds 5 samples, not the 10240"):
        rec.channel("Untitled")


def test_measured_pcb_shock_rings_near_its_zero_crossing_rate_and_says_it_beats():
    # a real shock test, no hammer: the board's ring, not the sensor's drift (a 4 Hz peak
    # with two cycles in the record was "mode 1", and a negative frequency crashed the
    # R^2). The oracle, a time-domain count independent of the fit: zero crossings over
    # the first 10 ms after the shock give 4501 Hz (over shorter windows 4.2-4.9 kHz: two
    # close modes beat, so the fit must say it is doubtful)
    rec = read_recording(SHM)
    f_zero = _zero_crossing_rate(rec, "Acceleration_1")
    res = identify(rec, 0.1, channel="Acceleration_1")
    assert res.omega_d / (2 * math.pi) == pytest.approx(f_zero, rel=0.01)
    assert 0 < res.zeta < 0.05 and res.r_squared < 0.8
    assert any("explains only" in w for w in res.warnings)
    assert any("6259 Hz" in w or "6260 Hz" in w for w in res.warnings)  # the other mode


def _zero_crossing_rate(rec, channel):
    """Ring frequency from zero crossings 0.5-10 ms after the shock (time domain)."""
    a, t = rec.channels[channel], rec.t
    tp = t[np.argmax(np.abs(a))]
    m = (t > tp + 0.5e-3) & (t < tp + 10e-3)
    x = a[m] - a[m].mean()
    s = np.signbit(x)
    i = np.flatnonzero(s[1:] != s[:-1])
    tc = t[m][i] - x[i] * (t[m][i + 1] - t[m][i]) / (x[i + 1] - x[i])
    return (tc.size - 1) / 2 / (tc[-1] - tc[0])


def test_measured_fit_outside_its_isolated_band_is_refused_and_mode_2_is_the_ring():
    # test 11 of the same series: the band of its weak lowest peak (2.6 kHz) gave a fit at
    # 4127 Hz, reported as that mode; refused now, and the mode asked for instead lands
    # within 1 % of the board's zero-crossing rate (4482 Hz; 4477 Hz in test 2). Since the
    # band-pass's own ringing is left out of the fit, the fit stays in the band (2.56 kHz)
    # but explains 64 % of it: a mode nobody asked for that poorly fitted is refused too
    rec = read_recording(SHM.with_name("Test_011_trimmed.lvm"))
    weak = r"isolated in 1319-3613 Hz, is too weak.*R\^2 0\.[0-7]"
    with pytest.raises(RecordingError, match=weak):
        identify(rec, 0.1, channel="Acceleration_1")
    res = identify(rec, 0.1, channel="Acceleration_1", mode=2)
    f_zero = _zero_crossing_rate(rec, "Acceleration_1")
    assert res.omega_d / (2 * math.pi) == pytest.approx(f_zero, rel=0.01)
    assert 0 < res.zeta < 0.05 and any("explains only" in w for w in res.warnings)
