"""The compiled fast path of the hybrid simulator: fixed-step RK4 for the chunks and the root
finding, the guard and the output signals, generated as C, compiled and cached on disk
(:mod:`wheelhop.model.compiled`). The simulator's loop (:mod:`wheelhop.model.hybrid`) drives it
through the same calls as its IDAS integrators.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import casadi as ca
import numpy as np

from wheelhop.model.buffered import Blocks as _Blocks
from wheelhop.model.buffered import Buffered as _Buffered
from wheelhop.model.compiled import compile_functions
from wheelhop.model.linearise import linearise, mechanical_part
from wheelhop.model.parameters import Parameters
from wheelhop.model.problem import Problem


class CompiledSteppers:

    """The same calls as the IDAS integrator set (``grid(n)``, ``step``, ``guard``, ``signals``),
    made of fixed-step RK4 generated as C and compiled once per model."""

    supports_events = False

    def __init__(self, problem: Problem, dt: float, substeps: int, chunk: int) -> None:
        self.problem = problem
        self.model = problem.model
        self.dt = dt
        self.substeps = substeps
        nx = problem.x.numel()
        self.nx = nx
        P, xdot, guard, quad = problem.interval_dynamics()
        x, t = problem.x, problem.t
        t0 = P[P.numel() - 2]
        nq = quad.numel()
        f = ca.Function("rate", [x, t, P], [xdot, quad])

        def rk4(xk: ca.SX, tk: ca.SX, h: ca.SX, count: int) -> tuple[ca.SX, ca.SX]:
            dq = ca.SX.zeros(nq)
            step = h / count
            for i in range(count):
                ti = tk + i * step
                k1, j1 = f(xk, ti, P)
                k2, j2 = f(xk + step / 2 * k1, ti + step / 2, P)
                k3, j3 = f(xk + step / 2 * k2, ti + step / 2, P)
                k4, j4 = f(xk + step * k3, ti + step, P)
                xk = xk + step / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
                dq = dq + step / 6 * (j1 + 2 * j2 + 2 * j3 + j4)
            return xk, dq

        # One output step, as an accumulator over (x, q, t).
        xq = ca.SX.sym("xq", nx + nq + 1)
        x_next, dq = rk4(xq[:nx], xq[nx + nq], ca.SX(dt), substeps)
        advance = ca.Function("advance", [xq, P], [ca.vertcat(x_next, xq[nx : nx + nq] + dq, xq[nx + nq] + dt)])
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
        x_h, dq_h = rk4(xs, t0, h, substeps)
        functions.append(ca.Function("step_h", [xs, ca.vertcat(P, h)], [x_h, dq_h], ["x0", "p"], ["xf", "qf"]))
        guard_one = ca.Function("guard_one", [t, x, P], [guard])
        functions.append(guard_one)
        functions.append(guard_one.map("guard_block", "serial", chunk, [2], []))
        signals = problem.signal_function
        signals_sx = ca.Function("signals_one", signals.sx_in(), signals.call(signals.sx_in()), signals.name_in(), signals.name_out())
        functions.append(signals_sx.map("signals_block", "serial", SIGNAL_BLOCK, [4], []))
        label = f"wheelhop_N{self.model.N}_{substeps}"
        compiled = compile_functions(functions, label)
        # Calls go through CasADi's buffer interface: numpy arrays in and out, no DM conversion
        # (converting a 14 x 100 DM to numpy costs as much as integrating it).
        self._grids = {n: _Buffered(compiled[f"grid_{n}"]) for n in self.sizes}
        self.step = _Buffered(compiled["step_h"])
        self.guard = _Blocks(_Buffered(compiled["guard_block"]), _Buffered(compiled["guard_one"]), chunk, shared=(2,))
        self.signals = _Blocks(_Buffered(compiled["signals_block"]), None, SIGNAL_BLOCK, shared=(4,))
        self.chunk = chunk

    def grid(self, n: int) -> Any:
        """A callable for n output steps: one compiled chunk, or a few in sequence."""
        if n in self._grids:
            return self._grids[n]
        parts = [k for k in self.sizes if k < self.chunk and n & k]
        return _Sequence([self._grids[k] for k in parts], self.dt, n)



#: Points per call of the mapped output signals.
SIGNAL_BLOCK = 1024


class _Sequence:
    """Compiled chunks called one after the other, like one integrator (x0, p) -> {xf, qf}."""

    def __init__(self, parts: list[ca.Function], dt: float, n: int) -> None:
        self.parts, self.dt, self.n = parts, dt, n

    def name(self) -> str:
        return f"grid_{self.n}_composite"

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


@functools.lru_cache(maxsize=256)
def rk4_substeps(params: Parameters, dt: float) -> int:
    """RK4 steps per output step keeping h |lambda|_max <= 0.25 (a power of two).

    The fastest eigenvalue does not depend on the speed or the road, so it is cached per
    parameter set without them.
    """
    return _substeps_for(params.with_values(V=Parameters().run.V, hE=Parameters().bump.hE), dt)


@functools.lru_cache(maxsize=256)
def _substeps_for(params: Parameters, dt: float) -> int:
    fastest = float(np.max(np.abs(np.linalg.eigvals(mechanical_part(linearise(params))))))
    need = max(1, math.ceil(dt * fastest / 0.25))
    return 1 << (need - 1).bit_length()


