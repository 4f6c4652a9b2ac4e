"""
Active suspension across the bump: passive, skyhook, LQR, preview LQR, MPC, NMPC and the OCP
=============================================================================================

Every controller of the :data:`~wheelhop.ocp.controllers.base.CONTROLLERS` registry on the
paper's bump at 15 km/h, each built from one
:class:`~wheelhop.ocp.case.ControlCase` (limits derived from the vehicle and the road: u_max = m1 g,
travel from the bump's height) and run against the hybrid simulator. The rigid road (N = 0) keeps
it short; ``wheelhop preview --speed 15`` runs the same comparison at N = 5.
"""

from wheelhop.analysis.studies.plots import preview_figure
from wheelhop.analysis.studies.preview import format_table, preview_study
from wheelhop.model import Parameters, Scenario, Structure, from_kmh
from wheelhop.ocp.case import ControlCase

case = ControlCase.build(Parameters(), Scenario(V=from_kmh(15)), Structure(N=0))
print(case.describe_limits())
rows, runs = preview_study(case, show_progress=False)  # every registered controller
print(format_table(rows, case.scenario.V, case.limits))
fig = preview_figure(runs)
