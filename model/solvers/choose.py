"""The compiled fast path that picks its scheme from the model's spectrum.

Explicit RK4 needs h |lambda|_max <= 0.25 (:data:`~wheelhop.model.solvers.rk4.STEP_FACTOR`): cheap
while the fastest mode is slow, many steps once the beam's higher modes reach 1e4 rad/s, but it
resolves them (measured at N = 50, 128 steps per output step: within 2e-8 of IDAS). The
generalised-alpha step is implicit, stable at any step, and damps the modes far above 1 / h
(:mod:`wheelhop.model.solvers.alpha`): faster there, less accurate (T_LC +0.8 ms at N = 50).
:class:`Compiled` takes RK4 while it needs at most ``max_rk4_substeps`` steps per output step
(256: |lambda|_max up to 6.4e4 1/s at 1 ms), the implicit step beyond, and says which and why in
the result's ``stats["scheme"]``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import ClassVar

from wheelhop.model.cache import Cache
from wheelhop.model.fields import integer
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.solvers.alpha import GeneralisedAlpha
from wheelhop.model.solvers.base import HybridSolver, Stepper
from wheelhop.model.solvers.problem import DrivenProblem
from wheelhop.model.solvers.rk4 import CompiledRK4, substeps_for


@dataclass(frozen=True)
class Compiled(HybridSolver):
    """Compiled RK4 or the compiled generalised-alpha step, by the fastest eigenvalue.

    Parameters
    ----------
    max_rk4_substeps : int
        The most RK4 steps per output step before the implicit step is taken instead.
    alpha : GeneralisedAlpha
        The implicit step's settings (its ``chunk`` and event settings are this solver's).
    """

    name: ClassVar[str] = "compiled"
    compiled: ClassVar[bool] = True

    max_rk4_substeps: int = integer(256, "most RK4 steps per output step before the implicit step", minimum=1)
    alpha: GeneralisedAlpha = field(default_factory=GeneralisedAlpha)

    def choose(self, problem: DrivenProblem, params: Parameters, dt: float) -> tuple[HybridSolver, str]:
        """The scheme for this problem and output step, and the reason, one line."""
        radius = problem.problem.spectral_radius(params)
        substeps = substeps_for(problem, params, dt)
        shared = {f.name: getattr(self, f.name) for f in dataclasses.fields(HybridSolver)}
        why = f"|lambda|max = {radius:.4g} 1/s: RK4 needs {substeps} steps per output step"
        if substeps <= self.max_rk4_substeps:
            return CompiledRK4(substeps=substeps, **shared), f"compiled RK4 ({why})"
        alpha = dataclasses.replace(self.alpha, **shared)
        return alpha, (f"generalised-alpha, rho_inf = {alpha.rho_inf:g}, {alpha.substeps} steps per output step "
                       f"({why}, more than {self.max_rk4_substeps})")  # fmt: skip

    def explain(self, problem: DrivenProblem, params: Parameters, dt: float) -> str:
        return self.choose(problem, params, dt)[1]

    def stepper(self, problem: DrivenProblem, params: Parameters, dt: float, cache: Cache | None) -> Stepper:
        return self.choose(problem, params, dt)[0].stepper(problem, params, dt, cache)
