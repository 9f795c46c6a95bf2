"""
4. Designing the magnets for a range of panels
==============================================

Attraction and lateral stiffness of the clamp's 9 + 9 magnets against the gap, from the
cylinder-pair Bessel integrals; then the planar clamp for one panel, with the pull-out
offset past which the slave is lost.
"""

# %%
import numpy as np

from magclamp.magnets import MagnetLayout, magnet_forces
from magclamp.planar import PlanarParameters
from magclamp.report.figures import magnets_figure

for grade_j, name in ((1.19, "N35"), (1.30, "N42"), (1.46, "N52")):
    layout = MagnetLayout.clamp(12.7e-3, 12.7e-3, grade_j)
    f = magnet_forces(layout, [4e-3, 6e-3, 8e-3])
    print(
        name, "F_z (N):", np.round(f.axial_force, 1), " K_r (N/m):", np.round(f.lateral_stiffness)
    )

fig = magnets_figure(magnet_forces(MagnetLayout.clamp(), np.linspace(3e-3, 15e-3, 40)))

# %%
# The planar clamp at a 2.54 mm panel from the magnets alone: pull-out and skip.
pp = PlanarParameters.from_magnets(MagnetLayout.clamp(), 5.04e-3, inertia=1.2e-3)
print(f"pull-out offset {pp.pull_out_offset * 1e3:.2f} mm")
print(f"skip angle {np.degrees(pp.skip_angle):.1f} deg")
