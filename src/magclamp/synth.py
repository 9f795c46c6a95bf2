"""Virtual experiments: realistic recordings of a known clamp, and writers for them.

The paper's recordings are not public; these stand in for them in the round-trip tests
and the demo, always labelled as synthetic.
"""

from __future__ import annotations

import io as _io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ._validation import check_scalar
from .errors import InputError
from .io import write_atomic
from .parameters import ClampParameters
from .recordings import STANDARD_GRAVITY, Recording
from .simulate import simulate

__all__ = ["HandTest", "ImpactTest", "slave_acceleration", "synth_hand", "synth_impact",
           "write_recording"]


def slave_acceleration(params: ClampParameters, r1: NDArray[np.float64],
                       v1: NDArray[np.float64], x: NDArray[np.float64], v: NDArray[np.float64],
                       stuck: NDArray[np.bool_], force: NDArray[np.float64] | None = None
                       ) -> NDArray[np.float64]:
    """Slave acceleration (m/s^2) from its state: spring, damper, force and friction."""
    f = params.stiffness * (r1 - x) + params.damping * (v1 - v)
    if force is not None:
        f = f + force
    a = (f - np.sign(v) * params.friction_force) / params.mass
    return np.where(stuck, 0.0, a)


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
    if hits < 1:
        raise InputError(f"`hits` must be >= 1; got {hits}.")
    n = round(hits * d * rate) + 1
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
    res = simulate(params, t, zeros, "coulomb", force=force)
    acc = slave_acceleration(params, zeros, zeros, res.r2, res.v2, res.stuck, force)
    rng = np.random.default_rng(seed)
    lsb = 2.0 * full_scale / 2**bits

    free = force == 0.0  # outside the pulses: the free vibration the tests analyse

    def sensor(x: NDArray[np.float64], sens: float, where: NDArray[np.bool_]
               ) -> NDArray[np.float64]:
        y = x * sens
        ref = np.abs(y[where])
        y = y + noise * (float(ref.max()) if ref.size else 0.0) * rng.standard_normal(n) + offset
        return np.clip(np.round(y / lsb) * lsb, -full_scale, full_scale - lsb)

    rec = Recording(t, {"hammer": sensor(force, hammer_sensitivity, ~free),
                        "slave": sensor(acc, accel_sensitivity, free)},
                    {"hammer": "V", "slave": "V"}, "synthetic impact test")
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

    Returns
    -------
    HandTest
        Channels ``master`` and ``slave`` in volts, and the true displacements.
    """
    from scipy import signal

    from .motions import hand_motion

    mm = hand_motion(1.0, band[1], duration, fs, seed=seed)
    sos = signal.butter(2, band[0], btype="highpass", fs=fs, output="sos")
    r1 = signal.sosfiltfilt(sos, mm.r1)
    fade = np.clip(np.minimum(mm.t - mm.t[0], mm.t[-1] - mm.t) / 0.2, 0.0, 1.0)
    r1 = r1 * (0.5 - 0.5 * np.cos(math.pi * fade))
    r1 *= amplitude / float(np.max(np.abs(r1)))
    v1 = np.gradient(r1, mm.t)  # the motion is smooth at fs: central differences suffice
    a1 = np.gradient(v1, mm.t)
    res = simulate(params, mm.t, r1, "coulomb")
    a2 = slave_acceleration(params, r1, v1, res.r2, res.v2, res.stuck)
    rng = np.random.default_rng(seed + 1)

    def sensor(a: NDArray[np.float64]) -> NDArray[np.float64]:
        y = a * sensitivity
        return y + noise * float(np.max(np.abs(y))) * rng.standard_normal(y.size)

    rec = Recording(mm.t, {"master": sensor(a1), "slave": sensor(a2)},
                    {"master": "V", "slave": "V"}, "synthetic hand-driven test")
    return HandTest(rec, params, sensitivity, r1, res.r2)


def write_recording(rec: Recording, path: Path) -> None:
    """Write a recording as CSV, TDMS or UFF 58 (by the extension), atomically."""
    ext = path.suffix.lower()
    dt = float(rec.t[1] - rec.t[0])
    if ext == ".csv":
        names = list(rec.channels)
        head = ",".join(["time"] + [f"{k} [{rec.units[k]}]" if rec.units.get(k) else k
                                    for k in names])
        buf = _io.StringIO()
        np.savetxt(buf, np.column_stack([rec.t] + [rec.channels[k] for k in names]),
                   delimiter=",", header=head, comments="", fmt="%.9g")
        write_atomic(path, buf.getvalue().encode())
    elif ext == ".tdms":
        from nptdms import ChannelObject, TdmsWriter

        b = _io.BytesIO()
        with TdmsWriter(b) as wr:
            wr.write_segment([ChannelObject("recording", k, v, properties={
                "wf_increment": dt, "wf_start_offset": float(rec.t[0]),
                "unit_string": rec.units.get(k, "")}) for k, v in rec.channels.items()])
        write_atomic(path, b.getvalue())
    elif ext in (".uff", ".unv"):
        import os
        import tempfile

        import pyuff

        sets = [pyuff.prepare_58(
            func_type=1, rsp_node=1, rsp_dir=1, ref_node=1, ref_dir=1, data=v, x=rec.t,
            abscissa_min=float(rec.t[0]), abscissa_inc=dt, abscissa_spacing=1, ord_data_type=4,
            id1=k, rsp_ent_name=k, ref_ent_name=k, ordinate_spec_data_type=0,
            ordinate_axis_units_lab=rec.units.get(k, ""), abscissa_spec_data_type=17,
            abscissa_axis_units_lab="s", orddenom_spec_data_type=0, z_axis_spec_data_type=0,
            orddenom_axis_units_lab="", z_axis_axis_units_lab="")
            for k, v in rec.channels.items()]
        fd, tmp = tempfile.mkstemp(suffix=ext, dir=path.parent if str(path.parent) else ".")
        os.close(fd)
        try:
            pyuff.UFF(tmp).write_sets(sets, mode="overwrite")
            write_atomic(path, Path(tmp).read_bytes())
        finally:
            Path(tmp).unlink(missing_ok=True)
    else:
        raise InputError(f"{path}: write .csv, .tdms or .uff; got {ext!r}.")
