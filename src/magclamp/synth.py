"""Virtual experiments: realistic recordings of a known clamp.

Write them with :func:`magclamp.recordings.write_recording`.

The paper's recordings are not public; these stand in for them in the round-trip tests
and the demo, always labelled as synthetic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ._validation import check_scalar
from .errors import InputError
from .parameters import ClampParameters
from .recordings import STANDARD_GRAVITY, Recording
from .slave import simulate

__all__ = ["HandTest", "ImpactTest", "synth_hand", "synth_impact"]


@dataclass(frozen=True)
class ImpactTest:
    """A synthetic impact-hammer recording and the truth behind it.

    Attributes
    ----------
    recording : Recording
        Channels ``hammer`` and ``slave`` in volts (sensor outputs).
    params : ClampParameters
        The clamp that produced it.
    accel_sensitivity, hammer_sensitivity : float
        V per m/s^2 and V per N.
    hit_times : list of float
        Times of the hammer pulses, s.
    """

    recording: Recording
    params: ClampParameters
    accel_sensitivity: float
    hammer_sensitivity: float
    hit_times: list[float]


def _slave_motion(
    params: ClampParameters,
    t: NDArray[np.float64],
    r1: NDArray[np.float64],
    v1: NDArray[np.float64],
    force: NDArray[np.float64] | None,
    integrator: str,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The slave's displacement and acceleration, by the kernel or the reference."""
    if integrator not in ("kernel", "reference"):
        raise InputError(f"`integrator` must be 'kernel' or 'reference'; got {integrator!r}.")
    if integrator == "kernel":
        res = simulate(params, t, r1, "coulomb", force=force)
        return res.r2, res.acceleration(v1, force)
    from .slave.reference import simulate_reference

    ref = simulate_reference(params, t, r1, rtol=1e-10, atol=1e-13, force=force)
    assert ref.a2 is not None
    return ref.r2, ref.a2


def _samples(duration: float, rate: float) -> int:
    """Samples of a record, refused up front beyond the simulators' limit (no allocation)."""
    from .grid import MAX_SAMPLES

    n = duration * rate + 1
    if not n <= MAX_SAMPLES:
        raise InputError(
            f"{duration:.3g} s at {rate:.3g} Hz gives {n:.3g} samples, more than "
            f"{MAX_SAMPLES:.3g}; shorten the record or lower the sample rate."
        )
    return round(n)


def synth_impact(
    params: ClampParameters,
    *,
    duration: float = 4.0,
    fs: float = 10_000.0,
    hit_time: float = 0.2,
    peak_force: float = 50.0,
    pulse_width: float = 1e-3,
    noise: float = 0.01,
    offset: float = 0.02,
    bits: int = 16,
    full_scale: float = 1.0,
    accel_sensitivity: float = 10e-3 / STANDARD_GRAVITY,
    hammer_sensitivity: float = 0.23e-3,
    double_hit: float | None = None,
    hits: int = 1,
    seed: int = 0,
    integrator: str = "kernel",
) -> ImpactTest:
    """Synthesise an impact-hammer test of the slave with the master held still.

    Parameters
    ----------
    params : ClampParameters
        The clamp (mass, stiffness, damping, friction).
    duration, fs : float
        Length in s of each hit's record and sample rate in Hz.
    hit_time : float
        Pre-trigger before each hit, s.
    peak_force, pulse_width : float
        Half-sine hammer pulse: peak in N and duration in s.
    noise : float
        Gaussian noise on each channel, as a fraction of its peak signal: the peak force
        for the hammer, the peak of the free vibration (outside the pulses) for the
        accelerometer.
    offset : float
        DC offset of each sensor output, V.
    bits, full_scale : int, float
        ADC resolution and range (+- full_scale V); the outputs are quantised.
    accel_sensitivity, hammer_sensitivity : float
        V per m/s^2 (default 10 mV/g, PCB 352C22) and V per N (0.23 mV/N, PCB 086D05).
    double_hit : float, optional
        Delay in s of a second, weaker pulse (a rebound) after each hit.
    hits : int
        Number of hits, one record length apart.
    seed : int
        Seed of the noise.
    integrator : {"kernel", "reference"}
        Who moves the slave: the exact stick-slip kernel (default), or the independent
        event-driven ``solve_ivp`` integrator, for evidence that an estimator built on
        the kernel recovers a decay that the kernel did not make.

    Returns
    -------
    ImpactTest

    Examples
    --------
    >>> p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.909)
    >>> test = synth_impact(p, duration=1.0)
    >>> sorted(test.recording.channels), test.recording.units["slave"]
    (['hammer', 'slave'], 'V')
    """
    d = check_scalar("duration", duration, "s", gt=0.0)
    rate = check_scalar("fs", fs, "Hz", gt=0.0)
    w = check_scalar("pulse_width", pulse_width, "s", gt=0.0)
    check_scalar("noise", noise, "", ge=0.0)
    check_scalar("peak_force", peak_force, "N", gt=0.0)
    if hits < 1:
        raise InputError(f"`hits` must be >= 1; got {hits}.")
    # a record holds its hit and the free decay after it: five natural periods at least
    fn = math.sqrt(params.stiffness / params.mass) / (2 * math.pi)
    periods = 5.0 / fn
    hit_end = hit_time + w + (double_hit or 0.0)
    if d < hit_end + periods:
        raise InputError(
            f"`duration`: {d:g} s holds no decay to analyse; the hit ends at {hit_end:g} s and "
            f"five periods of the clamp's {fn:.3g} Hz take {periods:.3g} s: give at least "
            f"{hit_end + periods:.3g} s."
        )
    if w * rate < 4:
        raise InputError(
            f"`fs`: {rate:g} Hz samples the {w * 1e3:g} ms hammer pulse fewer than 4 times."
        )
    n = _samples(hits * d, rate)
    t = np.arange(n) / rate
    force = np.zeros(n)
    times = []
    for i in range(hits):
        t0 = i * d + hit_time
        times.append(t0)
        pulses = [(t0, peak_force)]
        if double_hit is not None:
            pulses.append((t0 + double_hit, 0.4 * peak_force))  # a weaker rebound
        for start, amp in pulses:
            lo, hi = np.searchsorted(t, [start, start + w], side="left")
            hi = min(int(hi) + 1, n)  # only the pulse's own samples
            ph = (t[lo:hi] - start) / w
            force[lo:hi] += np.where((ph >= 0) & (ph <= 1), amp * np.sin(math.pi * ph), 0.0)
    zeros = np.zeros(n)
    acc = _slave_motion(params, t, zeros, zeros, force, integrator)[1]
    rng = np.random.default_rng(seed)
    lsb = 2.0 * full_scale / 2**bits

    free = force == 0.0  # outside the pulses: the free vibration the tests analyse

    def sensor(
        x: NDArray[np.float64], sens: float, where: NDArray[np.bool_]
    ) -> NDArray[np.float64]:
        y = x * sens
        ref = np.abs(y[where])
        y = y + noise * (float(ref.max()) if ref.size else 0.0) * rng.standard_normal(n) + offset
        return np.clip(np.round(y / lsb) * lsb, -full_scale, full_scale - lsb)

    rec = Recording(
        t,
        {
            "hammer": sensor(force, hammer_sensitivity, ~free),
            "slave": sensor(acc, accel_sensitivity, free),
        },
        {"hammer": "V", "slave": "V"},
        "synthetic impact test",
    )
    return ImpactTest(rec, params, accel_sensitivity, hammer_sensitivity, times)


