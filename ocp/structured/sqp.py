"""Gauss-Newton SQP on the structured QP: the stage Functions mapped over the horizon, HPIPM.

:class:`StructuredProblem` is an :class:`~wheelhop.ocp.optimal.optimal_control.OptimalControl`
problem under a discretisation with its stage Functions (compiled where a C compiler exists,
cached on disk, see :func:`build_stage_functions`) and its structured QP, built once for a
horizon; :meth:`StructuredProblem.linearise` and :meth:`StructuredProblem.qp_step` are the two
halves of an SQP iteration (the real-time iteration's preparation and feedback), and
:meth:`StructuredProblem.solve` iterates them with full steps to convergence. The Hessian is the
Gauss-Newton one (plus the terminal term's exact Hessian), so no second derivative of the dynamics
is formed; the step is taken in full. Every solution handed on is checked by
:meth:`~wheelhop.ocp.optimal.optimal_control.OptimalControl.violations` (the dynamics re-integrated),
never assumed feasible.
"""

from __future__ import annotations

import time
import warnings
from typing import Any

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.errors import CompilerError, InfeasibleError, WheelhopWarning
from wheelhop.model.solvers.compiler import compile_functions
from wheelhop.ocp.optimal.discretisation import Discretisation, MultipleShooting
from wheelhop.ocp.optimal.optimal_control import OCPSolution, OptimalControl, initial_point
from wheelhop.ocp.structured.qp import CONVERGED, StructuredQP
from wheelhop.ocp.structured.stages import StageFunctions, stage_functions

#: gcc's optimisation level for the stage Functions: measured on the NMPC's and the OCP's (N = 5,
#: about 1 MB of C each), -O1 runs them as fast as -O2 (0.83 and 0.78 ms per 60 stages) and
#: compiles in half the time (5 s against 11 s of CPU).
OPTIMISATION = "-O1"


@checked()
def build_stage_functions(ocp: OptimalControl, disc: Discretisation, compiled: bool | None = None) -> tuple[StageFunctions, bool]:
    """The stage Functions (:func:`~wheelhop.ocp.structured.stages.stage_functions`), compiled
    (cached on disk, built once per structure) or plain, and whether they are compiled.

    The core (the interval and its Jacobian, most of the code) goes into a library of its own,
    keyed by what it computes: problems on the same plant and discretisation (the full-preview
    OCP and the NMPC) share it, so that it is compiled once; the stage and terminal Functions of
    each problem, small, into a second one.

    ``compiled=None`` compiles where a C compiler exists and otherwise warns once
    (:class:`~wheelhop.model.errors.WheelhopWarning`) and takes the plain path; ``True`` raises
    :class:`~wheelhop.model.errors.CompilerError` where compiling fails; ``False`` never compiles.
    """
    functions = stage_functions(ocp, disc)
    if compiled is False:
        return functions, False
    try:
        core = compile_functions([functions.core], f"wheelhop_structured_core_{disc.name}", OPTIMISATION)
        rest = compile_functions([functions.stage, functions.terminal], f"wheelhop_structured_{disc.name}", OPTIMISATION)
    except CompilerError as exc:
        if compiled:
            raise
        warnings.warn(f"the structured OCP runs on the plain (not compiled) path: {exc}", WheelhopWarning, stacklevel=3)
        return functions, False
    f = functions
    return StageFunctions(core[f.core.name()], rest[f.stage.name()], rest[f.terminal.name()], f.layout), True


