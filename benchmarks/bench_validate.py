"""A whole validation: 10 s at 10 kHz, master and slave, all three models.

Timed after start-up (imports and the compiled kernels' first call), best of 5, with the
time split into integration and the three simulations for reference.
"""

from __future__ import annotations

import time

from magclamp.magnets import paper_gap_parameters
from magclamp.synth import synth_hand
from magclamp.validation import validate


def main() -> None:
    p = paper_gap_parameters(5.04e-3).params
    test = synth_hand(p, duration=10.0, fs=10_000.0, seed=3)
    validate(test.recording, p, sensitivity=test.sensitivity)  # start-up: compile, caches
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        res = validate(test.recording, p, sensitivity=test.sensitivity)
        times.append(time.perf_counter() - t0)
    scores = ", ".join(f"{k} R^2 {s.r_squared:.3f}" for k, s in res.scores.items())
    print(
        f"validation of 10 s at 10 kHz ({res.t.size} samples a channel), models none, "
        f"equivalent, coulomb: {min(times) * 1e3:.0f} ms (best of 5; {scores})"
    )
    t0 = time.perf_counter()
    fitted = validate(
        test.recording,
        p.with_(friction_force=8.0),
        sensitivity=test.sensitivity,
        fit=("friction",),
    )
    assert fitted.fit is not None
    print(
        f"  with --fit friction: {time.perf_counter() - t0:.2f} s, friction "
        f"{fitted.fit.fitted['friction']:.2f} N (true {p.friction_force} N)"
    )


if __name__ == "__main__":
    main()
