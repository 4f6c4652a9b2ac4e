"""
The hybrid OCP and its replay
=============================

Where keeping the wheel on the road is infeasible within the limits, the full-preview OCP first
says by how much (least violation), then lets the wheel fly: a smooth switch of the contact state,
tightened step by step, refined by the multi-phase OCP, and every solution's force replayed on the
hybrid simulator. Here the rigid road (N = 0) with the tight limits (5 kN, 0.10 m) at 20 km/h.
"""

import matplotlib.pyplot as plt

from wheelhop.model import Parameters, Scenario, Structure, from_kmh
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.optimal.preview import solve_full_preview
from wheelhop.ocp.settings import TIGHT_LIMITS

case = ControlCase.build(Parameters(), Scenario(V=from_kmh(20)), Structure(N=0), limits=TIGHT_LIMITS)
result = solve_full_preview(case)
print(result.solution.report())
print("replay:", result.check)
replay = result.replay
print(f"replayed: acc RMS {replay.acc_rms:.3f} m/s^2, T_LC {replay.t_lc:.4f} s, {replay.lift_offs} lift-offs")

# %%
# The replayed run: body acceleration, tyre force, actuator force
# ----------------------------------------------------------------
fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
window = (0.4, 1.6)
keep = (replay.t >= window[0]) & (replay.t <= window[1])
axes[0].plot(replay.t[keep], replay.body_acc[keep])
axes[0].set_ylabel("body acc [m/s²]")
axes[1].plot(replay.t[keep], replay.Q[keep] / 1e3)
axes[1].set_ylabel("Q [kN]")
axes[2].plot(replay.t[keep], replay.u[keep] / 1e3)
axes[2].set(ylabel="u [kN]", xlabel="t [s]")
for ax in axes:
    ax.grid(alpha=0.3)
fig.suptitle("hybrid OCP at 20 km/h, tight limits: the replay on the hybrid simulator")
fig.tight_layout()
