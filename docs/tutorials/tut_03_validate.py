"""
3. Validating a model against a master/slave recording
======================================================

Accelerometers on master and slave, a hand pushing the master back and forth (the
paper's Figs. 17-18). ``validate`` drives each model with the measured master and
compares the slave; with ``fit=("friction",)`` the stick-slip model fits the friction
force. The recording is a **virtual experiment**: the exact stick-slip model of the
paper's clamp, 1 % noise.
"""

# %%
from magclamp.magnets import paper_gap_parameters
from magclamp.recordings import STANDARD_GRAVITY
from magclamp.synth import synth_hand
from magclamp.validation import validate

p = paper_gap_parameters(5.04e-3).params
rec = synth_hand(p, seed=3, duration=6.0).recording
v = validate(rec, p, sensitivity=10e-3 / STANDARD_GRAVITY, fit=("friction",))
for name, score in v.scores.items():
    print(f"{name:<12} NRMSE {score.nrmse:.3f}   R^2 {score.r_squared:.3f}")
print(f"fitted: {v.fit.fitted} (true friction {p.friction_force} N)")

# %%
# Master on top, measured slave and each model below: the equivalent-damping model of the
# paper misses the stops the stick-slip model reproduces.
fig = v.plot().figure  # the measured slave against each model
