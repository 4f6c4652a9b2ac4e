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
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from wheelhop.model.cache import Cache, default_cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.solvers.base import HybridSolver, Stepper
from wheelhop.model.solvers.buffered import Blocks, Buffered, signal_blocks
from wheelhop.model.solvers.compiler import compile_functions
from wheelhop.model.solvers.problem import DrivenProblem

Rate = Callable[[ca.SX, ca.SX], tuple[ca.SX, ca.SX]]

#: Largest h |lambda|_max of the compiled RK4 steps (RK4 is stable to 2.78 on the real axis and
#: 2.83 on the imaginary one; 0.25 keeps the error of the fastest mode small).
STEP_FACTOR = 0.25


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


def substeps_for(problem: DrivenProblem, params: Parameters, dt: float) -> int:
    """RK4 steps per output step keeping h |lambda|_max <= :data:`STEP_FACTOR` (a power of two),
    from the fastest eigenvalue of the linear model at the static state."""
    need = max(1, math.ceil(dt * problem.problem.spectral_radius(params) / STEP_FACTOR))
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
    compiled: ClassVar[bool] = True

    substeps: int | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.substeps is not None and (isinstance(self.substeps, bool) or not isinstance(self.substeps, int) or self.substeps < 1):
            raise ParameterError("substeps", self.substeps, "must be an integer >= 1")

    def stepper(self, problem: DrivenProblem, params: Parameters, dt: float, cache: Cache | None) -> Stepper:
        problem.problem.structure.refuse_static_correction("CompiledRK4 (the residual state is too stiff for explicit steps)")
        substeps = self.substeps or substeps_for(problem, params, dt)
        key = ("rk4", problem.problem.structure, problem.contact_law, problem.road_key, problem.n_theta, dt, substeps, self.chunk)
        return (cache or default_cache).get(key, lambda: CompiledRK4Stepper(problem, dt, substeps, self.chunk))


class CompiledRK4Stepper(Stepper):
    """The stepper calls (``grid(n)``, ``step``, ``guard``, ``signals``) as compiled RK4."""

    def __init__(self, problem: DrivenProblem, dt: float, substeps: int, chunk: int) -> None:
        super().__init__(problem, dt)
        self.substeps = substeps
        nx = self.nx
        P, xdot, guard, quad = self.interval
        x, t, t0 = problem.x, problem.t, self.t0
        nq = quad.numel()
        f = ca.Function("rate", [x, t, P], [xdot, quad])
        rate = lambda xk, tk: f(xk, tk, P)  # noqa: E731

        # One output step, as an accumulator over (x, q, t).
        xq = ca.SX.sym("xq", nx + nq + 1)
        states, dq = rk4(rate, xq[:nx], xq[nx + nq], ca.SX(dt), substeps)
        advance = ca.Function("advance", [xq, P], [ca.vertcat(states[-1], xq[nx : nx + nq] + dq, xq[nx + nq] + dt)])
        x0 = ca.MX.sym("x0", nx)
        Pm = ca.MX.sym("p", P.numel())
        start = ca.vertcat(x0, ca.MX.zeros(nq), Pm[P.numel() - 2])
        functions = []
        # Chunks of the full size and of every power of two below it: any shorter stretch is
        # then a few calls (its binary digits).
        self.sizes = sorted({chunk} | {1 << k for k in range(chunk.bit_length()) if 1 << k < chunk}, reverse=True)
        for n in self.sizes:
            out = advance.mapaccum(f"acc{n}", n)(start, Pm)
            functions.append(ca.Function(f"grid_{n}", [x0, Pm], [out[:nx, :], out[nx : nx + nq, :]], ["x0", "p"], ["xf", "qf"]))
        # A single step of variable length h (root finding, steps to stops).
        h = ca.SX.sym("h")
        xs = ca.SX.sym("xs", nx)
        states_h, dq_h = rk4(rate, xs, t0, h, substeps)
        functions.append(ca.Function("step_h", [xs, ca.vertcat(P, h)], [states_h[-1], dq_h], ["x0", "p"], ["xf", "qf"]))
        guard_one = ca.Function("guard_one", [t, x, P], [guard])
        functions.append(guard_one)
        functions.append(guard_one.map("guard_block", "serial", chunk, [2], []))
        signals = problem.signal_function
        signals_sx = ca.Function("signals_one", signals.sx_in(), signals.call(signals.sx_in()), signals.name_in(), signals.name_out())
        functions.append(signals_sx)
        compiled = compile_functions(functions, f"wheelhop_N{problem.model.N}_{substeps}")
        # Calls go through CasADi's buffer interface: numpy arrays in and out, no DM conversion
        # (converting a 14 x 100 DM to numpy costs as much as integrating it).
        self._grids = {n: Buffered(compiled[f"grid_{n}"]) for n in self.sizes}
        self._step = Buffered(compiled["step_h"])
        self._guard = Blocks(Buffered(compiled["guard_block"]), Buffered(compiled["guard_one"]), chunk, shared=(2,))
        self._signals = signal_blocks(compiled["signals_one"])
        self.chunk = chunk

    def grid(self, n: int) -> Any:
        """A callable for n output steps: one compiled chunk, or a few in sequence."""
        if n in self._grids:
            return self._grids[n]
        parts = [k for k in self.sizes if k < self.chunk and n & k]
        return _Sequence([self._grids[k] for k in parts], self.dt, n)


class _Sequence:
    """Compiled chunks called one after the other, like one integrator (x0, p) -> {xf, qf}."""

    def __init__(self, parts: list[Buffered], dt: float, n: int) -> None:
        self.parts, self.dt, self.n = parts, dt, n

    def __call__(self, x0: np.ndarray, p: np.ndarray) -> dict[str, np.ndarray]:
        xs, qs = [], []
        x, q = np.asarray(x0, dtype=float), 0.0
        P = np.array(p, dtype=float)
        for part in self.parts:
            r = part(x, P)
            X, Q = r[0], q + r[1]
            xs.append(X)
            qs.append(Q)
            x, q = X[:, -1], Q[:, -1:]
            P[-2] += self.dt * X.shape[1]  # the next part starts where this one ended
        return {"xf": np.column_stack(xs), "qf": np.column_stack(qs)}
