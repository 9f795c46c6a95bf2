"""
2. Will the slave follow? Panel thickness and a motion to lag, regime and verdict
=================================================================================

The clamp's parameters for a panel come from the paper's measured tables
(``gap_parameters``): a thicker panel means a larger gap, weaker magnets, a wider friction
dead band. For a master moving 2 mm back and forth at 2 Hz the exact steady state gives
the regime and the lag; a feed gives the constant lag ``F_k / K``.
"""

# %%

from magclamp import simulate
from magclamp.magnets import gap_parameters
from magclamp.motions import sine
from magclamp.slave import steady_state

for panel in (1.5e-3, 2.54e-3, 4e-3):
    p = gap_parameters(panel).params
    st = steady_state(p, 2e-3, 2.0)
    print(
        f"panel {panel * 1e3:4.2f} mm: K = {p.stiffness:6.0f} N/m, "
        f"F_k = {p.friction_force:5.2f} N, "
        f"{st.regime}, max error {st.max_error * 1e3:.2f} mm, dead band {p.dead_band * 1e3:.2f} mm"
    )

# %%
# The time history at the paper's 2.54 mm panel: the slave sticks (shaded) at every
# reversal, and the lag never falls below the dead band while it slides.
p = gap_parameters(2.54e-3).params
m = sine(2e-3, 2.0, 2.0, 1e4)
res = simulate(p, m.t, m.r1, model="coulomb")
verdict = "follows within 1 mm" if res.max_error <= 1e-3 else "exceeds 1 mm"
print(f"max error {res.max_error * 1e3:.3f} mm: {verdict}")
fig = res.plot().figure  # master and slave, the stuck spans shaded