@dataclass(frozen=True)
class HandTest:
    """A synthetic master/slave recording (accelerometers in V) and the truth behind it."""

    recording: Recording
    params: ClampParameters
    sensitivity: float
    master: NDArray[np.float64]
    slave: NDArray[np.float64]


def synth_hand(
    params: ClampParameters,
    *,
    duration: float = 10.0,
    fs: float = 10_000.0,
    amplitude: float = 8e-3,
    band: tuple[float, float] = (0.8, 3.0),
    noise: float = 0.01,
    sensitivity: float = 10e-3 / STANDARD_GRAVITY,
    seed: int = 0,
    integrator: str = "kernel",
) -> HandTest:
    """Synthesise the paper's validation test: the master pushed and pulled by hand.

    Parameters
    ----------
    params : ClampParameters
        The clamp (the slave follows by the exact stick-slip model).
    duration, fs : float
        Length in s and sample rate in Hz.
    amplitude : float
        Peak master displacement in m.
    band : (float, float)
        Frequency band of the random push-pull in Hz (a hand makes no DC drift).
    noise : float
        Gaussian noise on each accelerometer, fraction of its peak signal.
    sensitivity : float
        V per m/s^2 of both accelerometers (default 10 mV/g).
    seed : int
        Seed of the motion and the noise.
    integrator : {"kernel", "reference"}
        Who moves the slave: the exact stick-slip kernel (default, milliseconds), or the
        independent event-driven ``solve_ivp`` integrator (seconds), for evidence that
        a model explains a recording that its own code did not make.

    Returns
    -------
    HandTest
        Channels ``master`` and ``slave`` in volts, and the true displacements.
    """
    from scipy import signal

    from .motions import hand_motion

    # a hand stroke at the high-pass corner lasts one of its periods, and fades in and out
    shortest = max(1.0 / band[0] if band[0] > 0 else 0.0, 0.5)
    if not duration >= shortest:
        raise InputError(
            f"`duration`: {duration:g} s is too short for a hand test with its {band[0]:g} Hz "
            f"high-pass; give at least {shortest:.3g} s."
        )
    mm = hand_motion(1.0, band[1], duration, fs, seed=seed)
    sos = signal.butter(2, band[0], btype="highpass", fs=fs, output="sos")
    r1 = signal.sosfiltfilt(sos, mm.r1)
    fade = np.clip(np.minimum(mm.t - mm.t[0], mm.t[-1] - mm.t) / 0.2, 0.0, 1.0)
    r1 = r1 * (0.5 - 0.5 * np.cos(math.pi * fade))
    r1 *= amplitude / float(np.max(np.abs(r1)))
    v1 = np.gradient(r1, mm.t)  # the motion is smooth at fs: central differences suffice
    a1 = np.gradient(v1, mm.t)
    r2, a2 = _slave_motion(params, mm.t, r1, v1, None, integrator)
    rng = np.random.default_rng(seed + 1)

    def sensor(a: NDArray[np.float64]) -> NDArray[np.float64]:
        y = a * sensitivity
        return y + noise * float(np.max(np.abs(y))) * rng.standard_normal(y.size)

    rec = Recording(
        mm.t,
        {"master": sensor(a1), "slave": sensor(a2)},
        {"master": "V", "slave": "V"},
        "synthetic hand-driven test",
    )
    return HandTest(rec, params, sensitivity, r1, r2)
