"""Stick-slip: magclamp's exact kernel against solve_ivp with events, lfilter, and itself.

1. solve_ivp with events on the analytic sine master (its best case: a smooth input, one
   integration per slip piece, dense output at 10 kHz), at the tolerance that gives the
   same accuracy as magclamp; both errors measured against magclamp at 1 MHz sampling.
   magclamp's error here is the linear interpolation of the sine at 10 kHz. RK45 at
   its default tolerances comes first: what a user writes first, 1e-3 of the amplitude
   off. Times are the best of repeated calls (20 of magclamp's, 3 of solve_ivp's).
1b. The problem magclamp solves, a sampled master linear between samples (a recording):
   solve_ivp must restart at every sample (magclamp._reference, the test reference).
2. 60 s of stick-slip at 10 kHz against scipy.signal.lfilter of a second-order filter of
   the same length (the floor for a sequential recursion).
3. The batch form: throughput per core, against the same cases run one by one.
"""

from __future__ import annotations

import os
import time

import numba
import numpy as np
import scipy.signal
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from magclamp import ClampParameters, simulate, simulate_batch

P = ClampParameters(
    mass=0.67, stiffness=14967.0, damping=0.909, friction_force=11.3, static_friction_force=13.0
)
Y, F = 3e-3, 3.0  # a hand-like 3 mm, 3 Hz push-pull: stick-slip, several stops per cycle


def master(t):
    return Y * np.sin(2 * np.pi * F * t)


def ivp_smooth(p, t_out, rtol, method="DOP853"):
    """solve_ivp with events on the analytic sine, integrating slip pieces only."""
    m, k, c, fk, fs = p.mass, p.stiffness, p.damping, p.friction_force, p.static_friction
    w = 2 * np.pi * F
    out = np.empty(t_out.size)
    x, v, mode, tc, i = 0.0, 0.0, 0, t_out[0], 0
    tend = t_out[-1]

    def force(tt, xx):
        return k * (Y * np.sin(w * tt) - xx) + c * Y * w * np.cos(w * tt)

    while tc < tend:
        if mode == 0:
            # stuck: scan up to one period ahead for |force| > F_s, then brentq the edge
            grid = np.linspace(tc, min(tend, tc + 1.0 / F), 400)
            over = np.flatnonzero(np.abs(force(grid, x)) > fs)
            if over.size:
                a, b = grid[max(over[0] - 1, 0)], grid[over[0]]
                t_next = brentq(lambda tt, xx=x: abs(force(tt, xx)) - fs, a, b) if a < b else a
            else:
                t_next = grid[-1]
            n = np.searchsorted(t_out, t_next, side="right")
            out[i:n] = x
            i, tc = n, t_next
            if over.size:
                mode = 1 if force(tc, x) > 0 else -1
            continue
        s = float(mode)

        def rhs(tt, y, s=s):
            return [
                y[1],
                (k * (Y * np.sin(w * tt) - y[0]) + c * (Y * w * np.cos(w * tt) - y[1]) - s * fk)
                / m,
            ]

        def stop(tt, y):
            return y[1]

        stop.terminal = True
        stop.direction = -s
        sol = solve_ivp(
            rhs,
            (tc, tend),
            [x, v],
            method=method,
            rtol=rtol,
            atol=rtol * 1e-3,
            events=stop,
            dense_output=True,
        )
        t_stop = sol.t[-1]
        n = np.searchsorted(t_out, t_stop, side="right")
        out[i:n] = sol.sol(t_out[i:n])[0]
        i = n
        x, v, tc = float(sol.y[0, -1]), 0.0, t_stop
        if sol.status == 1:
            f = force(tc, x)
            mode = 0 if abs(f) <= fs else (1 if f > 0 else -1)
    return out


#: Every contender is timed the same way: the best of this many calls after a warm-up.
REPEAT = 3


