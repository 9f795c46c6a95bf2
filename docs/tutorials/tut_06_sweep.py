"""
6. A sweep on a Dask cluster
============================

A design sweep over frequency and friction of the paper's clamp, run on a Dask
LocalCluster of two workers (the same spec runs serially, on local processes, or on a
cluster given by its scheduler address, with bitwise the same result), then a map of the
largest error.
"""

# %%
from magclamp.sweep import parse_spec, run

spec = parse_spec(
    """
[clamp]
mass = "0.67kg"
stiffness = "14967N/m"
damping = 0.909
friction_force = "11.3N"
[motion]
kind = "sine"
amplitude = "2mm"
frequency = "5Hz"
duration = "1s"
fs = "10kHz"
[sweep]
frequency = { start = "1Hz", stop = "30Hz", num = 8, log = true }
friction_force = { start = "2N", stop = "14N", num = 6 }
[output]
metrics = ["max_error", "stick_fraction"]
[run]
batch = 8
"""
)
res = run(spec, engine="dask", workers=2, progress=False)
print(res.summary())
fig = res.plot(metric="max_error", x="frequency", y="friction_force").figure
