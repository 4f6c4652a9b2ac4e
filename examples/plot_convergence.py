"""
Convergence in the number of beam modes
=======================================

T_LC and the RMS values of the paper's case at 15 km/h for N = 1..8 beam modes, each against the
largest N computed. The paper takes N = 5 "after a process of considering on convergence"; the
CLI's ``wheelhop convergence`` goes to N = 20.
"""

from wheelhop.analysis.studies.convergence import convergence
from wheelhop.analysis.studies.plots import convergence_figure
from wheelhop.model import Parameters

modes = range(1, 9)
rows = convergence(Parameters(), modes=modes, show_progress=False)
for row in rows:
    print(f"N = {row['N']:2d}: acc RMS {row['acc_rms']:.5f} m/s^2, Q RMS {row['Q_rms']:.1f} N, T_LC {row['t_lc']:.4f} s")
fig = convergence_figure(rows, reference=max(modes), paper_N=5)
