"""One ``simulate()`` front for every model of the slave; the kernels live in ``_kernels``."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_scalar, real_samples
from ..errors import InputError
from ..grid import check_time
from ..parameters import ClampParameters
from ..results import BatchOfResults, Result, renamed
from ..sampling import dominant_component
from . import _kernels
from .transfer import AmplitudeFormula, Coupling, LinearisedFriction, linearised_friction

__all__ = ["Events", "SimulationResult", "simulate", "simulate_batch"]

Model = Literal["coulomb", "equivalent", "none"]
MODELS: tuple[str, ...] = ("coulomb", "equivalent", "none")
EVENT_NAMES = {
    _kernels.STICK: "stick",
    _kernels.SLIP_FORWARD: "slip forward",
    _kernels.SLIP_BACKWARD: "slip backward",
}
#: Cycles of its strongest sinusoid a master must show for the equivalent-damping model
#: to take Y and omega from it.
MIN_CYCLES = 2.0


@dataclass(frozen=True)
class Events:
    """Stick and slip events of a Coulomb simulation, in time order.

    Attributes
    ----------
    time : ndarray
        Event times in s, located inside their sample interval.
    kind : ndarray of int8
        0 stick, +1 slip forward (start or reversal), -1 slip backward.
    position : ndarray
        Slave position ``r2`` at the event in m.
    """

    time: NDArray[np.float64]
    kind: NDArray[np.int8]
    position: NDArray[np.float64]

    def __len__(self) -> int:
        return int(self.time.size)

    def names(self) -> list[str]:
        """Readable kind of every event."""
        return [EVENT_NAMES[int(k)] for k in self.kind]

    @property
    def n_stops(self) -> int:
        """Number of stick events."""
        return int(np.count_nonzero(self.kind == _kernels.STICK))

    def jump_sizes(self) -> NDArray[np.float64]:
        """Distance slid between each release from stick and the next stop, in m."""
        jumps = []
        for i in range(len(self) - 1):
            if i > 0 and self.kind[i - 1] == _kernels.STICK and self.kind[i] != _kernels.STICK:
                j = i + 1
                while j < len(self) and self.kind[j] != _kernels.STICK:
                    j += 1
                if j < len(self):
                    jumps.append(abs(self.position[j] - self.position[i]))
        return np.asarray(jumps, dtype=float)


def _empty_events() -> Events:
    return Events(np.empty(0), np.empty(0, dtype=np.int8), np.empty(0))


@dataclass(frozen=True)
class SimulationResult(Result):
    """Slave response to a sampled master motion.

    Attributes
    ----------
    t : ndarray
        Sample times in s.
    r1 : ndarray
        Master displacement in m (interpolated linearly between samples).
    r2 : ndarray
        Slave displacement in m.
    v2 : ndarray
        Slave velocity in m/s.
    stuck : ndarray of bool
        True where the slave is held by static friction.
    model : str
        ``"coulomb"``, ``"equivalent"`` or ``"none"``.
    params : ClampParameters
    events : Events
        Stick/slip events (empty for the linear models).
    equivalent : LinearisedFriction or None
        The linearisation used by ``model="equivalent"``.
    """

    t: NDArray[np.float64]
    r1: NDArray[np.float64]
    r2: NDArray[np.float64]
    v2: NDArray[np.float64]
    stuck: NDArray[np.bool_]
    model: str
    params: ClampParameters
    events: Events = field(default_factory=_empty_events)
    equivalent: LinearisedFriction | None = None

    @property
    def error(self) -> NDArray[np.float64]:
        """``r2 - r1`` in m: slave minus master, the :ref:`glossary <error>`'s sign."""
        return self.r2 - self.r1

    @property
    def max_error(self) -> float:
        """Largest ``|r2 - r1|`` in m (:ref:`glossary <error>`)."""
        return float(np.max(np.abs(self.error)))

    @property
    def rms_error(self) -> float:
        """Root-mean-square of ``r2 - r1`` in m (time-weighted, trapezoidal)."""
        dur = self.t[-1] - self.t[0]
        return float(math.sqrt(np.trapezoid(self.error**2, self.t) / dur))

    @property
    def lag(self) -> NDArray[np.float64]:
        """``r1 - r2 = -error`` in m: the paper's lag (deprecated: use :attr:`error`)."""
        renamed("lag", "error", same="its negative")
        return -self.error

    @property
    def max_lag(self) -> float:
        """Deprecated name of :attr:`max_error`."""
        renamed("max_lag", "max_error")
        return self.max_error

    @property
    def rms_lag(self) -> float:
        """Deprecated name of :attr:`rms_error`."""
        renamed("rms_lag", "rms_error")
        return self.rms_error

    @property
    def stick_fraction(self) -> float:
        """Fraction of the time the slave is stuck (from the located events)."""
        dur = self.t[-1] - self.t[0]
        if len(self.events) == 0:
            return 1.0 if bool(self.stuck[0]) else 0.0
        stuck_time = 0.0
        state = bool(self.stuck[0])
        last = self.t[0]
        for tk, kind in zip(self.events.time, self.events.kind, strict=True):
            if state:
                stuck_time += tk - last
            state = kind == _kernels.STICK
            last = tk
        if state:
            stuck_time += self.t[-1] - last
        return float(stuck_time / dur)

    def acceleration(
        self, master_velocity: ArrayLike | None = None, force: ArrayLike | None = None
    ) -> NDArray[np.float64]:
        """Slave acceleration in m/s^2 from the simulated state: spring, damper, friction.

        Parameters
        ----------
        master_velocity : array_like, optional
            Master velocity ``r1'`` in m/s on ``t``; default ``numpy.gradient(r1, t)``.
        force : array_like, optional
            External force on the slave in N (the hammer of an impact test), on ``t``.

        Returns
        -------
        ndarray
            ``(K (r1 - r2) + C (r1' - r2') + force - F_k sign(r2')) / m`` where the slave
            slips and 0 where it is stuck (``"coulomb"``); for ``"equivalent"`` the damping
            is ``C + C_eq`` and no friction force acts; for ``"none"`` only the linear terms.
        """
        p = self.params
        v1 = (
            np.gradient(self.r1, self.t)
            if master_velocity is None
            else np.asarray(master_velocity, dtype=float)
        )
        c, fk, stuck = p.damping, p.friction_force, self.stuck
        if self.model != "coulomb":
            fk, stuck = 0.0, np.zeros(self.t.size, dtype=bool)
            if self.equivalent is not None:
                if not self.equivalent.moves:
                    return np.zeros_like(self.t)
                c += self.equivalent.equivalent_damping or 0.0
        f = p.stiffness * (self.r1 - self.r2) + c * (v1 - self.v2)
        if force is not None:
            f = f + np.asarray(force, dtype=float)
        return np.where(stuck, 0.0, (f - np.sign(self.v2) * fk) / p.mass)

    def stops_per_cycle(self, frequency: float) -> float:
        """Mean number of stops per cycle of a master motion at ``frequency`` Hz.

        Parameters
        ----------
        frequency : float
            The master's frequency in Hz, > 0.
        """
        f = check_scalar("frequency", frequency, "Hz", gt=0.0)
        return self.events.n_stops / ((self.t[-1] - self.t[0]) * f)

    def _columns(self) -> dict[str, Any]:
        return {"time": self.t, "r1": self.r1, "r2": self.r2, "v2": self.v2,
                "error": self.error, "stuck": self.stuck}  # fmt: skip

    def _draw(self, ax: Any) -> None:
        from .plotting import draw_simulation

        draw_simulation(self, ax)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary in SI (``max_lag``, ``rms_lag``: deprecated keys, one release)."""
        jumps = self.events.jump_sizes()
        return {
            "model": self.model,
            "duration": float(self.t[-1] - self.t[0]),
            "samples": int(self.t.size),
            "max_error": self.max_error,
            "rms_error": self.rms_error,
            "max_lag": self.max_error,
            "rms_lag": self.rms_error,
            "stick_fraction": self.stick_fraction,
            "n_stops": self.events.n_stops,
            "n_events": len(self.events),
            "jump_size_mean": float(jumps.mean()) if jumps.size else None,
            "jump_size_max": float(jumps.max()) if jumps.size else None,
            "slave_amplitude": float(0.5 * (self.r2.max() - self.r2.min())),
            "master_amplitude": float(0.5 * (self.r1.max() - self.r1.min())),
            "equivalent_damping": (
                self.equivalent.equivalent_damping if self.equivalent is not None else None
            ),
        }


def _run_linear(
    t: NDArray[np.float64],
    r1: NDArray[np.float64],
    dt: float,
    params: ClampParameters,
    c_rel: float,
    c_abs: float,
    x0: float,
    v0: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    x = np.empty_like(t)
    v = np.empty_like(t)
    prm = np.array([params.mass, params.stiffness, c_rel, c_abs])
    _kernels.linear_kernel(t, r1, prm, np.array([x0, v0]), dt, (x, v))
    return x, v


#: Most sub-intervals the exact stick-slip solution may take (a step longer than a
#: quarter of the slave's damped period is cut into quarters to find every stop).
MAX_SUBINTERVALS = 100_000_000


def _refuse_endless(t: NDArray[np.float64], params: ClampParameters) -> None:
    """Refuse up front a run whose sub-intervals would take hours (no hang)."""
    zeta = params.zeta
    if zeta >= 1.0:
        return
    h_sub = 0.5 * math.pi / (params.omega_n * math.sqrt(1.0 - zeta * zeta))
    duration = float(t[-1] - t[0])
    step = duration / (t.size - 1)
    need = duration / h_sub
    if step > h_sub and need > MAX_SUBINTERVALS:
        raise InputError(
            f"the slave's quarter period ({h_sub:.3g} s, omega_n = {params.omega_n:.3g} rad/s) "
            f"is {step / h_sub:.3g} times shorter than the sample step ({step:.3g} s): the "
            f"exact solution would need ~{need:.3g} sub-intervals (limit "
            f"{MAX_SUBINTERVALS:.0e}); check the mass and stiffness, or sample finer."
        )


def _no_advance(params: ClampParameters, at: float) -> str:
    """Why the stick-slip kernel stopped at ``at`` s: the parameters, when they are odd."""
    head = (
        f"the stick-slip solution does not advance at t = {at:.6g} s (more than 64 stick "
        f"and slip pieces per sample): omega_n = {params.omega_n:.3g} rad/s, zeta = "
        f"{params.zeta:.3g}"
    )
    if 1.0 < params.omega_n < 1e5 and params.zeta < 10.0:  # a clamp's neighbourhood
        return (
            head + " are a clamp's, so the input is one the solver cannot resolve there "
            "(a release at the friction threshold?); please report it with the input."
        )
    return head + " are far outside a clamp's; check the mass, stiffness and damping."


def _run_coulomb(
    t: NDArray[np.float64],
    r1: NDArray[np.float64],
    f_ext: NDArray[np.float64] | None,
    dt: float,
    params: ClampParameters,
    x0: float,
    v0: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_], Events]:
    force = np.zeros(1) if f_ext is None else f_ext
    _refuse_endless(t, params)
    x = np.empty_like(t)
    v = np.empty_like(t)
    st = np.empty(t.size, dtype=np.bool_)
    prm = np.array([params.mass, params.stiffness, params.damping, params.friction_force,
                    params.static_friction])  # fmt: skip
    state = np.array([x0, v0])
    cap = 2 * t.size + 16
    while True:
        ev_t = np.empty(cap)
        ev_k = np.empty(cap, dtype=np.int8)
        ev_x = np.empty(cap)
        n = _kernels.coulomb_kernel(
            t, r1, force, f_ext is not None, prm, state, dt, (x, v, st), (ev_t, ev_k, ev_x)
        )
        if n < 0:
            raise InputError(_no_advance(params, float(t[-n - 1])))
        if n <= cap:
            return x, v, st, Events(ev_t[:n].copy(), ev_k[:n].copy(), ev_x[:n].copy())
        cap = 2 * n


def simulate(
    params: ClampParameters,
    t: ArrayLike,
    r1: ArrayLike,
    model: Model = "coulomb",
    *,
    initial_position: float | None = None,
    initial_velocity: float = 0.0,
    amplitude: float | None = None,
    frequency: float | None = None,
    formula: AmplitudeFormula = "textbook",
    coupling: Coupling = "paper",
    force: ArrayLike | None = None,
) -> SimulationResult:
    """Simulate the slave's lateral motion for a sampled master motion.

    Parameters
    ----------
    params : ClampParameters
        Slave mass, magnetic stiffness, damping and friction, SI.
    t : array_like
        Sample times in s, strictly increasing (need not be uniform).
    r1 : array_like
        Master displacement in m at ``t``, taken as linear between samples.
    model : {"coulomb", "equivalent", "none"}
        ``"none"``: Eq. (3), no friction. ``"equivalent"``: Eq. (7), friction replaced by
        ``C_eq`` of Eq. (4) for the master's dominant amplitude and frequency (or the
        given ``amplitude`` and ``frequency``). ``"coulomb"``: exact stick-slip with
        kinetic and static friction (no smoothing).
    initial_position : float, optional
        Slave position at ``t[0]`` in m; default ``r1[0]`` (at rest, centred).
    initial_velocity : float, optional
        Slave velocity at ``t[0]`` in m/s; default 0.
    amplitude, frequency : float, optional
        Master amplitude (m) and frequency (Hz) for ``"equivalent"``; each one not given
        is taken from the dominant component of ``r1`` (Hann-windowed spectrum peak,
        then a least-squares sine fit).
    formula : {"textbook", "paper"}
        Amplitude formula behind ``C_eq`` (see :func:`magclamp.linearised_friction`).
    coupling : {"paper", "grounded"}
        Where ``C_eq`` acts (see :func:`magclamp.equivalent_transfer_function`).
    force : array_like, optional
        External force on the slave in N at ``t`` (e.g. an impact hammer), linear
        between samples; ``"coulomb"`` model only (set the friction to 0 for a linear
        force response).

    Returns
    -------
    SimulationResult

    Notes
    -----
    All models are exact for master motion linear between samples, the assumption of
    ``scipy.signal.lsim``: between events the motion is linear with a constant friction
    force, so each step is a closed-form matrix exponential, and each stick or slip
    event is located inside its interval by a root find on the closed form.
    With ``"equivalent"``, below the breakaway amplitude ``4 F_k/(pi K)`` the
    linearisation predicts no motion and the slave stays at rest.

    Examples
    --------
    >>> p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.909, friction_force=11.3)
    >>> t = np.arange(20001) / 10000.0
    >>> res = simulate(p, t, 0.002 * np.sin(2 * np.pi * 2.0 * t))
    >>> res.events.n_stops, round(res.max_error * 1e3, 3), round(res.stick_fraction, 3)
    (17, 0.92, 0.551)
    """
    if not isinstance(params, ClampParameters):
        raise InputError(f"`params` must be ClampParameters; got {type(params).__name__}.")
    ta, ra, dt = check_time(t, r1, copy=False)
    x0 = (
        ra[0]
        if initial_position is None
        else check_scalar("initial_position", initial_position, "m")
    )
    v0 = check_scalar("initial_velocity", initial_velocity, "m/s")
    f_ext = None
    if force is not None:
        if model != "coulomb":
            raise InputError(
                "`force` is supported by model='coulomb' (set friction to 0 "
                "for a linear response)."
            )
        _, f_ext, _ = check_time(ta, force, copy=False)
    if model == "none":
        x, v = _run_linear(ta, ra, dt, params, params.damping, 0.0, x0, v0)
        return SimulationResult(ta, ra, x, v, np.zeros(ta.size, bool), "none", params)
    if model == "equivalent":
        if amplitude is None or frequency is None:
            dom = dominant_component(ta, ra)
            # Y and omega of an oscillating master (the paper takes them from hand-driven
            # motion too); a ramp or a constant has none: its "sinusoid" spans a fraction
            # of a cycle (a quarter, 13.5 mm at 0.125 Hz, for a 2 s ramp)
            cycles = dom.frequency * float(ta[-1] - ta[0])
            if cycles < MIN_CYCLES:
                raise InputError(
                    f"the equivalent-damping model needs an oscillating master: its strongest "
                    f"sinusoid ({dom.amplitude:.3g} m at {dom.frequency:.3g} Hz) spans "
                    f"{cycles:.3g} cycles of the record (fewer than {MIN_CYCLES:g}); give "
                    "`amplitude` and `frequency` to use the model anyway."
                )
            amplitude = dom.amplitude if amplitude is None else amplitude
            frequency = dom.frequency if frequency is None else frequency
        if frequency <= 0.0:
            raise InputError("the master motion has no oscillating component; give `frequency`.")
        lf = linearised_friction(params, amplitude, frequency, formula=formula)
        if not lf.moves:
            x = np.full_like(ta, x0)
            return SimulationResult(
                ta,
                ra,
                x,
                np.zeros_like(ta),
                np.ones(ta.size, bool),
                "equivalent",
                params,
                equivalent=lf,
            )
        ceq = lf.equivalent_damping or 0.0
        if coupling == "paper":
            c_rel, c_abs = params.damping + ceq, 0.0
        elif coupling == "grounded":
            c_rel, c_abs = params.damping, ceq
        else:
            raise InputError(f"`coupling` must be 'paper' or 'grounded'; got {coupling!r}.")
        x, v = _run_linear(ta, ra, dt, params, c_rel, c_abs, x0, v0)
        return SimulationResult(
            ta, ra, x, v, np.zeros(ta.size, bool), "equivalent", params, equivalent=lf
        )
    if model == "coulomb":
        if params.static_friction == 0.0 and force is None:
            x, v = _run_linear(ta, ra, dt, params, params.damping, 0.0, x0, v0)
            return SimulationResult(ta, ra, x, v, np.zeros(ta.size, bool), "coulomb", params)
        x, v, st, ev = _run_coulomb(ta, ra, f_ext, dt, params, x0, v0)
        return SimulationResult(ta, ra, x, v, st, "coulomb", params, events=ev)
    raise InputError(f"`model` must be one of {', '.join(MODELS)}; got {model!r}.")


@dataclass(frozen=True)
class BatchResult(BatchOfResults):
    """Stick-slip responses of many cases run at once.

    Attributes
    ----------
    t : ndarray
        Sample times in s, shared by all cases.
    r1, r2, v2 : ndarray, shape (n_cases, n_samples)
        Master and slave displacement (m), slave velocity (m/s).
    stuck : ndarray of bool, shape (n_cases, n_samples)
    n_events : ndarray of int, shape (n_cases,)
        Number of stick/slip events of each case.
    """

    t: NDArray[np.float64]
    r1: NDArray[np.float64]
    r2: NDArray[np.float64]
    v2: NDArray[np.float64]
    stuck: NDArray[np.bool_]
    n_events: NDArray[np.int64]

    @property
    def max_error(self) -> NDArray[np.float64]:
        """Largest ``|r2 - r1|`` of each case in m (:ref:`glossary <error>`)."""
        return np.max(np.abs(self.r2 - self.r1), axis=1)

    @property
    def max_lag(self) -> NDArray[np.float64]:
        """Deprecated name of :attr:`max_error`."""
        renamed("max_lag", "max_error")
        return self.max_error

    @property
    def stick_fraction(self) -> NDArray[np.float64]:
        """Share of the samples each case is stuck (sampled, not from located events)."""
        return np.mean(self.stuck, axis=1)

    def _cases(self) -> dict[str, Any]:
        return {"max_error": self.max_error, "stick_fraction": self.stick_fraction,
                "n_events": self.n_events}  # fmt: skip

    def _draw(self, ax: Any) -> None:
        from .plotting import draw_batch

        draw_batch(self, ax)


def simulate_batch(
    params: list[ClampParameters] | ClampParameters,
    t: ArrayLike,
    r1: ArrayLike,
) -> BatchResult:
    """Exact stick-slip simulation of many parameter sets and/or master signals in parallel.

    Parameters
    ----------
    params : ClampParameters or list of ClampParameters
        One set for all signals, or one per case.
    t : array_like
        Shared sample times in s.
    r1 : array_like, shape (n_samples,) or (n_cases, n_samples)
        One master signal for all parameter sets, or one per case.

    Returns
    -------
    BatchResult

    Notes
    -----
    The cases are split over the machine's cores (numba ``prange``); each slave starts
    at rest at its master's first sample. Use :func:`simulate` for the event list.
    """
    ta, _, dt = check_time(t, np.zeros(np.size(t)))
    plist = [params] if isinstance(params, ClampParameters) else list(params)
    u = np.atleast_2d(np.asarray(real_samples("r1", r1), dtype=float))
    if u.shape[1] != ta.size:
        raise InputError(f"`r1` rows must have {ta.size} samples like `t`; got {u.shape[1]}.")
    if not np.isfinite(u).all():
        raise InputError("`r1` must be finite.")
    n = max(len(plist), u.shape[0])
    if len(plist) not in (1, n) or u.shape[0] not in (1, n):
        raise InputError(
            f"got {len(plist)} parameter sets and {u.shape[0]} signals; "
            "give one of either, or equally many."
        )
    prm = np.array(
        [[p.mass, p.stiffness, p.damping, p.friction_force, p.static_friction] for p in plist],
        dtype=float,
    )
    prm = np.broadcast_to(prm, (n, 5)).copy()
    u = np.ascontiguousarray(np.broadcast_to(u, (n, ta.size)))
    init = np.column_stack([u[:, 0], np.zeros(n)])
    x = np.empty((n, ta.size))
    v = np.empty((n, ta.size))
    st = np.empty((n, ta.size), dtype=np.bool_)
    nev = np.empty(n, dtype=np.int64)
    for p in plist:
        _refuse_endless(ta, p)
    _kernels.coulomb_batch(ta, u, prm, init, dt, x, v, st, nev)
    if (nev < 0).any():
        bad = int(np.flatnonzero(nev < 0)[0])
        p = plist[bad % len(plist)]
        raise InputError(f"case {bad}: " + _no_advance(p, float(ta[-int(nev[bad]) - 1])))
    st[prm[:, 4] == 0.0] = False  # no friction holds a frictionless slave (as simulate)
    return BatchResult(ta, u, x, v, st, nev)
