"""Validation: the measured slave against each model driven by the measured master.

The paper (Section 4, Figs. 17-18) moves the master by hand with an accelerometer on
each module, integrates both to displacement, simulates the slave from the measured
master with Eq. (7), and reports R^2 (0.89 at the 5.04 mm gap, 0.834 at 7.55 mm). Here
the same is done for every model: ``"none"`` (Eq. 3), ``"equivalent"`` (Eq. 7) and
``"coulomb"`` (exact stick-slip), scored on displacement and on acceleration (which
needs no integration), optionally fitting the parameters that explain the recording best.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize, stats

from ._validation import check_fit
from .errors import InputError
from .identification import Integration, displacement_filter, integrate, noise_sd
from .metrics import nrmse, r_squared
from .parameters import ClampParameters
from .recordings import Recording, channel_si
from .results import Result
from .slave import MODELS, SimulationResult, simulate

__all__ = [
    "ModelScore",
    "NoiseCovariance",
    "ValidationResult",
    "fit_parameters",
    "noise_covariance",
    "serial_covariance",
    "validate",
]

#: Integration for hand-driven motion of a few hertz: frequency-domain, cut at 0.2 Hz. The
#: time-domain high-pass chain lets 1 % noise drift by mm at so low a corner (measured).
HAND_INTEGRATION = Integration("fft", 0.2)
FITTABLE = ("stiffness", "damping", "friction")
#: The fitted parameters by the names of ``identify``'s estimates (its covariance's).
FIT_NAMES = {"stiffness": "stiffness", "damping": "damping", "friction": "friction_force"}


@dataclass(frozen=True)
class ModelScore:
    """How well one model's simulated slave matches the measured one.

    ``displacement`` is the simulated slave's acceleration integrated by the same pipeline
    as the measurement, which is what ``r_squared`` and ``nrmse`` compare.
    """

    model: str
    r_squared: float
    nrmse: float
    r_squared_acceleration: float
    simulation: SimulationResult = field(repr=False)
    acceleration: NDArray[np.float64] = field(repr=False)
    displacement: NDArray[np.float64] = field(repr=False)


@dataclass(frozen=True)
class FitResult:
    """Parameters fitted to a recording, with 95 % confidence intervals.

    ``basis`` says where the covariance comes from: ``"noise"``, the accelerometers' noise
    carried through the measurement (:func:`noise_covariance`), or ``"residuals"``, the
    residuals' serial correlation (:func:`serial_covariance`; when no noise level is
    known, or the residuals are larger than the noise explains, which ``warnings`` then
    says). The intervals' t quantile is taken at ``degrees_of_freedom`` (the noise draws
    less one, or the effective samples less the fitted parameters).
    ``effective_samples`` is how many independent samples the recording's residuals are
    worth (a smooth residual of many samples is worth few). ``covariance`` is the fitted
    parameters' joint covariance by name (``"stiffness"``, ``"damping"``,
    ``"friction_force"``), SI, as ``identify`` names them: ``follow --uncertainty`` reads
    it beside an identification.
    """

    params: ClampParameters
    fitted: dict[str, float]
    intervals: dict[str, tuple[float, float]]
    r_squared: float
    effective_samples: float = float("nan")
    covariance: dict[str, dict[str, float]] = field(default_factory=dict)
    basis: str = "residuals"
    degrees_of_freedom: float = float("nan")
    warnings: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class ValidationResult(Result):
    """Measured slave against every model.

    Attributes
    ----------
    t : ndarray
        Times in s.
    master, slave : ndarray
        Measured master and slave displacement (integrated), m.
    slave_acceleration : ndarray
        Measured slave acceleration, m/s^2.
    scores : dict of str to ModelScore
    params : ClampParameters
    integration : Integration
    fit : FitResult or None
    """

    t: NDArray[np.float64]
    master: NDArray[np.float64]
    slave: NDArray[np.float64]
    slave_acceleration: NDArray[np.float64]
    scores: dict[str, ModelScore]
    params: ClampParameters
    integration: Integration
    fit: FitResult | None = None
    source: str = ""

    def figure_series(self) -> list[tuple[SimulationResult, str]]:
        """Each model's slave as scored (high-passed like the measurement), with a label."""
        from dataclasses import replace

        return [
            (replace(s.simulation, r2=s.displacement), f"{k}: R^2 = {s.r_squared:.3f}")
            for k, s in self.scores.items()
        ]

    def _columns(self) -> dict[str, Any]:
        cols: dict[str, Any] = {"time": self.t, "master": self.master, "slave": self.slave}
        for k, s in self.scores.items():
            cols[f"slave_{k}"] = s.displacement
        return cols

    def _draw(self, ax: Any) -> None:
        mm = 1e3
        ax.plot(self.t, self.slave * mm, color="k", lw=1.0, label="measured slave")
        for k, s in self.scores.items():
            ax.plot(self.t, s.displacement * mm, lw=0.8, label=f"{k}: R$^2$ {s.r_squared:.3f}")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("slave displacement (mm)")
        ax.legend(loc="upper right", fontsize=8)
        ax.set_title(self.source or "measured against simulated", fontsize=10)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready dict in SI (``magclamp validate --json``)."""
        d: dict[str, Any] = {
            "models": {
                k: {
                    "r_squared": s.r_squared,
                    "nrmse": s.nrmse,
                    "r_squared_acceleration": s.r_squared_acceleration,
                }
                for k, s in self.scores.items()
            },
            "parameters": self.params.as_dict(),
            "integration": self.integration.as_dict(),
            "source": self.source,
        }
        eq = self.scores.get("equivalent")
        if eq is not None and eq.simulation.equivalent is not None:
            lf = eq.simulation.equivalent
            d.update(
                equivalent_damping=lf.equivalent_damping,
                equivalent_amplitude=lf.master_amplitude,
                equivalent_frequency=lf.frequency,
            )
        co = self.scores.get("coulomb")
        if co is not None:
            d.update(
                stick_fraction=co.simulation.stick_fraction,
                max_error=co.simulation.max_error,
                stuck_fraction=co.simulation.stick_fraction,  # deprecated keys, one release
                max_lag=co.simulation.max_error,
            )
        if self.fit is not None:
            d["fit"] = {
                "parameters": self.fit.params.as_dict(),
                "fitted": self.fit.fitted,
                "confidence_intervals": {k: list(v) for k, v in self.fit.intervals.items()},
                "r_squared": self.fit.r_squared,
                "effective_samples": self.fit.effective_samples,
                "covariance": self.fit.covariance,
                "interval_basis": self.fit.basis,
                "degrees_of_freedom": self.fit.degrees_of_freedom,
                "warnings": list(self.fit.warnings),
            }
        return d


def _score(
    params: ClampParameters,
    model: str,
    t: NDArray[np.float64],
    r1: NDArray[np.float64],
    v1: NDArray[np.float64],
    x2: NDArray[np.float64],
    a2: NDArray[np.float64],
    integ: Integration,
    **kw: Any,
) -> ModelScore:
    res = simulate(params, t, r1, model, **kw)  # type: ignore[arg-type]
    acc = res.acceleration(v1)
    # the simulated slave gets the high-pass the measured one got by integration: what it
    # removes (the offset friction leaves when the master stops) is gone from both
    x_sim = displacement_filter(t, res.r2, integ)
    return ModelScore(
        model, r_squared(x2, x_sim), nrmse(x2, x_sim), r_squared(a2, acc), res, acc, x_sim
    )


def serial_covariance(jac: ArrayLike, residuals: ArrayLike) -> tuple[NDArray[np.float64], float]:
    """The covariance of least-squares parameters when the residuals are correlated.

    Parameters
    ----------
    jac : array_like, shape (n, p)
        Jacobian of the residuals with respect to the parameters at the optimum.
    residuals : array_like, shape (n,)
        Residuals at the optimum, in time order.

    Returns
    -------
    covariance : ndarray, shape (p, p)
        ``B S B`` with ``B = pinv(J'J)`` and ``S`` the long-run covariance of the scores
        ``g_t = J_t e_t``: their autocovariances summed with Bartlett weights
        (Newey & West 1987) out to the first lag at which the residuals' autocovariance
        is no longer positive (the noise's memory, so no bandwidth to choose).
    effective_samples : float
        ``n`` divided by the largest ratio of a parameter's variance to the one that
        independent residuals would give (at least 1, at most ``n``).

    Notes
    -----
    For independent residuals the bandwidth is one lag and the result is White's
    heteroscedasticity-consistent covariance, close to ``s^2 pinv(J'J)``. Cut at the
    scores' own first zero instead (their autocovariance changes sign as soon as the
    Jacobian swings), the 90 % intervals of the friction of 200 hand tests by the
    reference integrator held the truth in 98 %: the negative lobes a high-pass leaves in
    the noise were missed.

    Cut at the residuals' first zero, the rule is still not calibrated where the noise's
    memory is a good part of the record (a hand test's twice-integrated accelerometer
    noise: positive for ~0.6 s, negative to ~2 s of 3 s): repeating one lab's recording
    with fresh noise (``benchmarks/bench_fit_interval.py``, 8 labs x 30 draws) its
    standard deviation was 1.46 times the true spread (0.75-1.97 by lab), and 95 % of the
    90 % intervals held the truth. Read the intervals as conservative on average, not
    exact for one recording. :func:`fit_parameters` uses it only where the noise's own
    covariance (:func:`noise_covariance`) does not hold.

    Examples
    --------
    The mean of an AR(1) series: its variance is about ``(1 + rho) / (1 - rho)`` times
    the independent one (19 for ``rho = 0.9``).

    >>> import numpy as np
    >>> from magclamp.validation import serial_covariance
    >>> rng = np.random.default_rng(0)
    >>> e = np.zeros(200_000)
    >>> w = rng.normal(size=e.size)
    >>> for i in range(1, e.size):
    ...     e[i] = 0.9 * e[i - 1] + w[i]
    >>> cov, n_eff = serial_covariance(np.ones((e.size, 1)), e - e.mean())
    >>> bool(14 < e.size / n_eff < 24)
    True
    """
    j = np.asarray(jac, dtype=float)
    e = np.asarray(residuals, dtype=float)
    if j.ndim != 2 or e.ndim != 1 or j.shape[0] != e.size or e.size < 2:
        raise InputError(
            f"`jac` must be (n, p) and `residuals` (n,), n >= 2; got {j.shape} and {e.shape}."
        )
    n, npar = j.shape
    g = j * e[:, None]
    spec = np.fft.rfft(g, 2 * n, axis=0)

    def lagged(i: int, k: int, upto: int) -> NDArray[np.float64]:
        """sum_t g_i[t + l] g_k[t] for l < upto (one pair at a time: memory of n)."""
        return np.fft.irfft(spec[:, i] * np.conj(spec[:, k]), 2 * n)[:upto]

    # the window spans the residuals' memory, not the scores': a score's autocovariance
    # changes sign as soon as the Jacobian swings (a hand's strokes) while the noise is
    # still correlated, and cut there it misses the negative lobes a high-pass leaves
    spec_e = np.fft.rfft(e, 2 * n)
    memory = np.fft.irfft(spec_e * np.conj(spec_e), 2 * n)[:n]
    lags = max(int(np.argmax(memory <= 0)) or n, 1)
    w = 1.0 - np.arange(lags) / lags
    omega = np.empty((npar, npar))
    for i in range(npar):
        for k in range(npar):
            c_ik, c_ki = lagged(i, k, lags), lagged(k, i, lags)
            omega[i, k] = c_ik[0] + float(w[1:] @ (c_ik[1:] + c_ki[1:]))
    bread = np.linalg.pinv(j.T @ j)
    cov = bread @ omega @ bread
    return cov, _effective_samples(cov, bread, e)


def _effective_samples(
    cov: NDArray[np.float64], bread: NDArray[np.float64], residuals: NDArray[np.float64]
) -> float:
    """``n`` over the largest ratio of a variance in ``cov`` to its independent one."""
    n, npar = residuals.size, cov.shape[0]
    naive = float(residuals @ residuals) / max(n - npar, 1) * np.diag(bread)
    ratio = np.divide(np.diag(cov), naive, out=np.ones(npar), where=naive > 0)
    return float(np.clip(n / max(float(np.max(ratio)), 1.0), 1.0, n))


def _baseline_samples(n: int) -> int:
    """The leading samples whose mean is taken as an accelerometer's offset."""
    return max(8, n // 100)


@dataclass(frozen=True)
class NoiseCovariance:
    """What the accelerometers' noise does to fitted parameters (:func:`noise_covariance`).

    Attributes
    ----------
    covariance : ndarray, shape (p, p)
        Covariance of the fitted parameters, SI.
    residual_power : ndarray, shape (draws,)
        Mean square of what each draw's noise leaves in the residuals, m^2.
    draws : int
        Noise draws it was estimated from: the covariance has their degrees of freedom.
    refused : int
        Draws the stick-slip simulator refused to run, drawn again (none is known since
        its fix of a release at equal static and kinetic friction, which refused one draw
        in about 51 000); more than an eighth of ``draws`` is an error.
    """

    covariance: NDArray[np.float64]
    residual_power: NDArray[np.float64]
    draws: int
    refused: int = 0

    def explains(self, residuals: ArrayLike) -> bool:
        """Whether the noise explains residuals of this power (a rank test).

        Parameters
        ----------
        residuals : array_like
            A fit's residuals (m).

        Returns
        -------
        bool
            False when their mean square exceeds that of every draw: if they were noise
            like the draws', that has the chance ``1 / (draws + 1)``, so the model is
            taken to miss part of the recording.
        """
        e = np.asarray(residuals, dtype=float)
        return bool(float(e @ e) / max(e.size, 1) <= float(np.max(self.residual_power)))


#: Samples times noise draws that :func:`noise_covariance` spends by default (256 draws
#: of a 3 s hand test at 5 kHz, 32 of 30 s): a draw costs an FFT integration of each
#: accelerometer and a simulation, about 1 s a draw for 150 000 samples on a 2-core VM.
NOISE_WORK = 4_000_000


def noise_covariance(
    t: NDArray[np.float64],
    r1: NDArray[np.float64],
    params: ClampParameters,
    jac: ArrayLike,
    noise: tuple[float, float],
    integration: Integration | None = None,
    *,
    draws: int | None = None,
    seed: int = 0,
) -> NoiseCovariance:
    """The covariance of fitted parameters that the accelerometers' noise causes.

    Parameters
    ----------
    t, r1 : ndarray
        Times (s) and the measured master's displacement (m) the fit was driven by.
    params : ClampParameters
        The fitted clamp.
    jac : array_like, shape (n, p)
        Jacobian of the fit's residuals (simulated minus measured slave displacement)
        with respect to the fitted parameters, at the optimum.
    noise : (float, float)
        Standard deviation of the white noise on the master's and the slave's
        accelerometer, m/s^2 (:func:`magclamp.identification.noise_sd`).
    integration : Integration, optional
        The pipeline both accelerations went through (default the hand test's).
    draws : int, optional
        Noise draws; default :data:`NOISE_WORK` over the samples, within 32-256.
    seed : int
        Seed of the draws (the same recording gives the same covariance).

    Returns
    -------
    NoiseCovariance
        The second moment of ``-pinv(J'J) J' de`` over the draws, ``de`` a draw's change
        of the residuals: the slave's noise integrated by the pipeline (subtracted), and
        what the master's, integrated the same way, changes in the simulated slave
        (through the stick-slip simulator itself, not a linearisation of it).

    Notes
    -----
    A parametric bootstrap of the measurement, at first order in the parameters; the
    residuals' own autocovariance is not used. A hand test's residuals are noise
    integrated twice, correlated over most of the record, and no lag window of
    :func:`serial_covariance` estimates that well; the measurement model does not need
    to. It assumes white accelerometer noise and a model that fits: residuals no larger
    than the noise explains.
    """
    j = np.asarray(jac, dtype=float)
    n = t.size
    k_draws = draws if draws is not None else int(np.clip(NOISE_WORK // max(n, 1), 32, 256))
    if k_draws < 2 or j.ndim != 2 or j.shape[0] != n or r1.shape != t.shape:
        raise InputError(
            f"`jac` must be (n, p) and `r1` (n,) for n samples, and `draws` >= 2; got "
            f"{j.shape}, {r1.shape} and {k_draws}."
        )
    integ = integration or HAND_INTEGRATION
    n0 = _baseline_samples(n)
    rng = np.random.default_rng(seed)
    base = displacement_filter(t, simulate(params, t, r1, "coulomb").r2, integ)
    proj = np.linalg.pinv(j.T @ j) @ j.T
    shifts = np.empty((k_draws, j.shape[1]))
    power = np.empty(k_draws)
    k, refused = 0, 0
    while k < k_draws:
        w1, w2 = noise[0] * rng.standard_normal(n), noise[1] * rng.standard_normal(n)
        e1 = integrate(t, w1 - w1[:n0].mean(), integ)[1]
        try:
            moved = simulate(params, t, r1 + e1, "coulomb").r2
        except InputError:
            # a draw the stick-slip kernel refuses is drawn again, and too many are an
            # error (one of 200 labs had one: a release at F_s = F_k that the kernel
            # chattered on until it gave up, fixed there since)
            refused += 1
            if refused > k_draws // 8:
                raise
            continue
        e2 = integrate(t, w2 - w2[:n0].mean(), integ)[1]
        de = displacement_filter(t, moved, integ) - base - e2
        shifts[k] = -(proj @ de)
        power[k] = float(de @ de) / n
        k += 1
    return NoiseCovariance(shifts.T @ shifts / k_draws, power, k_draws, refused)


@dataclass(frozen=True)
class _FitCovariance:
    """A fit's covariance and what its intervals rest on (:func:`_fit_covariance`)."""

    covariance: NDArray[np.float64]
    effective_samples: float
    degrees_of_freedom: float
    basis: str  # "noise" or "residuals"
    warnings: list[str]


def _fit_covariance(
    t: NDArray[np.float64],
    r1: NDArray[np.float64],
    p: ClampParameters,
    sol: Any,
    noise: tuple[float, float] | None,
    integ: Integration,
) -> _FitCovariance:
    """A fit's covariance, effective samples, degrees of freedom, basis and warnings."""
    cov, n_eff = serial_covariance(sol.jac, sol.fun)
    dof = max(n_eff - sol.x.size, 1.0)
    if noise is None:
        return _FitCovariance(cov, n_eff, dof, "residuals", [])
    nc = noise_covariance(t, r1, p, sol.jac, noise, integ)
    if nc.explains(sol.fun):
        n_eff = _effective_samples(nc.covariance, np.linalg.pinv(sol.jac.T @ sol.jac), sol.fun)
        redrawn = [
            "noise draws that the stick-slip simulator refused to run were drawn again: "
            f"{nc.refused} of {nc.draws + nc.refused}"
        ]
        return _FitCovariance(nc.covariance, n_eff, float(nc.draws - 1), "noise",
                              redrawn if nc.refused else [])  # fmt: skip
    excess = float(sol.fun @ sol.fun) / sol.fun.size / float(np.mean(nc.residual_power))
    why = (
        f"the residuals carry {excess:.3g} times the mean power that the accelerometers' "
        f"noise leaves (more than any of {nc.draws} noise draws): the model misses part of "
        "the recording, or the accelerometers' noise is not white (low-frequency noise, an "
        "anti-aliasing roll-off: its power below the finest scale is not estimated), so "
        "the intervals are taken from the residuals' serial correlation (conservative on "
        "average for a model that misses; not for strongly low-frequency noise)"
    )
    return _FitCovariance(cov, n_eff, dof, "residuals", [why])


def fit_parameters(
    t: NDArray[np.float64],
    r1: NDArray[np.float64],
    r2: NDArray[np.float64],
    params: ClampParameters,
    which: tuple[str, ...] = ("friction",),
    integration: Integration | None = None,
    noise: tuple[float, float] | None = None,
) -> FitResult:
    """Fit stiffness, damping and/or friction of the stick-slip model to a recording.

    Parameters
    ----------
    t, r1, r2 : ndarray
        Times (s), measured master and slave displacement (m), as integrated by
        ``integration``.
    params : ClampParameters
        Starting values; the parameters not fitted stay as given (static friction keeps
        its ratio to the kinetic one).
    which : tuple of str
        Any of ``"stiffness"``, ``"damping"``, ``"friction"``.
    integration : Integration, optional
        The pipeline the measurement went through; the simulated slave goes through it
        too before it is compared.
    noise : (float, float), optional
        White-noise standard deviation of the master's and the slave's accelerometer
        (m/s^2) behind ``r1`` and ``r2``; :func:`validate` estimates it from the
        recording (:func:`magclamp.identification.noise_sd`).

    Returns
    -------
    FitResult

    Notes
    -----
    Least squares on the slave displacement (simulated, then high-passed as the
    integration high-passed the measurement) with the exact simulator inside. The
    residuals are smooth (noise integrated twice), so the intervals do not treat them as
    independent (that made them about ten times too narrow on hand tests synthesised by
    the reference integrator). With ``noise`` given, the covariance is the noise's, carried
    through the measurement (:func:`noise_covariance`), unless the residuals are larger
    than the noise explains; otherwise it is the sandwich of :func:`serial_covariance`
    (Newey-West) at the effective sample size, wider than the truth on average
    (``benchmarks/bench_fit_interval.py``).
    """
    bad = [w for w in which if w not in FITTABLE]
    if bad or not which:
        raise InputError(f"`fit` takes {', '.join(FITTABLE)}; got {', '.join(which) or 'none'}.")
    ratio = params.static_friction / params.friction_force if params.friction_force > 0 else 1.0
    x0 = np.array(
        [
            {
                "stiffness": params.stiffness,
                "damping": max(params.damping, 1e-3),
                "friction": max(params.friction_force, 1e-3),
            }[w]
            for w in which
        ]
    )

    def make(q: NDArray[np.float64]) -> ClampParameters:
        ch = {
            "stiffness": params.stiffness,
            "damping": params.damping,
            "friction": params.friction_force,
        }
        for w, v in zip(which, q, strict=True):
            ch[w] = max(float(v), 0.0) if w != "stiffness" else max(float(v), 1e-6)
        return params.with_(
            stiffness=ch["stiffness"],
            damping=ch["damping"],
            friction_force=ch["friction"],
            static_friction_force=ch["friction"] * ratio,
        )

    integ = integration or HAND_INTEGRATION

    def resid(q: NDArray[np.float64]) -> NDArray[np.float64]:
        return displacement_filter(t, simulate(make(q), t, r1, "coulomb").r2, integ) - r2

    sol = optimize.least_squares(
        resid,
        x0,
        x_scale=np.abs(x0),
        diff_step=1e-3,
        bounds=(np.zeros_like(x0), np.full_like(x0, np.inf)),
    )
    check_fit(sol, "validation")
    p = make(sol.x)
    fc = _fit_covariance(t, r1, p, sol, noise, integ)
    cov = fc.covariance
    q = float(stats.t.ppf(0.975, fc.degrees_of_freedom))
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    iv = {
        w: (float(v - q * s), float(v + q * s)) for w, v, s in zip(which, sol.x, sd, strict=True)
    }
    return FitResult(
        p,
        {w: float(v) for w, v in zip(which, sol.x, strict=True)},
        iv,
        r_squared(r2, r2 + sol.fun),
        fc.effective_samples,
        {
            FIT_NAMES[a]: {FIT_NAMES[b]: float(cov[i, j]) for j, b in enumerate(which)}
            for i, a in enumerate(which)
        },
        fc.basis,
        fc.degrees_of_freedom,
        fc.warnings,
    )


def validate(
    recording: Recording,
    params: ClampParameters,
    *,
    master: str = "master",
    slave: str = "slave",
    sensitivity: float | None = None,
    integration: Integration | None = None,
    amplitude: float | None = None,
    frequency: float | None = None,
    fit: tuple[str, ...] | None = None,
) -> ValidationResult:
    """Compare the measured slave with each model driven by the measured master.

    Parameters
    ----------
    recording : Recording
        Accelerometer channels on master and slave.
    params : ClampParameters
    master, slave : str
        Channel names.
    sensitivity : float, optional
        V per m/s^2 of both accelerometers, for channels in volts.
    integration : Integration, optional
        How both channels are integrated to displacement (the same pipeline as
        identification); default frequency-domain integration cut at 0.2 Hz.
    amplitude, frequency : float, optional
        Master amplitude (m) and frequency (Hz) for the equivalent damping; default the
        measured master's dominant component (as the paper did).
    fit : tuple of str, optional
        Parameters to fit with the stick-slip model (``"friction"``, ``"stiffness"``,
        ``"damping"``); the scores are then also given for the fitted parameters.

    Returns
    -------
    ValidationResult
    """
    integ = integration or HAND_INTEGRATION
    _, a1 = channel_si(recording, master, "acceleration", sensitivity=sensitivity)
    _, a2 = channel_si(recording, slave, "acceleration", sensitivity=sensitivity)
    t = recording.t
    n0 = _baseline_samples(t.size)
    a1 = a1 - np.mean(a1[:n0])
    a2 = a2 - np.mean(a2[:n0])
    _, r1 = integrate(t, a1, integ)
    _, r2 = integrate(t, a2, integ)
    v1 = np.gradient(r1, t)  # the velocity of the r1 the models see, not a separate stage
    kw_eq = {"amplitude": amplitude, "frequency": frequency}
    scores = {
        m: _score(params, m, t, r1, v1, r2, a2, integ, **(kw_eq if m == "equivalent" else {}))
        for m in MODELS[::-1]
    }
    fitted = None
    if fit:
        noise = (noise_sd(a1), noise_sd(a2))
        fitted = fit_parameters(t, r1, r2, params, tuple(fit), integ, noise)
        scores["coulomb-fitted"] = _score(fitted.params, "coulomb", t, r1, v1, r2, a2, integ)
    return ValidationResult(t, r1, r2, a2, scores, params, integ, fitted, recording.source)
