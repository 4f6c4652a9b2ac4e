"""Closed-loop controllers of the active suspension, run against the hybrid simulator.

The built-in controllers register themselves in :data:`~wheelhop.ocp.controllers.base.CONTROLLERS`
when their modules are imported; importing this package imports them.
"""

from wheelhop.ocp.controllers import baselines, mpc, nmpc, replay  # noqa: F401  (they register the built-in controllers)

# isort: off
# The controllers of the vehicles with axles, registered after the quarter car's.
from wheelhop.ocp.controllers import axle_base, axle_ocp, preview_lqr, axle_nmpc  # noqa: F401
# isort: on
