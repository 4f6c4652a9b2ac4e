"""
Table 1 and Figs. 7-8 of the paper
==================================

The paper's case (section 4): the quarter car at 5-30 km/h over the parabolic bump, N = 5 beam
modes, bonded ("NO") and with loss of contact ("YES", the unilateral law and the paper's rule),
beside the printed values. Then the run at 15 km/h drawn as the paper's Figs. 7-8.
"""

# %%
# Table 1, recomputed
# -------------------
from wheelhop.analysis.studies.plots import simulation_figure, table1_figure
from wheelhop.analysis.studies.table1 import format_table, table1
from wheelhop.model import Parameters, Scenario, from_kmh, simulate

rows = table1()
print(format_table(rows))
fig = table1_figure(rows)

# %%
# Figs. 7-8: body acceleration and contact force at 15 km/h
# ---------------------------------------------------------
# With loss of contact (the unilateral law) beside the bonded run; flight is shaded.
params = Parameters()
yes = simulate(params, Scenario(V=from_kmh(15)), contact="unilateral")
no = simulate(params, Scenario(V=from_kmh(15)), contact="bonded")
print(f"acc RMS {yes.acc_rms:.3f} m/s^2 (bonded {no.acc_rms:.3f}), T_LC {yes.t_lc:.3f} s, {yes.lift_offs} lift-offs")
fig = simulation_figure(yes, no)
