"""The generalised-alpha method (Chung & Hulbert 1993) as a compiled implicit step.

For the second-order system q'' = g(q, q', t) (the model's accelerations, Eq. 29 solved for them)
each step of length h solves for the new acceleration a1

    (1 - alpha_m) a1 + alpha_m a0 = g(q_f, v_f, t + (1 - alpha_f) h),
    q1 = q0 + h v0 + h^2 ((1/2 - beta) a0 + beta a1),   v1 = v0 + h ((1 - gamma) a0 + gamma a1),
    q_f = (1 - alpha_f) q1 + alpha_f q0,  v_f likewise,

by Newton's method with the Jacobian of g taken once per step at the predictor (CasADi generates
both, and the linear solves, as C). The user's knob is the spectral radius at infinite frequency
rho_inf in [0, 1]: alpha_m = (2 rho_inf - 1) / (rho_inf + 1), alpha_f = rho_inf / (rho_inf + 1),
gamma = 1/2 - alpha_m + alpha_f, beta = (1 - alpha_m + alpha_f)^2 / 4. It is second-order
accurate and unconditionally stable for linear systems; modes with h omega >> 1 are damped to
rho_inf per step (rho_inf = 1: none, the trapezoidal rule). The acceleration is carried from step to
step within a call and made consistent, a0 = g(q0, v0, t0), at each call's start.

Switches, stops and outputs go through the same driver loop as the other solvers
(:mod:`wheelhop.model.solvers.loop`), with the compiled pieces of
:mod:`wheelhop.model.solvers.compiled`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca

from wheelhop.model.arguments import checked
from wheelhop.model.fields import integer, quantity
from wheelhop.model.native import interruptible
from wheelhop.model.solvers.base import Capability, Run, Stepper
from wheelhop.model.solvers.compiled import CompiledStepper
from wheelhop.model.solvers.hybrid import HybridSolver
from wheelhop.model.solvers.problem import DrivenProblem


@checked()
def alpha_coefficients(rho_inf: float) -> tuple[float, float, float, float]:
    """(alpha_m, alpha_f, gamma, beta) of Chung & Hulbert (1993) for a spectral radius rho_inf."""
    alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    alpha_f = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - alpha_m + alpha_f
    beta = 0.25 * (1.0 - alpha_m + alpha_f) ** 2
    return alpha_m, alpha_f, gamma, beta


@dataclass(frozen=True)
class GeneralisedAlpha(HybridSolver):
    """The generalised-alpha implicit step, generated as C (see the module docstring).

    Parameters
    ----------
    rho_inf : float
        Spectral radius at infinite frequency, 0..1: how much the modes far above 1 / h are damped
        per step (0: at once; 1: not at all).
    substeps : int
        Steps per output step.
    iterations : int
        Newton iterations per step (the Jacobian is taken once per step).
    compile : bool
        Compile the generated C (cached on disk), or run it in CasADi's virtual machine.
    """

    name: ClassVar[str] = "generalised-alpha"
    capabilities: ClassVar[frozenset[Capability]] = frozenset({Capability.EVENTS, Capability.ACTUATOR, Capability.COMPILED})
    lacks = {Capability.STATIC_CORRECTION: "a first-order state"}

    rho_inf: float = quantity(0.9, "-", "spectral radius at infinite frequency", rule=">= 0", upper=1.0)
    substeps: int = integer(4, "steps per output step", minimum=1)
    iterations: int = integer(3, "Newton iterations per step", minimum=1, maximum=20)
    compile: bool = True

    @checked()
    def stepper(self, run: Run) -> Stepper:
        dt = run.dt
        key = ("alpha", *run.problem.key, dt, self)
        return run.cache.get(key, lambda: AlphaStepper(run.problem, dt, self))


class AlphaStepper(CompiledStepper):
    """The stepper calls of the generalised-alpha step, compiled."""

    def __init__(self, problem: DrivenProblem, dt: float, solver: GeneralisedAlpha) -> None:
        super().__init__(problem, dt)
        n, nx = problem.model.n, self.nx
        P, xdot, _, quad = self.interval
        x, t = problem.x, problem.t
        nq, nP = quad.numel(), P.numel()
        accel = ca.Function("accel", [x, t, P], [xdot[n:], quad])
        jac = interruptible(lambda: ca.Function("accel_jac", [x, t, P], [ca.jacobian(xdot[n:], x)]))
        am, af, gamma, beta = alpha_coefficients(solver.rho_inf)
        eye = ca.DM.eye(n)

        # One step on the accumulator [x; a; integrals; t], of length h (the last entry of Ph).
        acc = ca.MX.sym("acc", nx + n + nq + 1)
        Ph = ca.MX.sym("ph", nP + 1)
        Pm, h = Ph[:nP], Ph[nP]
        xk, ak, tk = acc[:nx], acc[nx : nx + n], acc[nx + n + nq]
        q, v = xk[:n], xk[n:]

        def ends(a1: ca.MX) -> tuple[ca.MX, ca.MX]:
            return q + h * v + h * h * ((0.5 - beta) * ak + beta * a1), v + h * ((1.0 - gamma) * ak + gamma * a1)

        def blend(a1: ca.MX) -> ca.MX:
            q1, v1 = ends(a1)
            return ca.vertcat((1.0 - af) * q1 + af * q, (1.0 - af) * v1 + af * v)

        tf = tk + (1.0 - af) * h
        G = jac(blend(ak), tf, Pm)
        J = (1.0 - am) * eye - (1.0 - af) * (beta * h * h * G[:, :n] + gamma * h * G[:, n:])
        a1 = ak
        for _ in range(solver.iterations):
            g, _ = accel(blend(a1), tf, Pm)
            a1 = a1 - ca.solve(J, (1.0 - am) * a1 + am * ak - g, "qr")
        x1 = ca.vertcat(*ends(a1))
        (_, j0), (_, j1) = accel(xk, tk, Pm), accel(x1, tk + h, Pm)  # the integrals by the trapezoidal rule
        one = ca.Function("alpha_step", [acc, Ph], [ca.vertcat(x1, a1, acc[nx + n : nx + n + nq] + 0.5 * h * (j0 + j1), tk + h)])
        substeps = one.mapaccum("alpha_steps", solver.substeps)  # a Function call, not an unrolled expression

        def start_of(x0: ca.MX, Pm: ca.MX) -> ca.MX:
            """The accumulator at a call's start: the acceleration made consistent there."""
            a0, _ = accel(x0, Pm[nP - 2], Pm)
            return ca.vertcat(x0, a0, ca.MX.zeros(nq), Pm[nP - 2])

        # One output step, and a step of any length H (substeps of H / substeps each).
        P_out = ca.MX.sym("p", nP)
        xq = ca.MX.sym("xq", nx + n + nq + 1)
        advance = ca.Function("advance", [xq, P_out], [substeps(xq, ca.vertcat(P_out, dt / solver.substeps))[:, -1]])
        x0 = ca.MX.sym("x0", nx)
        PH = ca.MX.sym("pH", nP + 1)
        end = substeps(start_of(x0, PH[:nP]), ca.vertcat(PH[:nP], PH[nP] / solver.substeps))[:, -1]
        step_h = ca.Function("step_h", [x0, PH], [end[:nx], end[nx + n : nx + n + nq]], ["x0", "p"], ["xf", "qf"])
        start = start_of(x0, P_out)
        label = f"wheelhop_alpha_N{problem.model.N}_{solver.substeps}_{solver.iterations}_{math.floor(1e6 * solver.rho_inf)}"
        self.build(advance, step_h, start, x0, P_out, n, solver.chunk, label, compile=solver.compile)
