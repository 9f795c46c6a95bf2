"""An independent stick-slip integrator on ``scipy.integrate.solve_ivp`` with events.

This is the alternative a user would otherwise write, kept deliberately separate from
``_kernels`` (numerical ODE integration, brentq for releases, no closed forms) so that
the tests can check the compiled kernel against it and the benchmarks can time it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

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
) -> ReferenceResult:
    """Event-driven stick-slip simulation, one ``solve_ivp`` call per slip piece.

    The master (and an external ``force`` on the slave, in N, when given) is linear
    between samples, so each sample interval is integrated on its own (the right-hand
    side is smooth inside it). Slip ends where the velocity crosses zero (a terminal
    event); a stick ends where ``|K (u - x) + C u' + F|`` reaches ``F_s`` (found with
    ``brentq``).
    """
    m, k, c = params.mass, params.stiffness, params.damping
    fk, fs = params.friction_force, params.static_friction
    x, v = float(r1[0]), 0.0
    mode = 0
    xs, vs, st, md, acc = [x], [v], [True], [0], [0.0]
    ev_t: list[float] = []
    ev_k: list[int] = []
    for i in range(t.size - 1):
        t0, t1 = float(t[i]), float(t[i + 1])
        s = (r1[i + 1] - r1[i]) / (t1 - t0)
        u0 = float(r1[i])
        p0 = 0.0 if force is None else float(force[i])
        ps = 0.0 if force is None else (float(force[i + 1]) - p0) / (t1 - t0)

        def push(tt: float, p0: float = p0, ps: float = ps, t0: float = t0) -> float:
            return p0 + ps * (tt - t0)

        def holding(
            tt: float, xx: float, u0: float = u0, t0: float = t0, s: float = s
        ) -> float:  # what friction must hold while the slave rests
            return k * (u0 + s * (tt - t0) - xx) + c * s + push(tt)

        def accel(
            tt: float,
            xx: float,
            vv: float,
            sigma: float,
            u0: float = u0,
            t0: float = t0,
            s: float = s,
            push: Callable[[float], float] = push,
        ) -> float:  # Newton's law of a slipping slave, the integrated right-hand side
            return (k * (u0 + s * (tt - t0) - xx) + c * (s - vv) + push(tt) - sigma * fk) / m

        tc = t0
        while tc < t1:
            if mode == 0:
                f0 = holding(tc, x)
                if abs(f0) > fs:
                    mode = 1 if f0 > 0 else -1
                else:
                    f1 = holding(t1, x)
                    if abs(f1) <= fs:
                        tc = t1
                        break
                    target = fs if f1 > 0 else -fs
                    tc = brentq(
                        lambda tt, tg=target, xx=x: holding(tt, xx) - tg,
                        tc,
                        t1,
                        xtol=1e-15,
                        rtol=1e-15,
                    )
                    mode = 1 if f1 > 0 else -1
                v = 0.0
                ev_t.append(tc)
                ev_k.append(mode)
                continue
            sigma = float(mode)

            def rhs(
                tt: float,
                y: NDArray[np.float64],
                sigma: float = sigma,
                accel: Callable[..., float] = accel,
            ) -> list[float]:
                return [y[1], accel(tt, y[0], y[1], sigma)]

            def stop(tt: float, y: NDArray[np.float64]) -> float:
                return float(y[1])

            stop.terminal = True  # type: ignore[attr-defined]
            stop.direction = -sigma  # type: ignore[attr-defined]
            sol = solve_ivp(
                rhs, (tc, t1), [x, v], method=method, rtol=rtol, atol=atol, events=stop
            )
            if sol.status == 1 and sol.t_events[0].size:
                tc = float(sol.t_events[0][0])
                x = float(sol.y_events[0][0][0])
                v = 0.0
                f = holding(tc, x)
                if abs(f) <= fs:
                    mode = 0
                else:
                    mode = 1 if f > 0 else -1
                ev_t.append(tc)
                ev_k.append(mode)
                if tc >= t1:
                    break
                continue
            x, v = float(sol.y[0, -1]), float(sol.y[1, -1])
            tc = t1
        xs.append(x)
        vs.append(v)
        st.append(mode == 0)
        md.append(mode)
        acc.append(accel(t1, x, v, float(mode)) if mode else 0.0)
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
