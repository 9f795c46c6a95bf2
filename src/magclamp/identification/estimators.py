"""Estimators of frequency, damping and friction from one free decay of acceleration.

Each takes one hit's window of acceleration (uniform samples, baseline removed), the
index ``start`` where the free decay begins (after the hammer pulse), and returns an
:class:`Estimate`; :mod:`.identify` runs them over recordings and hits. All but
``paper`` and ``frf`` use only the free decay.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy import optimize, signal, stats

from .._validation import check_fit
from ..errors import RecordingError
from ..parameters import ClampParameters
from ..sampling import parabolic_peak, sample_rate
from .signals import Integration, integrate

__all__ = ["COVARIANCE_KEYS", "METHODS", "Estimate"]

Z95 = 1.959963984540054
#: The quantities of an estimate's joint covariance, in its rows' order.
COVARIANCE_KEYS = ("stiffness", "damping", "friction_force")


@dataclass(frozen=True)
class Estimate:
    """One method's estimate from one decay, SI.

    ``intervals`` maps a quantity to its 95 % confidence interval ``(low, high)``;
    ``covariance`` is the fit's joint covariance of :data:`COVARIANCE_KEYS` (3 x 3, SI;
    a quantity the method does not estimate, such as the friction of a viscous fit, has
    a zero row), or None where the method gives no covariance.
    """

    method: str
    omega_n: float
    omega_d: float
    zeta: float
    stiffness: float
    damping: float
    friction_force: float = 0.0
    decay: str = "viscous"
    intervals: dict[str, tuple[float, float]] = field(default_factory=dict)
    info: dict[str, object] = field(default_factory=dict)
    covariance: NDArray[np.float64] | None = field(default=None, repr=False, compare=False)


def _from_modal(
    method: str,
    mass: float,
    omega_d: float,
    sigma: float,
    cov: NDArray[np.float64] | None,
    dof: int,
    **kw: object,
) -> Estimate:
    """Estimate from the decay rate ``sigma`` and the damped frequency.

    Intervals come by the delta method from the covariance of ``(omega_d, sigma)``.
    """
    wn = math.hypot(omega_d, sigma)
    vals = {
        "omega_n": wn,
        "omega_d": omega_d,
        "zeta": sigma / wn,
        "stiffness": mass * wn * wn,
        "damping": 2.0 * mass * sigma,
    }
    iv: dict[str, tuple[float, float]] = {}
    if cov is not None and np.all(np.isfinite(cov)):
        jac = {
            "omega_n": (omega_d / wn, sigma / wn),
            "omega_d": (1.0, 0.0),
            "zeta": (-sigma * omega_d / wn**3, omega_d**2 / wn**3),
            "stiffness": (2 * mass * omega_d, 2 * mass * sigma),
            "damping": (0.0, 2 * mass),
        }
        q = float(stats.t.ppf(0.975, max(dof, 1)))
        for k, j in jac.items():
            g = np.asarray(j)
            sd = math.sqrt(max(float(g @ cov @ g), 0.0))
            iv[k] = (vals[k] - q * sd, vals[k] + q * sd)
    joint = kw.get("joint")
    if joint is None and cov is not None and np.all(np.isfinite(cov)):
        j2 = np.array([[2 * mass * omega_d, 2 * mass * sigma], [0.0, 2 * mass]])
        joint = np.zeros((3, 3))
        joint[:2, :2] = j2 @ cov @ j2.T  # no friction estimated: its row is zero
    extra = {k: v for k, v in kw.items() if k in ("friction_force", "decay")}
    ivx = kw.get("intervals")
    if isinstance(ivx, dict):
        iv.update(ivx)
    info = kw.get("info")
    return Estimate(
        method,
        vals["omega_n"],
        omega_d,
        vals["zeta"],
        vals["stiffness"],
        vals["damping"],
        intervals=iv,
        info=info if isinstance(info, dict) else {},
        covariance=None if joint is None else np.asarray(joint, dtype=float),
        **extra,  # type: ignore[arg-type]
    )


def _damped(
    wn: float, zeta: float, cov: NDArray[np.float64]
) -> tuple[float, float, NDArray[np.float64]]:
    """``(omega_d, sigma)`` and their covariance from ``(omega_n, zeta)`` and theirs."""
    root = math.sqrt(max(1 - zeta * zeta, 1e-300))
    jac = np.array([[root, -wn * zeta / root], [zeta, wn]])
    return wn * math.sqrt(max(1 - zeta * zeta, 0.0)), zeta * wn, jac @ cov @ jac.T


def _decay_frequency(t: NDArray[np.float64], a: NDArray[np.float64]) -> float:
    """Peak of the rectangular-window spectrum, in Hz, above 0.5 Hz.

    A taper (Hann) would weight away a decay that starts at the segment's beginning, as
    every decay after a hit does; a rectangular window keeps it.
    """
    fs = sample_rate(t)
    nfft = 8 * (1 << math.ceil(math.log2(t.size)))
    spec = np.abs(np.fft.rfft(a - a.mean(), nfft))
    freq = np.fft.rfftfreq(nfft, 1 / fs)
    spec[freq < 0.5] = 0.0
    i = int(np.argmax(spec))
    if 0 < i < spec.size - 1:
        delta = float(parabolic_peak(spec[i - 1], spec[i], spec[i + 1])[0])
        return float(freq[i] + delta * (freq[1] - freq[0]))
    return float(freq[i])


def _band(t: NDArray[np.float64], a: NDArray[np.float64], f0: float) -> NDArray[np.float64]:
    fs = sample_rate(t)
    sos = signal.butter(
        2, [0.6 * f0, min(1.4 * f0, 0.45 * fs)], btype="bandpass", fs=fs, output="sos"
    )
    return signal.sosfiltfilt(sos, a - a.mean())


def _peaks(
    t: NDArray[np.float64], y: NDArray[np.float64], f0: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    fs = sample_rate(t)
    idx, _ = signal.find_peaks(y, distance=max(1, int(0.7 * fs / f0)))
    # refine each peak with a parabola through its neighbours
    idx = idx[(idx > 0) & (idx < y.size - 1)]
    dl, peak = parabolic_peak(y[idx - 1], y[idx], y[idx + 1])
    return t[idx] + dl / fs, peak


def _usable(
    tp: NDArray[np.float64], yp: NDArray[np.float64], fraction: float = 0.1, trim: int = 2
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The decaying run of peaks: from the largest until the first below ``fraction`` of it.

    The first ``trim`` peaks after the largest are kept; peaks before it (the pulse, the
    filters' start) are dropped.
    """
    if tp.size == 0:
        raise RecordingError("the decay is too short: no peaks found.")
    i0 = int(np.argmax(yp))
    below = np.flatnonzero(yp[i0:] < fraction * yp[i0])
    end = i0 + (int(below[0]) if below.size else yp.size - i0)
    tp, yp = tp[i0:end], yp[i0:end]
    if tp.size < 4 + trim:
        raise RecordingError(
            f"the decay is too short: {tp.size} peaks above {fraction:.0%} of the largest."
        )
    return tp[trim:] if trim else tp, yp[trim:] if trim else yp


