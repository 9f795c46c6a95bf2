"""Sweep engines: 2 000 cases of 2 s at 10 kHz, cases per second and overhead.

The spec sweeps frequency x friction (40 x 50 cases) of the paper's clamp under a 2 mm
sine; each engine runs the same batches (64 cases each). The overhead is the engine's
time against the ideal, the serial time divided by the workers. "processes" and "dask"
include starting their workers, as a `magclamp sweep` run pays it (local processes and
Dask's LocalCluster workers are forked); "dask, running cluster" is a second run on
a cluster already up (warm workers): the engine's own overhead. Issue 12's goal: within
10 % with 2 workers.

The machine's own floor is printed beside it: the two halves of the grid run serially in
two independent Python processes started together, no engine at all. On a virtual
machine two busy cores are not twice one (shared caches, a hypervisor); the overhead an
engine can remove is what lies above that floor.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from magclamp.sweep import parse_spec, run

#: The example spec (examples/sweep.toml), its grid widened to 40 x 50 in batches of 64.
EXAMPLE = (Path(__file__).resolve().parents[1] / "examples" / "sweep.toml").read_text()
SPEC = (
    EXAMPLE.split("[sweep]")[0]
    + """[sweep]
frequency = { start = "1Hz", stop = "40Hz", num = 40 }
friction_force = { start = "2N", stop = "14N", num = 50 }
[output]
metrics = ["max_error", "stick_fraction", "amplitude_ratio"]
[run]
batch = 64
"""
)


REPEAT = 3

HALF = r"""
import sys, time
from magclamp.sweep import parse_spec, run
spec = parse_spec(sys.argv[1])
run(parse_spec(sys.argv[1].replace("num = 20", "num = 1")), engine="serial", progress=False)
time.sleep(max(0.0, float(sys.argv[2]) - time.time()))  # both start together
t0 = time.time()
run(spec, engine="serial", progress=False)
print(t0, time.time())
"""


def floor() -> float:
    """Wall time of the two grid halves in two plain processes, started together."""
    whole = 'start = "1Hz", stop = "40Hz", num = 40'
    halves = [
        SPEC.replace(whole, f'start = "{a}Hz", stop = "{b}Hz", num = 20')
        for a, b in ((1, 20), (21, 40))
    ]
    at = time.time() + 5.0
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", HALF, h, str(at)], stdout=subprocess.PIPE, text=True
        )
        for h in halves
    ]
    spans = [tuple(map(float, p.communicate()[0].split())) for p in procs]
    return max(b for _, b in spans) - min(a for a, _ in spans)


def main() -> None:
    spec = parse_spec(SPEC)
    workers = 2
    run(parse_spec(SPEC.replace("num = 40", "num = 1")), engine="serial", progress=False)
    # the best of REPEAT runs each: on a shared virtual machine one run of a serial sweep
    # took anywhere from 1.38 to 1.69 s within the hour
    times: dict[str, float] = {}
    for _ in range(REPEAT):
        for engine in ("serial", "processes", "dask"):
            t0 = time.perf_counter()
            ds = run(spec, engine=engine, workers=workers, progress=False)
            dt = time.perf_counter() - t0
            times[engine] = min(times.get(engine, dt), dt)
            assert bool(ds["done"].all())
    import logging

    from distributed import LocalCluster

    # an existing cluster (its workers started and warm): the engine's steady overhead
    with LocalCluster(
        n_workers=workers, threads_per_worker=1, dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster:  # fmt: skip
        run(spec, engine="dask", scheduler=cluster.scheduler_address, progress=False)
        key = "dask, running cluster"
        for _ in range(REPEAT):
            t0 = time.perf_counter()
            run(spec, engine="dask", scheduler=cluster.scheduler_address, progress=False)
            dt = time.perf_counter() - t0
            times[key] = min(times.get(key, dt), dt)
    machine = min(floor() for _ in range(REPEAT))
    n = spec.n_cases
    ideal = times["serial"] / workers
    print(
        f"sweep: {n} cases of 2 s at 10 kHz (sine, stick-slip), batches of 64, {workers} "
        f"workers, best of {REPEAT}"
    )
    for engine, dt in times.items():
        over = (
            "" if engine == "serial" else f"   overhead {dt / ideal - 1:+6.1%} vs serial/{workers}"
        )
        print(f"  {engine:<22} {dt:7.2f} s   {n / dt:8.0f} cases/s{over}")
    print(
        f"  machine floor (two plain processes, half the grid each) {machine:.2f} s = "
        f"{machine / ideal - 1:+.1%} vs serial/{workers}; above it: "
        + ", ".join(f"{e} {times[e] / machine - 1:+.1%}" for e in times if e != "serial")
    )
    sys.stdout.flush()


if __name__ == "__main__":
    main()
