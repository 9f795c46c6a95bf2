"""An independent stick-slip integrator on ``scipy.integrate.solve_ivp`` with events.

This is the alternative a user would otherwise write, kept deliberately separate from
``_kernels`` (numerical ODE integration, brentq for releases, no closed forms) so that
the tests can check the compiled kernel against it and the benchmarks can time it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ..parameters import ClampParameters


@dataclass(frozen=True)
class ReferenceResult:
    """Slave state at the sample times and the event list."""

    t: NDArray[np.float64]
    r2: NDArray[np.float64]
    v2: NDArray[np.float64]
    stuck: NDArray[np.bool_]
    event_times: NDArray[np.float64]
    event_kinds: NDArray[np.int8]
    #: The state at each sample: 0 stuck, +1 or -1 slipping forward or back.
    modes: NDArray[np.int8] | None = None
    #: The slave's acceleration at each sample, m/s^2: the integrated right-hand side at
    #: the state reached there (0 where the slave rests on the panel).
    a2: NDArray[np.float64] | None = None


def simulate_reference(
    params: ClampParameters,
    t: NDArray[np.float64],
    r1: NDArray[np.float64],
    *,
    rtol: float = 1e-12,
    atol: float = 1e-15,
    method: str = "DOP853",
    force: NDArray[np.float64] | None = None,
    initial_position: float | None = None,
) -> ReferenceResult:
    """Event-driven stick-slip simulation, one ``solve_ivp`` call per slip piece.

    The master (and an external ``force`` on the slave, in N, when given) is linear
    between samples, so each sample interval is integrated on its own (the right-hand
    side is smooth inside it). Slip ends where the velocity crosses zero (a terminal
    event); a stick ends where ``|K (u - x) + C u' + F|`` reaches ``F_s`` (found with
    ``brentq``). The slave starts at rest, at ``initial_position`` (m; default ``r1[0]``).
    """
    x, v = float(r1[0] if initial_position is None else initial_position), 0.0
    mode = 0
    xs, vs, st, md, acc = [x], [v], [True], [0], [0.0]
    ev_t: list[float] = []
    ev_k: list[int] = []
    solver = {"method": method, "rtol": rtol, "atol": atol}
    for i in range(t.size - 1):
        t0, t1 = float(t[i]), float(t[i + 1])
        p0 = 0.0 if force is None else float(force[i])
        ps = 0.0 if force is None else (float(force[i + 1]) - p0) / (t1 - t0)
        iv = _Interval(params, t0, float(r1[i]), (r1[i + 1] - r1[i]) / (t1 - t0), p0, ps)
        x, v, mode = iv.advance(t1, x, v, mode, ev_t, ev_k, solver)
        xs.append(x)
        vs.append(v)
        st.append(mode == 0)
        md.append(mode)
        acc.append(iv.accel(t1, x, v, float(mode)) if mode else 0.0)
    return ReferenceResult(
        np.asarray(t, float),
        np.array(xs),
        np.array(vs),
        np.array(st),
        np.array(ev_t),
        np.array(ev_k, dtype=np.int8),
        np.array(md, dtype=np.int8),
        np.array(acc),
    )


@dataclass(frozen=True)
class _Interval:
    """One sample interval: the master ``u0 + s (t - t0)``, the push ``p0 + ps (t - t0)``."""

    params: ClampParameters
    t0: float
    u0: float
    s: float
    p0: float
    ps: float

    def holding(self, tt: float, xx: float) -> float:
        """What friction must hold while the slave rests at ``xx``."""
        p = self.params
        u = self.u0 + self.s * (tt - self.t0)
        return p.stiffness * (u - xx) + p.damping * self.s + self.p0 + self.ps * (tt - self.t0)

    def accel(self, tt: float, xx: float, vv: float, sigma: float) -> float:
        """Newton's law of a slave slipping in direction ``sigma``: the right-hand side."""
        p = self.params
        u = self.u0 + self.s * (tt - self.t0)
        push = self.p0 + self.ps * (tt - self.t0)
        spring = p.stiffness * (u - xx) + p.damping * (self.s - vv)
        return (spring + push - sigma * p.friction_force) / p.mass

    def advance(
        self,
        t1: float,
        x: float,
        v: float,
        mode: int,
        ev_t: list[float],
        ev_k: list[int],
        solver: dict[str, Any],
    ) -> tuple[float, float, int]:
        """The state at ``t1``, every stick and slip on the way appended to the events."""
        fs = self.params.static_friction
        tc = self.t0
        while tc < t1:
            if mode == 0:
                f0 = self.holding(tc, x)
                if abs(f0) > fs:
                    mode = 1 if f0 > 0 else -1
                else:
                    f1 = self.holding(t1, x)
                    if abs(f1) <= fs:
                        break
                    target = fs if f1 > 0 else -fs
                    tc = brentq(lambda tt, tg=target, xx=x: self.holding(tt, xx) - tg, tc, t1,
                                xtol=1e-15, rtol=1e-15)  # fmt: skip
                    mode = 1 if f1 > 0 else -1
                v = 0.0
                ev_t.append(tc)
                ev_k.append(mode)
                continue
            sigma = float(mode)

            def rhs(tt: float, y: NDArray[np.float64], sigma: float = sigma) -> list[float]:
                return [y[1], self.accel(tt, y[0], y[1], sigma)]

            def stop(tt: float, y: NDArray[np.float64]) -> float:
                return float(y[1])

            stop.terminal = True  # type: ignore[attr-defined]
            stop.direction = -sigma  # type: ignore[attr-defined]
            sol = solve_ivp(rhs, (tc, t1), [x, v], events=stop, **solver)
            if not (sol.status == 1 and sol.t_events[0].size):
                return float(sol.y[0, -1]), float(sol.y[1, -1]), mode
            tc = float(sol.t_events[0][0])
            x = float(sol.y_events[0][0][0])
            v = 0.0
            f = self.holding(tc, x)
            mode = 0 if abs(f) <= fs else (1 if f > 0 else -1)
            ev_t.append(tc)
            ev_k.append(mode)
        return x, v, mode