def logdec(
    t: NDArray[np.float64], a: NDArray[np.float64], mass: float, *, start: int = 0, **_kw: object
) -> Estimate:
    """Least-squares fit of log peak amplitudes of the band-passed acceleration."""
    t, a = t[start:], a[start:]
    f0 = _decay_frequency(t, a)
    y = _band(t, a, f0)
    tp, yp = _usable(*_peaks(t, y, f0))
    (slope, _), cs = np.polyfit(tp, np.log(yp), 1, cov=True)
    (period, _), cp = np.polyfit(np.arange(tp.size), tp, 1, cov=True)
    wd = 2 * math.pi / period
    cov = np.diag([(wd / period) ** 2 * cp[0, 0], cs[0, 0]])
    return _from_modal("logdec", mass, wd, -slope, cov, tp.size - 2, info={"peaks": int(tp.size)})


def hilbert(
    t: NDArray[np.float64], a: NDArray[np.float64], mass: float, *, start: int = 0, **_kw: object
) -> Estimate:
    """Hilbert envelope and phase of the band-passed acceleration."""
    t, a = t[start:], a[start:]
    f0 = _decay_frequency(t, a)
    y = _band(t, a, f0)
    z = signal.hilbert(y)
    env, ph = np.abs(z), np.unwrap(np.angle(z))
    n = y.size
    sel = np.arange(n // 20, n - n // 10)
    i0 = sel[int(np.argmax(env[sel]))]
    sel = sel[(sel >= i0) & (env[sel] > 0.1 * env[i0])]
    if sel.size:
        sel = (
            sel[: int(np.flatnonzero(np.diff(sel) > 1)[0]) + 1]
            if np.any(np.diff(sel) > 1)
            else sel
        )
    cycles = float((t[sel[-1]] - t[sel[0]]) * f0) if sel.size else 0.0
    if sel.size < 32 or cycles < 3:
        raise RecordingError(
            f"the decay is too short for a Hilbert envelope ({cycles:.1f} cycles above a "
            "tenth of its peak; it needs 3): a frictional stop? Use `method` auto."
        )
    (slope, _), cs = np.polyfit(t[sel], np.log(env[sel]), 1, cov=True)
    (wd, _), cw = np.polyfit(t[sel], ph[sel], 1, cov=True)
    if not 0.8 < wd / (2 * math.pi * f0) < 1.25:  # the band-pass keeps 0.6-1.4 f0
        raise RecordingError(
            f"the Hilbert phase turns at {wd / (2 * math.pi):.4g} Hz, outside the band "
            f"around the spectrum's peak at {f0:.4g} Hz: the signal is not one decaying "
            "sinusoid. Use `method` auto."
        )
    # the samples are correlated over about one period: inflate the variances
    corr = (f0 * (t[1] - t[0])) ** -1
    cov = np.diag([cw[0, 0], cs[0, 0]]) * corr
    return _from_modal("hilbert", mass, wd, -slope, cov, int(sel.size / corr) - 2)


def damped_sinusoid(
    t: NDArray[np.float64], a: NDArray[np.float64], sigma: float, wd: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Least-squares ``e^{-sigma t}(A cos + B sin)(wd t) + c`` to ``a``: coefficients, residual."""
    e = np.exp(-sigma * t)
    basis = np.column_stack([e * np.cos(wd * t), e * np.sin(wd * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(basis, a, rcond=None)
    return coef, basis @ coef - a


def nls(
    t: NDArray[np.float64], a: NDArray[np.float64], mass: float, *, start: int = 0, **_kw: object
) -> Estimate:
    """Nonlinear least squares of a damped sinusoid on the acceleration itself.

    ``a(t) = exp(-sigma t) (p cos(omega_d t) + q sin(omega_d t)) + c``; the linear
    ``p, q, c`` are projected out, ``sigma`` and ``omega_d`` found by least squares, and
    the covariance taken from the Jacobian of all five.
    """
    t, a = t[start:], a[start:]
    tt = t - t[0]
    try:
        first = logdec(t, a, mass)
        x0 = np.array([first.omega_d, first.zeta * first.omega_n])
    except RecordingError:  # too few clean peaks (a short, frictional decay): rough start
        x0 = np.array([2 * math.pi * _decay_frequency(t, a), 1.0])
    # a start that grows (peaks of a beating decay) leads the search to a growing fit:
    # start from a decay instead, 1 % of critical damping
    if x0[1] <= 0:
        x0[1] = 0.01 * abs(x0[0])
    sol = optimize.least_squares(
        lambda p: damped_sinusoid(tt, a, p[1], p[0])[1], x0, x_scale=np.abs(x0) + 1e-3, method="lm"
    )
    check_fit(sol, "damped-sinusoid decay")
    # the model is the same for -omega_d (q changes sign): report the positive frequency
    wd, sigma = abs(float(sol.x[0])), float(sol.x[1])
    coef, res = damped_sinusoid(tt, a, sigma, wd)
    e = np.exp(-sigma * tt)
    cw, sw = np.cos(wd * tt), np.sin(wd * tt)
    p, q = coef[0], coef[1]
    jac = np.column_stack(
        [
            e * tt * (-p * sw + q * cw),  # d/d omega_d
            -tt * e * (p * cw + q * sw),  # d/d sigma
            e * cw,
            e * sw,
            np.ones_like(tt),
        ]
    )
    dof = tt.size - 5
    s2 = float(res @ res) / dof
    cov = s2 * np.linalg.inv(jac.T @ jac)[:2, :2]
    return _from_modal(
        "nls",
        mass,
        wd,
        sigma,
        cov,
        dof,
        info={"rms_residual": math.sqrt(s2), "amplitude": math.hypot(p, q)},
    )


def paper(
    t: NDArray[np.float64],
    a: NDArray[np.float64],
    mass: float,
    *,
    start: int = 0,
    integration: Integration | None = None,
    **_kw: object,
) -> Estimate:
    """The paper's procedure, exactly as printed (Eq. 9-13), on integrated displacement.

    Peaks of the doubly integrated acceleration; ``delta = ln(x_0 / x_k) / k``,
    ``T = (t_k - t_0) / k``, ``zeta = delta / sqrt(4 pi^2 + delta^2)`` (Eq. 10),
    ``omega_d = sqrt(4 pi^2 + delta^2) / T`` (Eq. 11, which is in fact ``omega_n``),
    ``omega_n = omega_d / sqrt(1 - zeta^2)`` (Eq. 12), ``K = omega_n^2 m``,
    ``C = 2 sqrt(K m) zeta`` (Eq. 13). No confidence intervals.

    The whole window is integrated (as the paper did) and the peaks are taken after
    ``start``. Without ``integration`` settings the high-pass is at a fifth of the decay
    frequency: integrated noise wanders at low frequency, and a lower corner lets it bias
    the late peaks (at 1 % noise, a 2 Hz corner on a 24 Hz decay biases zeta by +6 %, a
    5 Hz corner by 0.2 %).
    """
    f0 = _decay_frequency(t[start:], a[start:])
    _, x = integrate(t, a, integration or Integration("highpass", f0 / 5.0, 2))
    tp, yp = _usable(*_peaks(t[start:], x[start:], f0))
    k = tp.size - 1
    delta = math.log(yp[0] / yp[k]) / k
    period = (tp[k] - tp[0]) / k
    zeta = delta / math.sqrt(4 * math.pi**2 + delta**2)
    wd = math.sqrt(4 * math.pi**2 + delta**2) / period
    wn = wd / math.sqrt(1 - zeta**2)
    kk = wn**2 * mass
    return Estimate(
        "paper",
        wn,
        wd,
        zeta,
        kk,
        2 * math.sqrt(kk * mass) * zeta,
        info={
            "peaks": int(tp.size),
            "delta": delta,
            "period": period,
            "peak_times": tp.tolist(),
            "peak_values": yp.tolist(),
        },
    )


def frf(
    t: NDArray[np.float64],
    a: NDArray[np.float64],
    mass: float,
    *,
    start: int = 0,
    force: NDArray[np.float64] | None = None,
    **_kw: object,
) -> Estimate:
    """H1 accelerance from hammer and accelerometer, and a single-mode fit.

    The hammer channel gets a force window (zero outside the pulse, 1 ms margins), both
    channels an exponential window ``exp(-t / tau)`` (the response down to 1 % at the
    end), and the fitted decay is corrected by ``1 / tau``. The model is
    ``H(omega) = -omega^2 / (m_modal (omega_n^2 - omega^2 + 2 i zeta omega_n omega))``.
    """
    if force is None:
        raise RecordingError("the FRF method needs the hammer channel (`hammer`).")
    tt = t - t[0]
    tau = tt[-1] / math.log(100.0)
    w = np.exp(-tt / tau)
    fs = sample_rate(t)
    hot = np.flatnonzero(np.abs(force) > 0.05 * np.max(np.abs(force)))
    margin = int(1e-3 * fs) + 1
    fwin = np.zeros_like(force)
    lo, hi = max(hot[0] - margin, 0), min(hot[-1] + margin + 1, force.size)
    fwin[lo:hi] = force[lo:hi]
    force = fwin
    nfft = 8 * (1 << math.ceil(math.log2(tt.size)))
    fa, ff = np.fft.rfft(a * w, nfft), np.fft.rfft(force * w, nfft)
    freq = np.fft.rfftfreq(nfft, 1 / fs)
    h1 = fa * np.conj(ff) / np.maximum(np.abs(ff) ** 2, 1e-300)
    f0 = _decay_frequency(t[start:], a[start:])
    band = (freq > 0.7 * f0) & (freq < 1.3 * f0)
    om, hb = 2 * math.pi * freq[band], h1[band]

    def model(p: NDArray[np.float64]) -> NDArray[np.complex128]:
        wn, z, mm = p
        return -(om**2) / (mm * (wn**2 - om**2 + 2j * z * wn * om))

    def resid(p: NDArray[np.float64]) -> NDArray[np.float64]:
        r = model(p) - hb
        return np.concatenate([r.real, r.imag])

    p0 = np.array([2 * math.pi * f0, 0.02, mass])
    sol = optimize.least_squares(resid, p0, x_scale=np.abs(p0), method="lm")
    check_fit(sol, "free-decay")
    wn, z, mm = sol.x
    dof = 2 * om.size - 3
    s2 = float(sol.fun @ sol.fun) / dof
    cov3 = s2 * np.linalg.pinv(sol.jac.T @ sol.jac)
    wd, sig_w, cov = _damped(wn, z, cov3[:2, :2])
    # frequency points of a zero-padded spectrum are not independent
    cov = cov * 8.0
    return _from_modal(
        "frf",
        mass,
        wd,
        sig_w - 1.0 / tau,
        cov,
        max(dof // 8, 1),
        info={"modal_mass": float(mm), "window_tau": tau},
    )


def free_decay(
    t: NDArray[np.float64],
    theta: NDArray[np.float64],
    mass: float,
) -> NDArray[np.float64]:
    """Exact stick-slip free-decay acceleration for ``theta = (wn, zeta, beta, x0, v0, c)``."""
    from ..slave import simulate

    wn, zeta, beta, x0, v0, c = theta
    k = mass * wn * wn
    p = ClampParameters(
        mass=mass,
        stiffness=k,
        damping=max(2 * zeta * math.sqrt(k * mass), 0.0),
        friction_force=max(beta * mass, 0.0),
    )
    zeros = np.zeros_like(t)
    res = simulate(p, t, zeros, "coulomb", initial_position=x0, initial_velocity=v0)
    return res.acceleration(zeros) + c


def decay_fit(
    t: NDArray[np.float64], a: NDArray[np.float64], mass: float, *, start: int = 0, **_kw: object
) -> Estimate:
    """Friction-aware decay: viscous, Coulomb and mixed models fitted, chosen by AIC.

    Each model is the exact stick-slip simulator's free decay (master held still) from
    a fitted initial state, compared with the measured acceleration. Coulomb friction
    takes a constant ``4 F_k / K`` of amplitude per cycle, viscous damping a constant
    fraction; the Akaike information criterion ``n ln(RSS/n) + 2 k`` picks the model, a
    richer one only where it lowers the criterion by more than 10.
    """
    t, a = t[start:], a[start:]
    tt = t - t[0]
    first = nls(t, a, mass)
    wn, sig = first.omega_n, first.zeta * first.omega_n
    coef, _ = damped_sinusoid(tt, a, sig, first.omega_d)
    a0 = coef[0]
    da0 = -sig * coef[0] + first.omega_d * coef[1]
    x0 = -a0 / wn**2
    v0 = -(da0 + 2 * sig * a0) / wn**2
    amp_x = math.hypot(coef[0], coef[1]) / wn**2
    beta0 = math.pi * wn * sig * amp_x / 2
    n = tt.size

    def fit(
        free: list[int], full: NDArray[np.float64]
    ) -> tuple[float, NDArray[np.float64], NDArray[np.float64], int]:
        def resid(q: NDArray[np.float64]) -> NDArray[np.float64]:
            th = full.copy()
            th[free] = q
            return free_decay(t, th, mass) - a

        q0 = full[free]
        floor = np.array([1.0, 1e-4, 1e-4, 1e-4, 1e-3, 1e-3])[free]
        sol = optimize.least_squares(
            resid, q0, x_scale=np.maximum(np.abs(q0), floor), diff_step=1e-7
        )
        check_fit(sol, "friction decay")
        th = full.copy()
        th[free] = sol.x
        rss = float(sol.fun @ sol.fun)
        dof = n - len(free)
        cov = np.zeros((6, 6))
        cov[np.ix_(free, free)] = rss / dof * np.linalg.pinv(sol.jac.T @ sol.jac)
        return n * math.log(rss / n) + 2 * len(free), th, cov, dof

    base = np.array([wn, first.zeta, beta0, x0, v0, coef[2]])
    fits = {
        "viscous": fit([0, 1, 3, 4, 5], np.where(np.arange(6) == 2, 0.0, base)),
        "coulomb": fit([0, 2, 3, 4, 5], np.where(np.arange(6) == 1, 0.0, base)),
    }
    # the mixed model nests both: start it from each and keep the better
    mixed = [fit([0, 1, 2, 3, 4, 5], th.copy()) for _, th, _, _ in fits.values()]
    for m_ in mixed:
        m_[1][1] = max(m_[1][1], 0.0)
    fits["mixed"] = min(mixed, key=lambda f: f[0])
    # a richer model must earn its parameters: Delta AIC > 10 (Burnham & Anderson 2002)
    best = "viscous"
    if min(fits["coulomb"][0], fits["mixed"][0]) < fits["viscous"][0] - 10:
        best = "mixed" if fits["mixed"][0] < fits["coulomb"][0] - 10 else "coulomb"
    _, th, cov, dof = fits[best]
    wn, zeta, beta = abs(th[0]), th[1], th[2]  # only wn^2 enters the model
    wd, sigma, cov2 = _damped(wn, zeta, cov[:2, :2])
    q = float(stats.t.ppf(0.975, max(dof, 1)))
    fk = beta * mass
    sd_fk = math.sqrt(max(cov[2, 2], 0.0)) * mass
    # K = m wn^2, c = 2 m zeta wn, F_k = m beta: the joint covariance by the delta method
    jk = np.array([[2 * mass * wn, 0.0, 0.0], [2 * mass * zeta, 2 * mass * wn, 0.0],
                   [0.0, 0.0, mass]])  # fmt: skip
    joint = jk @ cov[:3, :3] @ jk.T
    return _from_modal(
        "decay-fit",
        mass,
        wd,
        sigma,
        cov2,
        dof,
        friction_force=fk,
        decay=best,
        joint=joint,
        intervals={"friction_force": (fk - q * sd_fk, fk + q * sd_fk)},
        info={
            "aic": {k: v[0] for k, v in fits.items()},
            "theta": [float(v) for v in th],
            "initial_amplitude": float(math.hypot(th[3], th[4] / th[0])),
        },
    )


METHODS: dict[str, Callable[..., Estimate]] = {
    "nls": nls,
    "logdec": logdec,
    "hilbert": hilbert,
    "paper": paper,
    "frf": frf,
    "decay-fit": decay_fit,
}