class StructuredProblem:
    """An OCP's stage Functions mapped over its grid and its structured QP (module docstring).

    Parameters
    ----------
    ocp : OptimalControl
        The problem (no least-violation relaxation: soft constraints carry their slacks).
    discretisation : Discretisation, optional
        Default ``MultipleShooting()``.
    compiled : bool or None
        See :func:`build_stage_functions` (default: compiled where a C compiler exists).
    qp_tolerance : float or None
        HPIPM's residual tolerances (see :class:`~wheelhop.ocp.structured.qp.StructuredQP`).
    """

    def __init__(self, ocp: OptimalControl, discretisation: Discretisation | None = None, compiled: bool | None = None,
                 qp_tolerance: float | None = CONVERGED) -> None:  # fmt: skip
        self.ocp = ocp
        self.disc = discretisation or MultipleShooting()
        started = time.perf_counter()
        functions, self.compiled = build_stage_functions(ocp, self.disc, compiled)
        self.terminal, layout = functions.terminal, functions.layout
        self.layout = layout
        self.K = ocp.grid.size - 1
        self.nz, self.n_soft = layout.nz, layout.n_soft
        self.ns = layout.nx + layout.nw
        self.nw = self.ns * self.K + ocp.nx
        self.h = np.diff(ocp.grid)[None, :]
        self.qp = StructuredQP(layout, self.K, qp_tolerance)
        self.linearisation = self._linearisation(functions.core, functions.stage)
        self.build_time = time.perf_counter() - started
        self._lo, self._hi = self._variable_bounds()

    # -- the two halves of an iteration -----------------------------------------------------------

    def _linearisation(self, core: ca.Function, stage: ca.Function) -> ca.Function:
        """``(H, grad, A, lba, uba, objective, cost) = L(w, t_offset, p)``: the core and stage
        Functions mapped over the grid, the blocks placed in the QP's H and A, in one Function call."""
        ocp, nx, ns, K = self.ocp, self.ocp.nx, self.ns, self.K
        w, t_off, p = ca.MX.sym("w", self.nw), ca.MX.sym("t_offset"), ca.MX.sym("p", ocp.p.size)
        stages = ca.reshape(w[: ns * K], ns, K)
        x_last = w[ns * K :]
        x_next = ca.horzcat(stages[:nx, 1:], x_last)
        t = ca.DM(ocp.grid[None, :-1]) + t_off
        X, W, h, P = stages[:nx, :], stages[nx:, :], ca.DM(self.h), ca.repmat(p, 1, K)
        nu, nz = ocp.nu, self.nz
        values, jac = core.map(K)(ca.DM(ocp.x_scale) * X, ca.DM(ocp.u_scale) * W[:nu, :], W[nu : nu + nz, :], t, h, P)
        hess, grad, jac, g, obj, cost = stage.map(K)(X, W, x_next, t, h, P, values, jac)
        E, gE, HE = self.terminal(x_last, ocp.grid[-1] + t_off, p)
        H, A = self.qp.assemble(ca.vertcat(ca.vec(hess), HE), ca.vec(jac))
        g = ca.vec(g)
        outputs = [H, ca.vertcat(ca.vec(grad), gE), A, ca.DM(self.qp.lba) - g, ca.DM(self.qp.uba) - g, ca.sum2(obj) + E, ca.sum2(cost) + E]
        return ca.Function("structured_linearisation", [w, t_off, p], outputs, ["w", "t_offset", "p"],
                           ["H", "grad", "A", "lba", "uba", "objective", "cost"])  # fmt: skip

    def linearise(self, w: np.ndarray, p: np.ndarray | None = None, t_offset: float = 0.0) -> dict[str, Any]:
        """The QP's blocks at the point ``w`` (the preparation: it needs no initial state)."""
        out = self.linearisation(w=w, t_offset=t_offset, p=self.ocp.p if p is None else p)
        return {"w": w, **out}

    def qp_step(self, lin: dict[str, Any], x0: np.ndarray) -> dict[str, Any]:
        """The QP at ``lin`` for the initial state ``x0`` (the feedback)."""
        w = lin["w"]
        nx = self.ocp.nx
        lbx, ubx = self._lo - w, self._hi - w
        lbx[:nx] = ubx[:nx] = np.asarray(x0, dtype=float) / self.ocp.x_scale - w[:nx]
        return self.qp.solve(lin["H"], lin["grad"], lin["A"], lin["lba"], lin["uba"], lbx, ubx)

    def _variable_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        ocp, nx, nu, ns, K = self.ocp, self.ocp.nx, self.ocp.nu, self.ns, self.K
        lo, hi = np.full(self.nw, -np.inf), np.full(self.nw, np.inf)
        stages = np.arange(K) * ns
        if ocp.u_bounds is not None:
            lo_u, hi_u = (np.asarray(b, dtype=float).ravel() / ocp.u_scale for b in ocp.u_bounds)
            for j in range(nu):
                lo[stages + nx + j], hi[stages + nx + j] = lo_u[j], hi_u[j]
        for j in range(self.n_soft):
            lo[stages + nx + nu + self.nz + j] = 0.0
        return lo, hi

    # -- solving ------------------------------------------------------------------------------------

    def initial(self, X_guess: np.ndarray | None = None, U_guess: np.ndarray | None = None) -> np.ndarray:
        """An initial point from guesses (nx, K+1) and (nu, K) in physical units."""
        return initial_point(self.ocp, self.disc, self.K, self.nz, self.n_soft, X_guess, U_guess)

    def solve(self, w0: np.ndarray, x0: np.ndarray | None = None, p: np.ndarray | None = None, t_offset: float = 0.0,
              tol: float = 1e-8, max_iter: int = 50) -> dict[str, Any]:  # fmt: skip
        """Gauss-Newton SQP with full steps from ``w0`` until the step's largest component (in the
        scaled variables) is below ``tol``; the raw result, for :meth:`solution`."""
        x0 = self.ocp.x0 if x0 is None else np.asarray(x0, dtype=float)
        p = self.ocp.p if p is None else np.asarray(p, dtype=float)
        w = np.array(w0, dtype=float)
        started, cpu = time.perf_counter(), time.process_time()
        t_lin = t_qp = 0.0
        status, qp_iterations, iterations = "Maximum_Iterations_Exceeded", 0, 0
        for iteration in range(1, max_iter + 1):
            iterations = iteration
            a = time.perf_counter()
            lin = self.linearise(w, p, t_offset)
            b = time.perf_counter()
            step = self.qp_step(lin, x0)
            t_lin, t_qp = t_lin + b - a, t_qp + time.perf_counter() - b
            qp_iterations += step["iterations"]
            if not step["success"]:
                status = f"QP failed: {step['status']}"
                break
            w = w + step["dw"]
            if np.max(np.abs(step["dw"])) <= tol:
                status = "Solve_Succeeded"
                break
        elapsed = time.perf_counter() - started
        stats = {"success": status == "Solve_Succeeded", "return_status": status, "iter_count": iterations, "qp_iterations": qp_iterations,
                 "cpu_s": time.process_time() - cpu, "t_linearise": t_lin, "t_qp": t_qp}  # fmt: skip
        return {"w": w, "stats": stats, "elapsed": elapsed, "x0": x0, "p": p, "t_offset": t_offset}

    def unpack(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(X (nx, K+1), U (nu, K) in physical units, Z or None) from the variables."""
        ocp, nx, nu, ns, K = self.ocp, self.ocp.nx, self.ocp.nu, self.ns, self.K
        st = w[: ns * K].reshape(K, ns).T
        X = np.column_stack([st[:nx], w[ns * K : ns * K + nx]]) * ocp.x_scale[:, None]
        return X, st[nx : nx + nu] * ocp.u_scale[:, None], (st[nx + nu : nx + nu + self.nz] if self.nz else None)

    def solution(self, raw: dict[str, Any], violation_tol: float = 1e-5) -> OCPSolution:
        """The :class:`OCPSolution` of a run, its violations measured.

        Raises
        ------
        InfeasibleError
            If the SQP did not converge, or the solution violates a hard constraint, a bound or the
            dynamics by more than ``violation_tol`` (relative).
        """
        ocp = self.ocp
        X, U, Z = self.unpack(raw["w"])
        if ocp.u_bounds is not None:
            lo, hi = (np.asarray(b, dtype=float).reshape(ocp.nu, 1) for b in ocp.u_bounds)
            U = np.clip(U, lo, hi)  # the QP meets bounds to its tolerance; the controls handed on are inside them
        violations = ocp.violations(self.disc, X, U, raw["p"], raw["t_offset"])
        soft = {c.name for c in ocp.constraints if c.soft is not None}
        checked = {k: v for k, v in violations.items() if k not in soft}
        stats = raw["stats"]
        lin = self.linearise(raw["w"], raw["p"], raw["t_offset"])
        timing = {"functions": stats["t_linearise"], "qp": stats["t_qp"], "solver": max(raw["elapsed"] - stats["t_linearise"] - stats["t_qp"], 0.0),
                  "total": raw["elapsed"], "cpu": stats["cpu_s"]}  # fmt: skip
        solution = OCPSolution(
            t=ocp.grid + raw["t_offset"], X=X, U=U, cost=float(lin["cost"]), status=stats["return_status"], iterations=stats["iter_count"],
            solve_time=raw["elapsed"], max_violation=max(checked.values(), default=0.0), discretisation=self.disc.name,
            violations=violations, timing=timing, Z=Z,
        )  # fmt: skip
        if not stats["success"] or solution.max_violation > violation_tol:
            worst = max(checked, key=checked.get) if checked else "none"
            raise InfeasibleError(f"Gauss-Newton SQP + HPIPM: {solution.status} after {solution.iterations} iterations; largest violation "
                                  f"{solution.max_violation:.3g} ({worst})")  # fmt: skip
        return solution
