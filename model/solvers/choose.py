"""Solvers that pick their scheme from the model's spectrum, and say which and why.

:class:`Auto` (the default of :func:`~wheelhop.model.solvers.simulate.simulate`) takes SUNDIALS'
Adams method (CVODES, functional iteration: no Jacobian, no linear solves) where the linear
model's eigenvalues are oscillatory, the exponential integrator (ETDRK4 on the linear model's
modes) where they turn fast within an output step (many beam modes), and IDAS's BDF where they are
stiff (a real part far beyond every frequency, as the static correction's residual state has). The beam modes are fast but
barely damped, not stiff (N = 50: |lambda| up to 2.85e4 rad/s, real parts within -149 1/s), and
on them Adams is 1.5x faster than BDF at the same tolerances (measured: N = 5, 20, 50).

:class:`Compiled` is the compiled fast path: explicit RK4 needs h |lambda|_max <= 0.25
(:data:`~wheelhop.model.solvers.rk4.STEP_FACTOR`), cheap while the fastest mode is slow and still
accurate when it is fast (N = 50, 128 steps per output step: within 2e-8 of IDAS). The
generalised-alpha step (:mod:`wheelhop.model.solvers.alpha`) is implicit, stable at any step, and
damps the modes far above 1 / h: faster there, less accurate (T_LC +0.8 ms at N = 50). RK4 is taken
while it needs at most ``max_rk4_substeps`` steps per output step (256: |lambda|_max up to 6.4e4
1/s at 1 ms), the implicit step beyond.

Both hold no integrator of their own: they create the solver they delegate to from their
settings, run it, and report it as the result's ``method`` and the choice, with its reason, in
``stats["scheme"]``. :func:`select` is the one selection policy, for the quarter car and for a
bridge crossing (:func:`~wheelhop.model.solvers.crossing.simulate_crossing` runs ``Auto``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, ClassVar

from wheelhop.model.arguments import checked
from wheelhop.model.fields import integer
from wheelhop.model.solvers.alpha import GeneralisedAlpha
from wheelhop.model.solvers.base import Capability, LoopSettings, Run, SchemeFacts, Solver, check_supported, shared_settings
from wheelhop.model.solvers.exponential import Exponential
from wheelhop.model.solvers.hybrid import HybridSolver
from wheelhop.model.solvers.idas import CVODES, IDAS, SundialsSettings
from wheelhop.model.solvers.rk4 import CompiledRK4, substeps_for
from wheelhop.model.solvers.threads import blas_threads_for_small_matrices

#: Auto takes the exponential integrator where the fastest mode turns more than this many radians
#: in an output step (measured: N = 10, 1.1 rad per 1 ms, Adams 0.19 s against 0.25 s; N = 20,
#: 4.4 rad, 0.97 s against 0.58 s; N = 50, 28 rad, 18 s against 2.7 s).
EXPONENTIAL_ABOVE = 2.0
#: ... and only at output steps up to this [s]: it finds switches on its own grid (half an output
#: step), and a flight shorter than that can pass between two of its points (measured at 5 ms: two
#: of eight switches missed at 40 km/h), where CVODES's event detection sees every internal step.
EXPONENTIAL_DT = 1e-3


@checked()
def select(facts: SchemeFacts, dt: float, settings: SundialsSettings) -> tuple[HybridSolver, str]:
    """The selection policy: the solver for a problem with these facts at output step ``dt`` [s],
    built from ``settings``, and the reason (for ``stats["scheme"]``).

    - IDAS's BDF where the model is stiff: its fastest real part decays within one output step
      and faster than every oscillation (Adams would be held to steps far below what accuracy
      needs; measured: the static correction at N = 20, 74 s against 5 s);
    - the exponential integrator where the fastest mode turns more than
      :data:`EXPONENTIAL_ABOVE` radians per output step, at output steps up to
      :data:`EXPONENTIAL_DT`, and where its split serves the problem (``facts.split`` is None:
      not with the static correction, not with a moving mass on a crossing);
    - CVODES's Adams method with functional iteration otherwise (oscillatory, not stiff).
    """
    shared = shared_settings(settings, SundialsSettings)
    if facts.decay * dt > 1.0 and facts.decay > facts.frequency:
        return IDAS(**shared), f"IDAS, BDF (stiff: {facts.described})"
    fast = facts.frequency * dt > EXPONENTIAL_ABOVE
    if fast and dt <= EXPONENTIAL_DT and facts.split is None:
        exponential = Exponential(**shared_settings(settings, LoopSettings))
        return exponential, f"exponential, ETDRK4, {exponential.substeps} steps per output step (fast modes: {facts.described})"
    adams = CVODES(**shared, multistep="adams", iteration="functional")
    if fast and facts.split is not None:
        return adams, f"CVODES, Adams ({facts.split}; functional iteration)"
    if fast:
        return (
            adams,
            f"CVODES, Adams (output step {dt:g} s above {EXPONENTIAL_DT:g} s, too coarse for the exponential's switch search; functional iteration)",
        )
    return adams, f"CVODES, Adams with functional iteration (oscillatory: {facts.described})"


class _Delegating:
    """Delegation to the solver :meth:`choose` creates (no integrator of its own)."""

    #: Needs left to the chosen solver to refuse (its refusal names it, and why).
    left_to_chosen: ClassVar[frozenset[Capability]] = frozenset({Capability.STATIC_CORRECTION})

    def choose(self, problem: Any, params: Any, dt: float) -> tuple[Solver, str]:
        raise NotImplementedError

    def solve(self, run: Run) -> Any:
        """Choose, then run the chosen solver (which checks the run's needs against its own
        capabilities, so that a refusal names it)."""
        check_supported(self, run, leave=self.left_to_chosen)  # type: ignore[arg-type]
        with blas_threads_for_small_matrices():  # the eigenvalues of the choice
            chosen, why = self.choose(run.problem, run.params, run.dt)
        result = chosen.solve(run)
        result.stats["scheme"] = why
        return result

    def integrate(self, run: Run) -> Any:
        return self.solve(run)


@dataclass(frozen=True)
class Auto(_Delegating, SundialsSettings):
    """CVODES-Adams for an oscillatory model, the exponential integrator where its modes are fast,
    IDAS-BDF for a stiff one: :func:`select` on the problem's facts (the quarter car's: the linear
    model's eigenvalues at the static state, in contact; a crossing's: its modes count as fast,
    and with no span modes, N = 0, the vehicles alone as oscillatory).

    Its settings (:class:`~wheelhop.model.solvers.idas.SundialsSettings`) are passed to IDAS and
    CVODES, the driver loop's to the exponential integrator, whose accuracy is fixed by its two
    steps per output step, not by rtol.
    """

    name: ClassVar[str] = "auto"
    capabilities: ClassVar[frozenset[Capability]] = frozenset(
        {Capability.EVENTS, Capability.STATIC_CORRECTION, Capability.ACTUATOR, Capability.CROSSINGS}
    )

    @checked()
    def choose(self, problem: Any, params: Any, dt: float) -> tuple[HybridSolver, str]:
        return select(problem.scheme_facts(params, dt), dt, self)


@dataclass(frozen=True)
class Compiled(_Delegating, LoopSettings):
    """Compiled RK4 or the compiled generalised-alpha step, by the fastest eigenvalue.

    Parameters
    ----------
    max_rk4_substeps : int
        The most RK4 steps per output step before the implicit step is taken instead.
    alpha : GeneralisedAlpha
        The implicit step's settings (its ``chunk`` and event settings are this solver's).
    """

    name: ClassVar[str] = "compiled"
    capabilities: ClassVar[frozenset[Capability]] = frozenset({Capability.EVENTS, Capability.ACTUATOR, Capability.COMPILED})

    max_rk4_substeps: int = integer(256, "most RK4 steps per output step before the implicit step", minimum=1)
    alpha: GeneralisedAlpha = field(default_factory=GeneralisedAlpha)

    @checked()
    def choose(self, problem: Any, params: Any, dt: float) -> tuple[HybridSolver, str]:
        radius = problem.problem.spectral_radius(params)
        substeps = substeps_for(problem, params, dt, radius)
        shared = shared_settings(self, LoopSettings)
        why = f"|lambda|max = {radius:.4g} 1/s: RK4 needs {substeps} steps per output step"
        if substeps <= self.max_rk4_substeps:
            return CompiledRK4(substeps=substeps, **shared), f"compiled RK4 ({why})"
        alpha = dataclasses.replace(self.alpha, **shared)
        return alpha, (f"generalised-alpha, rho_inf = {alpha.rho_inf:g}, {alpha.substeps} steps per output step "
                       f"({why}, more than {self.max_rk4_substeps})")  # fmt: skip
