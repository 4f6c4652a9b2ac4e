"""The classical fourth-order Runge-Kutta step, written once, and the compiled RK4 solver.

:func:`rk4` is the symbolic scheme that the compiled solver, the paper's procedure
(:mod:`wheelhop.model.solvers.paper`) and the OCP's multiple shooting
(:mod:`wheelhop.ocp.optimal.discretisation`) all use.

:class:`CompiledRK4` is the fast path of the hybrid simulator: fixed-step RK4 for the chunks and
the root finding, the guard and the output signals, generated as C, compiled with the system's C
compiler and cached on disk (:mod:`wheelhop.model.solvers.compiler`). The common driver loop
(:mod:`wheelhop.model.solvers.loop`) locates switches with it exactly as with IDAS.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.solvers.base import Capability, Run, Stepper
from wheelhop.model.solvers.compiled import CompiledStepper
from wheelhop.model.solvers.hybrid import HybridSolver
from wheelhop.model.solvers.problem import DrivenProblem

Rate = Callable[[ca.SX, ca.SX], tuple[ca.SX, ca.SX]]

#: Largest h |lambda|_max of the compiled RK4 steps (RK4 is stable to 2.78 on the real axis and
#: 2.83 on the imaginary one; 0.25 keeps the error of the fastest mode small).
STEP_FACTOR = 0.25
#: RK4 steps written out as one expression before they are repeated by ``mapaccum``: at most
#: UNROLLED, and at most UNROLLED_INSTRUCTIONS instructions of the right-hand side.
UNROLLED = 8
UNROLLED_INSTRUCTIONS = 20_000


def rk4(rate: Rate, x: ca.SX, t: ca.SX, h: ca.SX, count: int = 1, inset: float = 0.0) -> tuple[list[ca.SX], ca.SX]:
    """``count`` classical RK4 steps of length h / count from (t, x).

    Parameters
    ----------
    rate : callable
        ``(xdot, integrand) = rate(x, t)``; the integrand may be empty (``casadi.SX(0, 1)``).
    x, t, h : casadi.SX
        Start state, start time [s], total length [s].
    count : int
        Number of steps.
    inset : float
        The first stage of the first step and the last stage of the last step are evaluated this
        far [s] inside [t, t + h], so that a kink of an input at the ends never contributes its
        far side.

    Returns
    -------
    states : list of casadi.SX
        The state after each step (the last is the state at t + h).
    integral : casadi.SX
        The integral of the integrand over [t, t + h].
    """
    step = h / count
    xk = x
    integral = None
    states = []
    for i in range(count):
        tk = t + i * step
        k1, j1 = rate(xk, tk + (inset if i == 0 else 0.0))
        k2, j2 = rate(xk + step / 2 * k1, tk + step / 2)
        k3, j3 = rate(xk + step / 2 * k2, tk + step / 2)
        k4, j4 = rate(xk + step * k3, tk + step - (inset if i == count - 1 else 0.0))
        xk = xk + step / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        increment = step / 6 * (j1 + 2 * j2 + 2 * j3 + j4)
        integral = increment if integral is None else integral + increment
        states.append(xk)
    return states, integral


@checked()
def substeps_for(problem: DrivenProblem, params: Parameters, dt: float, radius: float | None = None) -> int:
    """RK4 steps per output step keeping h |lambda|_max <= :data:`STEP_FACTOR` (a power of two),
    from the fastest eigenvalue of the linear model at the static state (``radius``, if the caller
    has it already) [1/s]."""
    radius = problem.problem.spectral_radius(params) if radius is None else radius
    need = max(1, math.ceil(dt * radius / STEP_FACTOR))
    return 1 << (need - 1).bit_length()


@dataclass(frozen=True)
class CompiledRK4(HybridSolver):
    """Fixed-step RK4 generated as C, compiled once per model and cached on disk.

    Parameters
    ----------
    substeps : int, optional
        RK4 steps per output step; default the smallest power of two that keeps
        h |lambda|_max <= 0.25 (2 for the paper's case). For stiff models (many beam modes) the
        steps become many and an implicit solver is the better choice.
    """

    name: ClassVar[str] = "compiled-rk4"
    capabilities: ClassVar[frozenset[Capability]] = frozenset({Capability.EVENTS, Capability.ACTUATOR, Capability.COMPILED})
    lacks = {Capability.STATIC_CORRECTION: "the residual state is too stiff for explicit steps"}

    substeps: int | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.substeps is not None and (isinstance(self.substeps, bool) or not isinstance(self.substeps, int) or self.substeps < 1):
            raise ParameterError("substeps", self.substeps, "must be an integer >= 1")

    @checked()
    def stepper(self, run: Run) -> Stepper:
        dt = run.dt
        substeps = self.substeps or substeps_for(run.problem, run.params, dt)
        key = ("rk4", *run.problem.key, dt, substeps, self.chunk)
        return run.cache.get(key, lambda: CompiledRK4Stepper(run.problem, dt, substeps, self.chunk))


class CompiledRK4Stepper(CompiledStepper):
    """The stepper calls (``grid(n)``, ``step``, ``guard``, ``signals``) as compiled RK4."""

    def __init__(self, problem: DrivenProblem, dt: float, substeps: int, chunk: int) -> None:
        super().__init__(problem, dt)
        self.substeps = substeps
        nx = self.nx
        P, xdot, _, quad = self.interval
        x, t = problem.x, problem.t
        nq = quad.numel()
        f = ca.Function("rate", [x, t, P], [xdot, quad])
        # Up to UNROLLED steps written out as one expression, repeated by mapaccum beyond: the
        # generated code does not grow with the step count (128 steps at N = 50 had made 87 MB of C).
        most = max(1, min(UNROLLED, UNROLLED_INSTRUCTIONS // (4 * f.n_instructions())))  # gcc's time and memory grow fast
        inner = next(d for d in range(min(substeps, most), 0, -1) if substeps % d == 0)
        xq = ca.SX.sym("xq", nx + nq + 1)
        Ph = ca.SX.sym("ph", P.numel() + 1)
        h = Ph[P.numel()]  # one step's length
        rate_h = lambda xk, tk: f(xk, tk, Ph[: P.numel()])  # noqa: E731
        states, dq = rk4(rate_h, xq[:nx], xq[nx + nq], inner * h, inner)
        block = ca.Function("rk4_block", [xq, Ph], [ca.vertcat(states[-1], xq[nx : nx + nq] + dq, xq[nx + nq] + inner * h)])
        blocks = block.mapaccum("rk4_blocks", substeps // inner) if substeps > inner else block
        x0 = ca.MX.sym("x0", nx)
        Pm = ca.MX.sym("p", P.numel())
        start = ca.vertcat(x0, ca.MX.zeros(nq), Pm[P.numel() - 2])
        # One output step on the accumulator [x; integrals; t], and a step of any length H (root
        # finding, steps to stops) as the same steps of H / substeps.
        xm = ca.MX.sym("xq", nx + nq + 1)
        advance = ca.Function("advance", [xm, Pm], [blocks(xm, ca.vertcat(Pm, dt / substeps))[:, -1]])
        PH = ca.MX.sym("pH", P.numel() + 1)
        end = blocks(ca.vertcat(x0, ca.MX.zeros(nq), PH[P.numel() - 2]), ca.vertcat(PH[: P.numel()], PH[P.numel()] / substeps))[:, -1]
        step_h = ca.Function("step_h", [x0, PH], [end[:nx], end[nx : nx + nq]], ["x0", "p"], ["xf", "qf"])
        self.build(advance, step_h, start, x0, Pm, 0, chunk, f"wheelhop_N{problem.model.N}_{substeps}")
