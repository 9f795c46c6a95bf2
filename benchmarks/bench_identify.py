"""Identification of long recordings: an hour of TDMS and 2 000 s of CSV, both at 10 kHz.

A synthetic TDMS recording of 900 hammer hits (one every 4 s) is written once; a child
process then reads and identifies it, printing its wall time and peak memory (RSS) beside
the size of the data, so the figure covers reading and analysis only.

Then a CSV of 2e7 rows (time, hammer, slave; 500 hits) as ``write_csv`` formats it:
``magclamp identify`` on it (the friction-aware ``auto``, every hit) against what a user
would otherwise write, ``numpy.loadtxt`` and ``pandas.read_csv`` of the whole file, each
in a child of its own for its peak memory.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CHILD = r"""
import json, resource, sys, time
from magclamp.identification import identify
from magclamp.recordings import read_recording
path, method, nhits = sys.argv[1], sys.argv[2], int(sys.argv[3])
t0 = time.perf_counter()
rec = read_recording(path)
t_read = time.perf_counter() - t0
if nhits:
    n = int(nhits * 4.0 * rec.fs)
    from magclamp.recordings import Recording
    rec = Recording(rec.t[:n], {k: v[:n] for k, v in rec.channels.items()}, rec.units,
                    rec.source)
res = identify(rec, 0.67, hammer="hammer", channel="slave", sensitivity=10e-3 / 9.80665,
               hammer_sensitivity=0.23e-3, method=method)
wall = time.perf_counter() - t0
print(json.dumps({"read": t_read, "wall": wall, "hits": len(res.hits),
                  "peak_rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
                  "omega_n": res.omega_n, "samples": int(rec.t.size)}))
"""


WRITER = r"""
import json, sys
from pathlib import Path
from magclamp import ClampParameters
from magclamp.synth import synth_impact
from magclamp.recordings import write_recording
p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.909)
test = synth_impact(p, duration=4.0, hits=900, noise=0.01, seed=1)
write_recording(test.recording, Path(sys.argv[1]))
print(json.dumps({"samples": int(test.recording.t.size), "omega_n": p.omega_n}))
"""


CSV_WRITER = r"""
import json, sys
import numpy as np
from magclamp import ClampParameters
from magclamp.synth import synth_impact
p = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.909)
rec = synth_impact(p, duration=4.0, hits=int(sys.argv[2]), noise=0.01, seed=1).recording
names = list(rec.channels)
with open(sys.argv[1], "w") as fh:  # write_csv's layout, a million rows at a time
    fh.write(",".join(["time"] + [f"{k} [{rec.units[k]}]" for k in names]) + "\n")
    for i in range(0, rec.t.size, 1_000_000):
        cols = [rec.t[i : i + 1_000_000]] + [rec.channels[k][i : i + 1_000_000] for k in names]
        np.savetxt(fh, np.column_stack(cols), delimiter=",", fmt="%.9g")
print(json.dumps({"samples": int(rec.t.size)}))
"""

CSV_CHILD = r"""
import json, resource, sys, time
how, path = sys.argv[1], sys.argv[2]
t0 = time.perf_counter()
if how == "magclamp-read":
    from magclamp.recordings import read_recording
    rec = read_recording(path)
    t_read = time.perf_counter() - t0
    out = {"rows": int(rec.t.size)}
elif how == "magclamp":
    from magclamp.identification import identify
    from magclamp.recordings import read_recording
    rec = read_recording(path)
    t_read = time.perf_counter() - t0
    res = identify(rec, 0.67, hammer="hammer", channel="slave",
                   sensitivity=10e-3 / 9.80665, hammer_sensitivity=0.23e-3)
    out = {"hits": len(res.hits), "omega_n": res.omega_n}
elif how == "loadtxt":
    import numpy as np
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    t_read = time.perf_counter() - t0
    out = {"rows": int(data.shape[0])}
else:
    import pandas as pd
    data = pd.read_csv(path).to_numpy()
    t_read = time.perf_counter() - t0
    out = {"rows": int(data.shape[0])}
out.update(read=t_read, wall=time.perf_counter() - t0,
           peak_rss=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
print(json.dumps(out))
"""


def child(code: str, *args: str) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def bench_csv(tmp: Path, hits: int = 500) -> None:
    path = tmp / "long.csv"
    t0 = time.perf_counter()
    n = child(CSV_WRITER, str(path), str(hits))["samples"]
    size = path.stat().st_size
    samples = 3 * n * 8  # time and two channels as float64
    print(
        f"CSV of {n} rows, {size / 2**20:.0f} MiB of text, {samples / 2**20:.0f} MiB as "
        f"float64 (written in {time.perf_counter() - t0:.1f} s)"
    )
    r = child(CSV_CHILD, "magclamp", str(path))
    print(
        f"  magclamp identify (auto, {r['hits']} hits): wall {r['wall']:.1f} s (read "
        f"{r['read']:.1f} s), peak memory {r['peak_rss'] / 2**20:.0f} MiB = "
        f"{r['peak_rss'] / size:.2f}x the file, {r['peak_rss'] / samples:.2f}x its samples"
    )
    rd = child(CSV_CHILD, "magclamp-read", str(path))
    print(
        f"  magclamp read_recording alone: {rd['read']:.1f} s, peak memory "
        f"{rd['peak_rss'] / 2**20:.0f} MiB = {rd['peak_rss'] / samples:.2f}x its samples"
    )
    for how in ("loadtxt", "pandas"):
        try:
            p = child(CSV_CHILD, how, str(path))
        except subprocess.CalledProcessError as exc:
            print(f"  {how}: failed ({exc.stderr.strip().splitlines()[-1]})")
            continue
        print(
            f"  {how} of the whole file: read {p['read']:.1f} s = {p['read'] / rd['read']:.2f}x "
            f"magclamp's read, peak memory {p['peak_rss'] / 2**20:.0f} MiB = "
            f"{p['peak_rss'] / rd['peak_rss']:.2f}x magclamp's read"
        )


def run(path: Path, method: str, nhits: int = 0) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(path), method, str(nhits)],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    # every step in its own process: a child inherits its parent's peak resident size
    # at fork, so the parent stays small and the synthesis happens elsewhere
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "hour.tdms"
        t0 = time.perf_counter()
        made = json.loads(
            subprocess.run(
                [sys.executable, "-c", WRITER, str(path)],
                capture_output=True,
                text=True,
                check=True,
            )
            .stdout.strip()
            .splitlines()[-1]
        )
        n = made["samples"]
        data_bytes = 2 * n * 8
        print(
            f"one hour at 10 kHz: {n} samples a channel, 2 channels, "
            f"{data_bytes / 2**20:.0f} MiB as float64 (written in "
            f"{time.perf_counter() - t0:.1f} s)"
        )
        r = run(path, "nls")
        print(
            f"  method nls, all {r['hits']} hits: wall {r['wall']:.1f} s (read {r['read']:.1f} "
            f"s), peak memory {r['peak_rss'] / 2**20:.0f} MiB = "
            f"{r['peak_rss'] / data_bytes:.1f}x the data; omega_n {r['omega_n']:.3f} rad/s "
            f"(true {made['omega_n']:.3f})"
        )
        r = run(path, "auto", nhits=20)
        print(
            f"  method auto (friction-aware), first 20 hits: wall {r['wall']:.1f} s, "
            f"{(r['wall'] - r['read']) / r['hits']:.2f} s a hit after reading"
        )


if __name__ == "__main__":
    main()
    with tempfile.TemporaryDirectory() as d:
        bench_csv(Path(d))
