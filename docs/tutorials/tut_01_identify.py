"""
1. From an impact-hammer recording to mass, stiffness, damping and friction
===========================================================================

A hammer strikes the slave; an accelerometer records its ringing. The decay gives the
natural frequency and the damping; with the weighed mass they give the stiffness and the
viscous damping, and a decay that ends early gives the friction. The recording here is a
**virtual experiment** (``magclamp.synth``: the paper's clamp at the 5 mm gap, simulated
with 1 % sensor noise, a 10 mV/g accelerometer and a 0.23 mV/N hammer), written as NI TDMS
as a lab's DAQ would write it.
"""

# %%
import tempfile
from pathlib import Path

from magclamp import ClampParameters
from magclamp.identification import identify
from magclamp.recordings import STANDARD_GRAVITY, read_recording, write_recording
from magclamp.synth import synth_impact

truth = ClampParameters(mass=0.67, stiffness=14967.0, damping=0.909)
test = synth_impact(truth, noise=0.01, seed=1, hits=2)
folder = Path(tempfile.mkdtemp())
write_recording(test.recording, folder / "impact_5mm.tdms")

# %%
# Read it back as a user would, and identify. The channels are in volts: the
# sensitivities turn them into m/s^2 and N.
rec = read_recording(folder / "impact_5mm.tdms")
res = identify(
    rec,
    0.67,
    sensitivity=10e-3 / STANDARD_GRAVITY,
    hammer_sensitivity=0.23e-3,
)
print(f"omega_n = {res.omega_n:.2f} rad/s (true {truth.omega_n:.2f})")
print(f"zeta    = {res.zeta:.5f}   (true {truth.zeta:.5f})")
print(f"K       = {res.stiffness:.0f} N/m  (true {truth.stiffness:.0f})")
print(f"C       = {res.damping:.3f} N s/m (true {truth.damping:.3f})")

# %%
# The decay after the first hit, the fitted damped sinusoid and its envelope (the
# paper's Fig. 10).
fig = res.plot().figure  # the first hit's decay and its fit
