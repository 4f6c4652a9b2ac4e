"""The solvers: the one symbolic problem, the solver protocol and its implementations, events,
results.

Importing the package registers the built-in solvers in
:data:`~wheelhop.model.solvers.base.SOLVERS` under their names (``Solver.name``), in this order.
"""

from wheelhop.model.solvers.alpha import GeneralisedAlpha
from wheelhop.model.solvers.base import SOLVERS
from wheelhop.model.solvers.choose import Auto, Compiled
from wheelhop.model.solvers.exponential import Exponential
from wheelhop.model.solvers.idas import CVODES, IDAS
from wheelhop.model.solvers.paper import PaperRK4
from wheelhop.model.solvers.rk4 import CompiledRK4

for _solver in (Auto, IDAS, CVODES, Exponential, Compiled, CompiledRK4, GeneralisedAlpha, PaperRK4):
    SOLVERS.add(_solver.name, _solver)
