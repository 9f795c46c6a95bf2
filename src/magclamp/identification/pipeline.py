"""From impact-hammer recordings to identified mass-spring-damper-friction parameters.

The paper's procedure (Section 3, Eq. 8-13) integrates the slave's acceleration twice and
applies the logarithmic decrement. Here every hit of a recording is found on the hammer
channel, each free decay is analysed by the chosen estimators of :mod:`.estimators`,
and the default fits the acceleration itself (no integration), with confidence
intervals, after deciding between viscous, Coulomb and mixed decay.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validation import check_scalar
from ..errors import InputError, RecordingError
from ..recordings import Recording, channel_si
from . import estimators
from .estimators import Estimate
from .hits import HitWindow, hit_windows, locate_impacts
from .modes import (
    RELATIVE_HEIGHT,
    Mode,
    band_noise_factor,
    band_settle,
    choose_mode,
    find_modes,
    isolate_mode,
)
from .result import HitResult, IdentificationResult, combine_covariances, combine_estimates
from .signals import Integration
from .static import static_stiffness

__all__ = [
    "HitResult",
    "HitWindow",
    "IdentificationResult",
    "analyse_hit",
    "combine_hits",
    "hit_windows",
    "identify",
    "locate_impacts",
    "static_stiffness",
]

METHOD_NAMES = ("auto", "all", *estimators.METHODS)


#: A fit in a band the user chose must explain this share of its decay, or there is no
#: mode there (a band around no peak "identified" 1959 Hz at R^2 0.005).
MIN_BAND_R2 = 0.1

#: Below this share of the decay explained a result is called doubtful (and a mode the
#: pipeline isolated by itself, not asked for, is refused).
DOUBTFUL_R2 = 0.8


def _band_passed(
    windows: list[HitWindow], band: tuple[float, float], source: str, decay_time: float
) -> tuple[list[HitWindow], list[str]]:
    """Each hit band-passed to ``band``, less the band-pass's ringing at both ends.

    The ringing (to 1e-3 of its peak) is left out of the fit where the mode outlasts it
    (``decay_time``, s, its 1/e time); a mode that dies faster keeps it, with a warning.
    """
    out: list[HitWindow] = []
    notes: list[str] = []
    for w in windows:
        fs = 1.0 / float(w.t[1] - w.t[0])
        settle = band_settle(fs, band, 1e-3)
        trim = math.ceil(settle * fs) if settle < decay_time else 0
        end = w.t.size - trim
        if end - (w.start + trim) < 3 * fs / band[0]:
            raise RecordingError(
                f"{source}: the band-pass to {band[0]:g}-{band[1]:g} Hz rings for "
                f"{trim / fs:.2g} s after the hit and before the record's end, which leaves "
                "too little of the decay: choose a wider band (or a longer record)."
            )
        if not trim and not notes:
            notes.append(
                f"the band-pass to {band[0]:.0f}-{band[1]:.0f} Hz rings for {settle:.2g} s, "
                f"longer than the mode decays ({decay_time:.2g} s): its ringing is in the fit "
                "(a wider band rings shorter)."
            )
        acc = isolate_mode(w.t, w.acceleration, band)
        out.append(
            replace(
                w,
                t=w.t[:end],
                acceleration=acc[:end],
                force=None if w.force is None else w.force[:end],
                start=w.start + trim,
            )
        )
    return out, notes


def _widen_for_the_band(res: IdentificationResult, factor: float) -> None:
    """Intervals of a band-passed fit widened by ``sqrt(factor)`` about their estimates.

    The fit's residual variance is the band's share of the noise only, while the noise at
    the mode is all of it (:func:`band_noise_factor`): intervals from it were ~20x too
    narrow for a 10 Hz band at 10 kHz and held the truth 7 % of the time, not 95 %.
    """
    g = math.sqrt(max(factor, 1.0))
    for k, (lo, hi) in list(res.intervals.items()):
        est = getattr(res, k, None)
        if isinstance(est, float) and math.isfinite(est):
            res.intervals[k] = (est - g * (est - lo), est + g * (hi - est))


def analyse_hit(
    window: HitWindow,
    mass: float,
    *,
    method: str = "auto",
    integration: Integration | None = None,
    source: str = "",
    friction_share: float = 0.05,
) -> tuple[HitResult, list[str]]:
    """Run the chosen estimator (and, for ``"all"``, every other) on one hit.

    ``friction_share``: with ``"auto"``, a friction whose drop per cycle is below this
    share of the viscous one is taken as noise and the viscous fit reported (0.05; 0.5
    for a mode isolated from a multi-mode structure, where a band-passed decay is seldom
    exponential enough for AIC and the half-power bandwidth agrees with the viscous fit).

    Returns
    -------
    hit : HitResult
    warnings : list of str
        The window's warnings and those of the analysis (too few cycles, modal mass).
    """
    w, imp = window, window.impact
    tw, aw, start = w.t, w.acceleration, w.start
    kw: dict[str, Any] = {"start": start, "force": w.force, "integration": integration}
    others: dict[str, Estimate | str] = {}
    try:
        if method in ("auto", "all"):
            df = estimators.decay_fit(tw, aw, mass, **kw)
            frictional = df.decay != "viscous" and not _negligible_friction(df, friction_share)
            chosen = df if frictional else estimators.nls(tw, aw, mass, **kw)
            if method == "all":  # keep what already ran beside the other estimators
                others = {"decay-fit": df, chosen.method: chosen}
        else:
            chosen = estimators.METHODS[method](tw, aw, mass, **kw)
    except RecordingError as exc:
        raise RecordingError(f"{source}: hit at {imp.time:.3f} s: {exc}") from None
    if method == "all":  # the rest of the estimators, beside the two already run
        for name, fn in estimators.METHODS.items():
            if name in others:
                continue
            try:
                others[name] = fn(tw, aw, mass, **kw)
            except RecordingError as exc:
                others[name] = str(exc)
    notes = list(w.warnings)
    n_cycles = float(chosen.omega_d / (2 * math.pi) * (tw[-1] - tw[start]))
    amp0 = chosen.info.get("initial_amplitude")
    if chosen.friction_force > 0 and isinstance(amp0, float):
        # a frictional decay stops after A0 / (4 F_k / K) cycles
        n_cycles = min(n_cycles, amp0 * chosen.stiffness / (4 * chosen.friction_force))
    if n_cycles < 10:
        notes.append(f"hit at {imp.time:.3f} s: only {n_cycles:.0f} cycles analysed.")
    frf = others.get("frf")
    if isinstance(frf, Estimate):
        mm = frf.info.get("modal_mass")
        if isinstance(mm, float) and abs(mm / mass - 1) > 0.1:
            notes.append(
                f"the FRF's modal mass {mm:.3f} kg differs from the given "
                f"mass {mass:g} kg by more than 10 %."
            )
    return HitResult(imp, chosen, others, tw, aw, start), notes


def _negligible_friction(e: Estimate, share: float) -> bool:
    """Whether a fitted friction is too small to believe.

    Its amplitude drop per cycle, ``4 F_k / K``, under ``share`` of the viscous one,
    ``2 pi zeta A0``: AIC's choice of a mixed decay is then noise, and the viscous fit (no
    parameter to share the damping with) is the better estimate.
    """
    a0 = e.info.get("initial_amplitude")
    if not isinstance(a0, float) or a0 <= 0 or e.zeta <= 0 or e.stiffness <= 0:
        return False
    return 4 * e.friction_force / e.stiffness < share * 2 * math.pi * e.zeta * a0


def combine_hits(
    hits: list[HitResult],
    mass: float,
    *,
    method: str = "auto",
    warnings: list[str] | None = None,
    integration: Integration | None = None,
    source: str = "",
) -> IdentificationResult:
    """One result from the hits: inverse-variance weighted means and their intervals."""
    ests = [h.estimate for h in hits]
    vals, ivs = combine_estimates(ests)
    if len(ests) == 1:
        ivs = dict(ests[0].intervals)
    decays = {e.decay for e in ests}
    decay = decays.pop() if len(decays) == 1 else "mixed"
    name = ests[0].method
    if method in ("auto", "all"):
        reason = (
            "viscous decay (AIC of the viscous, Coulomb and mixed fits): damped-sinusoid "
            "least squares on the acceleration, no integration, intervals from the "
            "Jacobian"
            if name == "nls"
            else f"{decay} decay (AIC): the exact stick-slip free decay fitted to the "
            "acceleration, which estimates the friction force"
        )
    else:
        reason = f"requested: {method}"
    return IdentificationResult(
        vals["omega_n"],
        vals["omega_d"],
        vals["zeta"],
        vals["stiffness"],
        vals["damping"],
        vals["friction_force"],
        decay,
        name,
        reason,
        ivs,
        hits,
        list(warnings or []),
        mass,
        integration,
        source,
        covariance=combine_covariances(ests),
    )


def identify(
    recording: Recording,
    mass: float,
    *,
    channel: str | None = None,
    hammer: str | None = None,
    sensitivity: float | None = None,
    hammer_sensitivity: float | None = None,
    method: str = "auto",
    integration: Integration | None = None,
    pre_trigger: float = 0.05,
    guard: float = 3e-3,
    mode: int | None = None,
    band: tuple[float, float] | None = None,
    progress: bool = False,
    workers: int | None = None,
) -> IdentificationResult:
    """Identify natural frequency, damping, stiffness and friction from impact tests.

    Parameters
    ----------
    recording : Recording
        Accelerometer channel on the slave and, optionally, the hammer channel.
    mass : float
        Slave mass in kg (weighed), > 0.
    channel : str, optional
        Accelerometer channel (default: the only channel, or ``"slave"``).
    hammer : str, optional
        Hammer force channel; without it hits are found on the acceleration.
    sensitivity, hammer_sensitivity : float, optional
        V per m/s^2 and V per N for channels recorded in volts.
    method : str
        ``"auto"`` (default), ``"all"``, or one of ``nls``, ``logdec``, ``hilbert``,
        ``paper``, ``frf``, ``decay-fit``.
    integration : Integration, optional
        Integration settings for the methods that need displacement (``paper``);
        default a zero-phase high-pass at a fifth of the decay frequency.
    pre_trigger : float
        Seconds before each hit used for the baseline.
    guard : float
        Seconds skipped after the hammer pulse before the free decay.
    mode : int, optional
        Which mode to identify, 1-based by frequency, when the recording has several.
    band : (float, float), optional
        Or the band (Hz) that holds it.
    progress : bool
        A progress bar over the hits on stderr (tqdm).
    workers : int, optional
        Local processes that analyse the hits of a long recording side by side (default
        one a core for the friction-aware methods from :data:`PARALLEL_HITS` hits on;
        1: here, one after the other). The results are the same either way.

    Returns
    -------
    IdentificationResult

    Notes
    -----
    ``"auto"`` runs ``decay-fit`` (viscous, Coulomb and mixed free decays fitted with
    the exact simulator, chosen by AIC). Where the decay is viscous it reports ``nls``,
    the damped-sinusoid fit of the acceleration (no integration, intervals from the
    Jacobian); otherwise ``decay-fit`` itself, which estimates the friction force.
    """
    m = check_scalar("mass", mass, "kg", gt=0.0)
    if method not in METHOD_NAMES:
        raise InputError(f"`method` must be one of {', '.join(METHOD_NAMES)}; got {method!r}.")
    rec = recording
    if band is not None:
        _check_band(band, rec)
    acc, force = _channels(rec, channel, hammer, sensitivity, hammer_sensitivity, pre_trigger)
    impacts = locate_impacts(rec, acc, force, pre_trigger=pre_trigger)
    windows = hit_windows(rec, acc, force, impacts, pre_trigger=pre_trigger, guard=guard)
    job = _Identification(rec, m, windows, method, integration, mode, band, progress, workers)
    res = job.chosen_mode() if mode is not None or band is not None else job.lowest_mode()
    _refuse_or_warn(res, rec)
    return res


def _check_band(band: tuple[float, float], rec: Recording) -> None:
    lo, hi = band
    if not 0.0 <= lo < hi:
        raise InputError(f"`band` must be (low, high) Hz with 0 <= low < high; got {band}.")
    if hi > 0.5 * rec.fs:
        raise InputError(
            f"{rec.source}: `band` reaches {hi:g} Hz, past the recording's Nyquist "
            f"frequency {0.5 * rec.fs:g} Hz (fs {rec.fs:g} Hz)."
        )


def _channels(
    rec: Recording,
    channel: str | None,
    hammer: str | None,
    sensitivity: float | None,
    hammer_sensitivity: float | None,
    pre_trigger: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """The slave's acceleration and the hammer's force (its baseline removed), SI."""
    ch = channel if channel is not None or "slave" not in rec.channels else "slave"
    if ch is None and hammer is not None:
        rest = [k for k in rec.channels if k != hammer]
        ch = rest[0] if len(rest) == 1 else None
    _, acc = channel_si(rec, ch, "acceleration", sensitivity=sensitivity)
    if hammer is None:
        return acc, None
    _, force = channel_si(
        rec, hammer, "force", sensitivity=hammer_sensitivity, check_clipping=False
    )
    base = float(np.mean(force[: max(8, int(pre_trigger * rec.fs))]))
    # in place on our own copy (volts converted); a view of the file's channel is new
    return acc, np.subtract(force, base, out=force if force.flags.writeable else None)


@dataclass
class _Identification:
    """One recording's hits, fitted as a whole or with one mode isolated by a band-pass."""

    rec: Recording
    mass: float
    windows: list[HitWindow]
    method: str
    integration: Integration | None
    mode: int | None
    band: tuple[float, float] | None
    progress: bool
    workers: int | None

    def fit(
        self, ws: list[HitWindow], extra: list[str], within: tuple[float, float] | None = None
    ) -> IdentificationResult:
        """Every hit of ``ws`` analysed and combined; ``within``: the band-pass's band."""
        rec = self.rec
        share = 0.5 if extra else 0.05  # extra: the mode isolated by a band-pass
        kw = {"method": self.method, "integration": self.integration, "source": rec.source}
        hits, notes = _analyse_all(
            ws, self.mass, share, kw, progress=self.progress, workers=self.workers
        )
        res = combine_hits(hits, self.mass, method=self.method, warnings=list(extra) + notes,
                           integration=self.integration, source=rec.source)  # fmt: skip
        if within is not None:
            _widen_for_the_band(res, band_noise_factor(rec.fs, within))
        f = res.omega_d / (2 * math.pi)
        if within is not None and not within[0] <= f <= within[1]:
            # the band-pass kept only this band: a fit outside it fitted what is left of
            # another mode's leakage, not the mode
            raise RecordingError(
                f"{rec.source}: the fit of the mode isolated in {within[0]:.0f}-"
                f"{within[1]:.0f} Hz landed at {f:.0f} Hz, outside it: that mode's decay is "
                "too weak or too short to identify; choose another with `mode` or `band`."
            )
        return res

    def isolated(
        self, found: tuple[Mode, ...] | None = None
    ) -> tuple[list[HitWindow], list[str], tuple[float, float] | None]:
        """The hits band-passed around the chosen mode (unchanged when it stands alone)."""
        w0 = self.windows[0]
        floor = 0.0 if self.band is not None else RELATIVE_HEIGHT  # in a band: any clear peak
        try:
            if found is None:
                found = find_modes(
                    w0.t, w0.acceleration, w0.force, start=w0.start, relative_height=floor
                )
            choice = choose_mode(found, mode=self.mode, band=self.band)
        except RecordingError as exc:
            raise RecordingError(f"{self.rec.source}: {exc}") from None
        if choice.band is None:
            return self.windows, [], None
        chosen = choice.modes[choice.index]
        tau = chosen.quality / (math.pi * chosen.frequency)  # the mode's decay time, s
        ws, extra = _band_passed(self.windows, choice.band, self.rec.source, tau)
        return ws, [choice.note, *extra], choice.band

    def chosen_mode(self) -> IdentificationResult:
        """The mode the user named by ``mode`` or ``band``."""
        res = self.fit(*self.isolated())
        band = self.band
        if band is not None and res.r_squared < MIN_BAND_R2:
            raise RecordingError(
                f"{self.rec.source}: no mode to identify between {band[0]:g} and {band[1]:g} "
                f"Hz: the fit at {res.omega_n / (2 * math.pi):.4g} Hz explains "
                f"{100 * res.r_squared:.2g} % of the band-passed decay (R^2 "
                f"{res.r_squared:.3g} < {MIN_BAND_R2:g}); choose a band around a peak."
            )
        return res

    def lowest_mode(self) -> IdentificationResult:
        """The whole decay fitted; the lowest mode isolated where that fit is not one mode's."""
        rec, w0 = self.rec, self.windows[0]
        with np.errstate(over="ignore", invalid="ignore"):  # a fit of mixed modes may diverge
            res = self.fit(self.windows, [])
        nyquist = res.omega_n / (2 * math.pi) > 0.45 * rec.fs
        span = float(w0.t[-1] - w0.t[w0.start])
        crawl = res.omega_d / (2 * math.pi) * span < 3  # drift, not a ringing mode
        try:  # the first hit's modes, found once for the checks, the choice and the note
            modes: tuple[Mode, ...] | None = find_modes(
                w0.t, w0.acceleration, w0.force, start=w0.start
            )
        except RecordingError:
            modes = None
        if not (res.zeta < 0 or nyquist or crawl or _above_the_lowest_mode(res, modes)):
            if modes is not None:
                _name_other_modes(res, modes, "FRF" if w0.force is not None else "spectrum")
            return res
        # a fit of several modes at once, of drift, or of a higher mode than the lowest:
        # fit the lowest mode, alone
        ws, note, within = self.isolated(modes)
        if not note:
            return res
        res = self.fit(ws, note, within)
        if res.r_squared < DOUBTFUL_R2 and within is not None:
            # nobody asked for this mode: a band-passed decay the fit explains this poorly
            # is no mode's decay
            raise RecordingError(
                f"{rec.source}: the lowest mode, isolated in {within[0]:.0f}-"
                f"{within[1]:.0f} Hz, is too weak to identify: the fit at "
                f"{res.omega_d / (2 * math.pi):.0f} Hz explains "
                f"{max(res.r_squared, 0.0):.0%} of its decay (R^2 "
                f"{res.r_squared:.3f}); choose another with `mode` or `band`."
            )
        return res


