"""
Where the wheel leaves the road
===============================

For each speed, the bump height at which the wheel first leaves the road (bisection to 2 mm), and
T_LC over the (speed, height) grid, on the rigid road (N = 0) to keep the example short. The CLI's
``wheelhop liftoff-map`` runs the same study on the paper's N = 5.
"""

import numpy as np

from wheelhop.analysis.studies.config import Config
from wheelhop.analysis.studies.liftoff_map import liftoff_map
from wheelhop.analysis.studies.parallel import RunSetup
from wheelhop.analysis.studies.plots import liftoff_map_figure

setup = RunSetup(Config().with_values(N=0))
found = liftoff_map(setup, [10.0, 20.0, 30.0], "hE", list(np.round(np.arange(0.02, 0.13, 0.02), 3)), tol=2e-3, workers=1, show_progress=False)
for row in found["onset"]:
    print(row)
fig = liftoff_map_figure(found)