def timed(fn, repeat=REPEAT):
    """Best wall time of ``repeat`` calls (as timeit reports it) and the last result."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = fn()
        best = min(best, time.perf_counter() - t0)
    return best, r


def part1():
    dur, fs_out = 5.0, 10_000.0
    t = np.arange(round(dur * fs_out) + 1) / fs_out
    fine_t = np.arange(round(dur * 1e6) + 1) / 1e6
    truth = simulate(P, fine_t, master(fine_t)).r2[::100]  # linear-interp error ~1e-11
    simulate(P, t, master(t))
    t_ours, res = timed(lambda: simulate(P, t, master(t)))
    err_ours = np.max(np.abs(res.r2 - truth)) / Y
    print(f"1. solve_ivp with events vs magclamp, {dur:g} s of stick-slip, output at 10 kHz")
    print(
        f"   magclamp.simulate(model='coulomb')  {t_ours * 1e3:8.2f} ms   error {err_ours:.1e} Y"
    )
    # RK45 at its defaults (rtol 1e-3, atol 1e-6) first: what a user writes first
    for method, rtol in (("RK45", 1e-3), ("DOP853", 1e-6), ("DOP853", 1e-8), ("DOP853", 1e-10)):
        t_ivp, y_ivp = timed(lambda rtol=rtol, method=method: ivp_smooth(P, t, rtol, method))
        err = np.max(np.abs(y_ivp - truth)) / Y
        print(
            f"   solve_ivp {method:<6} rtol={rtol:.0e}         {t_ivp * 1e3:8.1f} ms   "
            f"error {err:.1e} Y   ratio {t_ivp / t_ours:8.0f}x"
        )


def part1b():
    from magclamp.slave.reference import simulate_reference

    dur = 1.0
    t = np.arange(round(dur * 10_000) + 1) / 10_000.0
    u = master(t)
    simulate(P, t, u)
    t_ours, res = timed(lambda: simulate(P, t, u))
    truth = simulate_reference(P, t, u, rtol=1e-13, atol=1e-16).r2
    print(f"1b. the same on a sampled master (a recording, linear between samples), {dur:g} s")
    print(
        f"   magclamp.simulate(model='coulomb')  {t_ours * 1e3:8.2f} ms   error "
        f"{np.max(np.abs(res.r2 - truth)) / Y:.1e} Y"
    )
    for rtol in (1e-6, 1e-9):
        t_ivp, ref = timed(
            lambda rtol=rtol: simulate_reference(P, t, u, rtol=rtol, atol=rtol * 1e-3)
        )
        err = np.max(np.abs(ref.r2 - truth)) / Y
        print(
            f"   solve_ivp per sample rtol={rtol:.0e}      {t_ivp * 1e3:8.1f} ms   error "
            f"{err:.1e} Y   ratio {t_ivp / t_ours:8.0f}x"
        )


#: Rounds of part 2, each one call of both contenders back to back: this VM's vCPUs share
#: their cores, and one call of the same code took 19-67 ms within a minute (21 Dec), so
#: the best of many rounds is the machine's own speed and the median ratio its spread.
ROUNDS = 30


def part2():
    t = np.arange(600_000) / 10_000.0
    u = master(t)
    b, a = scipy.signal.butter(2, 0.01)
    simulate(P, t, u)
    scipy.signal.lfilter(b, a, u)
    ours, lf = [], []
    for _ in range(ROUNDS):
        ours.append(timed(lambda: simulate(P, t, u), repeat=1)[0])
        lf.append(timed(lambda: scipy.signal.lfilter(b, a, u), repeat=1)[0])
    t_ours, t_lf = min(ours), min(lf)
    ratios = np.array(ours) / np.array(lf)
    res = simulate(P, t, u)
    print(
        f"2. 60 s at 10 kHz ({t.size} samples), {res.events.n_stops} stops, "
        f"stick fraction {res.stick_fraction:.2f}; best of {ROUNDS} rounds"
    )
    print(f"   magclamp.simulate(model='coulomb')  {t_ours * 1e3:8.2f} ms")
    print(
        f"   scipy.signal.lfilter (2nd order)    {t_lf * 1e3:8.2f} ms   magclamp / lfilter "
        f"{t_ours / t_lf:5.2f}x (goal <= 4x, issue 12)"
    )
    print(
        f"   round by round: median {np.median(ratios):5.2f}x, "
        f"{np.min(ratios):5.2f}x to {np.max(ratios):5.2f}x (the machine's spread)"
    )


def best(fn, repeat=5):
    return min(timed(fn)[0] for _ in range(repeat))


def part3():
    t = np.arange(100_001) / 10_000.0  # 10 s at 10 kHz
    u = master(t)
    cases = [
        P.with_(stiffness=k, friction_force=f, static_friction_force=f * 1.15)
        for k in np.linspace(3000, 15000, 8)
        for f in np.linspace(4.0, 12.0, 8)
    ]
    simulate_batch(cases[:2], t, u)
    simulate(cases[0], t, u)
    cores = numba.get_num_threads()
    t_serial = best(lambda: [simulate(c, t, u) for c in cases])
    t_batch = best(lambda: simulate_batch(cases, t, u))
    numba.set_num_threads(1)
    t_one = best(lambda: simulate_batch(cases, t, u))
    numba.set_num_threads(cores)
    n = len(cases)
    print(
        f"3. batch: {n} parameter sets x 10 s at 10 kHz, {cores} threads "
        f"({os.cpu_count()} cores), best of 5"
    )
    print(f"   one by one (simulate)     {t_serial:6.3f} s   {n / t_serial:7.1f} cases/s")
    print(f"   simulate_batch, 1 thread  {t_one:6.3f} s   {n / t_one:7.1f} cases/s")
    print(
        f"   simulate_batch, {cores} threads {t_batch:6.3f} s   {n / t_batch:7.1f} cases/s = "
        f"{n / t_batch / cores:6.1f} cases/s per core "
        f"({n * t.size / t_batch / cores / 1e6:4.1f} M samples/s per core); "
        f"{t_one / t_batch:4.2f}x over 1 thread, {t_serial / t_batch:4.2f}x over one by one"
    )


if __name__ == "__main__":
    part1()
    part1b()
    part2()
    part3()