def _refuse_or_warn(res: IdentificationResult, rec: Recording) -> None:
    """A poor fit warns; a growing decay or a frequency past the sampling is refused."""
    fit = res.r_squared
    if fit < DOUBTFUL_R2:
        res.warnings.append(
            f"the decay fit explains only {max(fit, 0.0):.0%} of the measured decay (R^2 = "
            f"{fit:.3f}): the parameters are doubtful."
        )
    if res.zeta < 0:
        raise RecordingError(
            f"{rec.source}: the fitted decay grows (zeta = {res.zeta:.3g}): no damping can "
            "be identified from it; choose the mode with `mode` or `band`."
        )
    if res.omega_n / (2 * math.pi) > 0.45 * rec.fs:
        raise RecordingError(
            f"{rec.source}: the fitted frequency {res.omega_n / (2 * math.pi):.0f} Hz is "
            f"beyond what {rec.fs:g} Hz sampling can hold."
        )


#: From this many hits on, ``"auto"`` and ``"all"`` analyse them in several processes.
PARALLEL_HITS = 16

_FORKED: tuple[list[HitWindow], float, float, dict[str, Any]] | None = None


def _analyse_forked(i: int) -> tuple[Estimate, dict[str, Estimate | str], list[str]]:
    """One hit in a forked worker: the windows were inherited, only the answer travels."""
    assert _FORKED is not None
    ws, mass, share, kw = _FORKED
    hit, notes = analyse_hit(ws[i], mass, friction_share=share, **kw)
    return hit.estimate, hit.others, notes


