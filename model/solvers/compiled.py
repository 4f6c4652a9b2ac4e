"""What the compiled fixed-step solvers share: chunks of output steps as CasADi accumulators, a
step of any length, the guard and the output signals, generated as C and compiled together.

A scheme (:class:`~wheelhop.model.solvers.rk4.CompiledRK4`'s RK4,
:class:`~wheelhop.model.solvers.alpha.GeneralisedAlpha`'s implicit step) gives two Functions:

``advance(xq, P) -> xq``
    One output step on the accumulator ``xq = [x; carried; integrals; t]`` (``carried``: what
    the scheme keeps from step to step besides the state, e.g. the acceleration).
``step_h(x0, [P; h]) -> (xf, qf)``
    A step of any length h from the call's start time t0 (root finding, steps to stops).

and ``start(x0, P)``, the accumulator at a call's start. Chunks are ``mapaccum`` of ``advance``,
so the generated code holds one copy of the step, whatever the chunk's length.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from wheelhop.model.solvers.base import Stepper
from wheelhop.model.solvers.buffered import Blocks, Buffered, signal_blocks
from wheelhop.model.solvers.compiler import compile_functions
from wheelhop.model.solvers.problem import DrivenProblem


class CompiledStepper(Stepper):
    """The stepper calls (``grid(n)``, ``step``, ``guard``, ``signals``) of a compiled scheme.

    Subclasses build the scheme's Functions and call :meth:`build`.
    """

    def build(self, advance: ca.Function, step_h: ca.Function, start: ca.MX, x0: ca.MX, Pm: ca.MX, carried: int, chunk: int,
              label: str, compile: bool = True) -> None:  # fmt: skip
        """Generate, compile (or, with ``compile=False``, keep as CasADi's virtual machine) and
        wrap the Functions; ``start`` is the accumulator at a call's start in the symbols
        ``x0`` and ``Pm``; ``carried`` its entries between the state and the integrals."""
        problem: DrivenProblem = self.problem
        nx = self.nx
        _, _, guard, quad = self.interval
        nq = quad.numel()
        functions = []
        # Chunks of the full size and of every power of two below it: any shorter stretch is
        # then a few calls (its binary digits).
        self.sizes = sorted({chunk} | {1 << k for k in range(chunk.bit_length()) if 1 << k < chunk}, reverse=True)
        first = nx + carried
        for n in self.sizes:
            out = advance.mapaccum(f"acc{n}", n)(start, Pm)
            functions.append(ca.Function(f"grid_{n}", [x0, Pm], [out[:nx, :], out[first : first + nq, :]], ["x0", "p"], ["xf", "qf"]))
        functions.append(step_h)
        guard_one = ca.Function("guard_one", [problem.t, problem.x, self.interval[0]], [guard])
        functions.append(guard_one)
        functions.append(guard_one.map("guard_block", "serial", chunk, [2], []))
        signals = problem.signal_function
        functions.append(ca.Function("signals_one", signals.sx_in(), signals.call(signals.sx_in()), signals.name_in(), signals.name_out()))
        built = compile_functions(functions, label) if compile else {fn.name(): fn for fn in functions}
        # Calls go through CasADi's buffer interface: numpy arrays in and out, no DM conversion
        # (converting a 14 x 100 DM to numpy costs as much as integrating it).
        self._grids = {n: Buffered(built[f"grid_{n}"]) for n in self.sizes}
        self._step = Buffered(built["step_h"])
        self._guard = Blocks(Buffered(built["guard_block"]), Buffered(built["guard_one"]), chunk, shared=(2,))
        self._signals = signal_blocks(built["signals_one"])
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