def _analyse_all(
    ws: list[HitWindow],
    mass: float,
    share: float,
    kw: dict[str, Any],
    *,
    progress: bool,
    workers: int | None,
) -> tuple[list[HitResult], list[str]]:
    """Every hit through :func:`analyse_hit`, in order, here or in forked processes.

    Workers are forked (the windows inherited, not pickled) while that is safe
    (:func:`magclamp.parallel.start_method`); each returns its estimates and notes, and
    the hit is assembled here around the parent's own arrays.
    """
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    from threadpoolctl import threadpool_limits

    from ..parallel import cpu_count, progress_bar, start_method

    global _FORKED
    slow = kw["method"] in ("auto", "all")
    if workers is None:
        workers = cpu_count() if slow and len(ws) >= PARALLEL_HITS else 1
    n = min(max(int(workers), 1), len(ws))
    answers: list[tuple[Estimate, dict[str, Estimate | str], list[str]]] = []

    def bar() -> Any:  # made after the fork: its monitor thread must not be copied
        return progress_bar(
            total=len(ws), desc="hits", unit="hit", disable=not progress, leave=False
        )

    # one BLAS thread: the fits' tall Jacobians (a window by 6) ran 1.6x slower with
    # OpenBLAS's threads than with one, and forked workers inherit the limit
    with threadpool_limits(limits=1, user_api="blas"):
        if n > 1 and start_method() == "fork":
            _FORKED = (ws, mass, share, kw)
            try:
                with ProcessPoolExecutor(n, mp_context=mp.get_context("fork")) as pool:
                    done = pool.map(_analyse_forked, range(len(ws)), chunksize=2)
                    with bar() as b:
                        for a in done:
                            answers.append(a)
                            b.update()
            finally:
                _FORKED = None
        else:  # one process (asked, or forking is not safe here: see start_method)
            with bar() as b:
                for w in ws:
                    hit, notes = analyse_hit(w, mass, friction_share=share, **kw)
                    answers.append((hit.estimate, hit.others, notes))
                    b.update()
    hits, notes = [], []
    for w, (est, others, hit_notes) in zip(ws, answers, strict=True):
        hits.append(HitResult(w.impact, est, others, w.t, w.acceleration, w.start))
        notes += hit_notes
    return hits, notes


def _above_the_lowest_mode(res: IdentificationResult, modes: tuple[Mode, ...] | None) -> bool:
    """Whether a viscous fit landed on a mode above the lowest clear one of the FRF.

    A frictional fit is left alone: the spectrum of a decay that stops within cycles is
    all side lobes, below its frequency as above it.
    """
    if res.decay != "viscous" or not modes:
        return False
    f = res.omega_d / (2 * math.pi)
    return any(m.frequency < 0.8 * f for m in modes)


def _name_other_modes(res: IdentificationResult, modes: tuple[Mode, ...], where: str) -> None:
    """Warn when the FRF (or spectrum, ``where``) holds other clear peaks than the fit's."""
    f = res.omega_d / (2 * math.pi)
    others = [m.frequency for m in modes if abs(m.frequency / f - 1) > 0.2]
    if others:
        res.warnings.append(
            f"the {where} has other peaks, at "
            + ", ".join(f"{x:.0f}" for x in others)
            + f" Hz; this fit is of the mode at {f:.0f} Hz (`mode` N or `band` picks another)."
        )
