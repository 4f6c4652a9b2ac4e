"""A small optimal-control layer: dynamics, a least-squares stage cost and path constraints on a
time grid, transcribed by a swappable :class:`~wheelhop.ocp.optimal.discretisation.Discretisation`
into one NLP and solved by CasADi's SQP with a Gauss-Newton Hessian::

    minimise   sum_k h_k |W_r r(x_k, u_k, t_k, p)|^2 + E(x_K, t_K, p) + soft-constraint penalties
    subject to x_0 = x0, the discretised dynamics, u_lo <= u_k <= u_hi,
               g_lo <= g(x, u, t, p) <= g_hi at every node and every interior point of the scheme.

The NLP's variables and constraints are ordered stage by stage ([x0 u0 z0 x1 u1 z1 ... xK];
[gap0 eq0 path0 gap1 ...]), as structure-exploiting solvers need. The objective is a sum of
squares, so its Gauss-Newton Hessian 2 J_r' J_r (plus the exact Hessian of the terminal term) is
handed to the solver: no second derivatives of the dynamics are ever formed. The interval's
Function and its Jacobian can be generated as C, compiled and cached on disk
(``compiled=True``): they take every number that varies (parameters, time, interval length) as
inputs, so one library serves every solve of a structure. Measured on the full-preview OCP
(N = 5, 301 intervals, 4530 variables), against IPOPT with the exact Hessian (the old layer):

======================================= ============ ========== ====================================
solver                                   iterations   solve [s]  where the time goes
======================================= ============ ========== ====================================
IPOPT, exact Hessian (the old layer)     19           4.8        Hessian 2.5 s, Jacobian 1.6 s
IPOPT, Gauss-Newton Hessian              20           2.3        Jacobian 1.6 s
IPOPT, Gauss-Newton, jit-compiled        20           1.0        + 16 s of gcc for every NLP
SQP, Gauss-Newton, HPIPM                 3-4          0.8-0.9    HPIPM takes 100-200 IPM iterations
SQP, Gauss-Newton, PIQP (the default)    3            0.5-0.6    QP 0.19 s, Jacobian 0.25 s
======================================= ============ ========== ====================================

(qrqp took 3.1 s; OSQP did not converge in 50 SQP iterations; FATROP's conic interface failed.)
An unsuccessful solve, or a solution that violates a constraint, raises
:class:`~wheelhop.model.errors.InfeasibleError` rather than returning a violated solution.

**Stages** (in the manner of rockit's ``ocp.stage``): a problem whose grid is its start time alone
is made of stages added by :meth:`OptimalControl.stage`, each with its own dynamics, intervals,
path constraints and end constraints, and an end time fixed or free (:class:`FreeTime`: a
switching time the solver chooses; the stage's intervals are its duration / K). The stages share
the problem's residual, terminal term, control bounds, parameters and scales, so the cost, the
bounds and the violation check are written once, here. A staged problem is solved with IPOPT and
the exact Hessian (:meth:`OptimalControl.solve_stages`); its solution's violation is measured
stage by stage with :meth:`OptimalControl.violations`, like any other.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.errors import InfeasibleError, ParameterError
from wheelhop.model.native import interruptible, native_stderr_silenced
from wheelhop.model.solvers.compiler import compile_functions
from wheelhop.ocp.optimal.discretisation import Discretisation, MultipleShooting

#: Solvers of the layer: CasADi's SQP with the Gauss-Newton Hessian and a QP solver, or IPOPT
#: with the exact Hessian (for the hybrid OCP: the smooth contact switch curves the dynamics, and
#: both SQP and IPOPT with the Gauss-Newton Hessian fail to converge on it, measured).
SOLVERS = ("sqp", "ipopt", "fatrop")
#: CasADi's nlpsol plugin of each solver.
PLUGINS = {"sqp": "sqpmethod", "ipopt": "ipopt", "fatrop": "fatrop"}
#: The name of the control bounds, for a least-violation solve.
CONTROL_BOUNDS = "control bounds"


@dataclass(frozen=True)
class PathConstraint:
    """``lower <= g(x, u, t, p) <= upper`` at every node and interior point; the solver sees
    g / scale. A soft constraint (``soft = (rho1, rho2)``) may be violated, at the price
    rho1 sigma + rho2 sigma^2 per stage for the violation sigma (in units of scale)."""

    name: str
    g: ca.Function
    lower: float | np.ndarray
    upper: float | np.ndarray
    scale: float = 1.0
    soft: tuple[float, float] | None = None

    @property
    def rows(self) -> int:
        return self.g.size1_out(0)


@dataclass(frozen=True)
class FreeTime:
    """A stage's end time left to the solver, starting from ``guess`` [s]."""

    guess: float


@dataclass(frozen=True)
class Stage:
    """One stage of a staged problem (see :meth:`OptimalControl.stage`).

    Attributes
    ----------
    f : casadi.Function
        ``xdot = f(x, u, t, p)`` in this stage.
    intervals : int
        Its number of intervals K (each its duration / K).
    end : float or FreeTime
        Its end time [s], fixed or free.
    constraints : tuple of PathConstraint
        Path constraints at its nodes and interior points.
    end_constraints : tuple of PathConstraint
        ``lower <= g(x, u, t, p) <= upper`` at its end (state and time at the end, the last
        control): the switching conditions.
    residual : casadi.Function or None
        The stage's residual (default the problem's).
    min_duration : float
        Least duration [s] where an end is free.
    """

    f: ca.Function
    intervals: int
    end: float | FreeTime
    constraints: tuple[PathConstraint, ...] = ()
    end_constraints: tuple[PathConstraint, ...] = ()
    residual: ca.Function | None = None
    min_duration: float = 0.0

    @property
    def free(self) -> bool:
        return isinstance(self.end, FreeTime)

    @property
    def end_guess(self) -> float:
        return float(self.end.guess if isinstance(self.end, FreeTime) else self.end)


@dataclass(frozen=True)
class OCPSolution:
    """The solution of an :class:`OptimalControl` problem.

    Attributes
    ----------
    t : ndarray (K+1,)
        Node times [s].
    X : ndarray (nx, K+1)
        Node states.
    U : ndarray (nu, K)
        Controls, held over each interval.
    cost : float
        Objective value of the original problem (without the penalties of soft constraints and
        the least-violation term).
    status : str
        The solver's return status.
    iterations : int
        Solver iterations.
    solve_time : float
        Wall time of the solve [s].
    max_violation : float
        Largest violation of a hard path constraint, a bound or the dynamics at the solution (the
        dynamics measured by re-integrating each interval), relative to its scale.
    discretisation : str
        The scheme's name.
    violations : dict
        Largest relative violation of each constraint group (soft and relaxed ones included).
    timing : dict
        Where the solve time went [s]: function evaluations, QP, the rest.
    relaxation : float or None
        For a least-violation solve, the least largest relative violation tau (0.2: the relaxed
        limits must grow by 20 %).
    Z : ndarray or None
        The scheme's added variables per interval (collocation states).
    stage_ends : ndarray or None
        For a staged problem, the end time of each stage [s] (the switching times).
    """

    t: np.ndarray
    X: np.ndarray
    U: np.ndarray
    cost: float
    status: str
    iterations: int
    solve_time: float
    max_violation: float
    discretisation: str
    violations: dict[str, float] = field(default_factory=dict)
    timing: dict[str, float] = field(default_factory=dict)
    relaxation: float | None = None
    Z: np.ndarray | None = None
    stage_ends: np.ndarray | None = None

    def report(self) -> dict[str, Any]:
        """Status, iterations, time and violation, for printing."""
        return {
            "status": self.status,
            "iterations": self.iterations,
            "solve_time_s": self.solve_time,
            "cost": self.cost,
            "max_violation": self.max_violation,
            "discretisation": self.discretisation,
            "timing_s": self.timing,
        }


class OptimalControl:
    """An optimal control problem on a fixed time grid.

    Parameters
    ----------
    f : casadi.Function
        ``xdot = f(x, u, t, p)``.
    grid : array (K+1,)
        Node times [s], increasing (relative to the time offset of a solve, default 0); for a
        problem made of stages (:meth:`stage`), its start time alone.
    residual : casadi.Function
        ``r(x, u, t, p)``: the stage cost rate is |W_r r|^2; node k is weighed by its interval.
    x0 : array (nx,)
        Initial state (a solve may give another).
    terminal : casadi.Function, optional
        ``E(x, t, p)`` at the last node (t its time).
    u_bounds : (array, array), optional
        Bounds on the controls.
    constraints : list of PathConstraint
        Path constraints.
    p : array, optional
        Value of the parameter vector.
    u_scale : array, optional
        The solver works on u / u_scale.
    residual_weights : array, optional
        W_r, the diagonal weights of the residual (default ones).
    x_scale : array, optional
        The solver works on x / x_scale (and sees the dynamics' gaps divided by it): states of
        order one keep interior-point QP solvers well conditioned.
    """

    def __init__(
        self,
        f: ca.Function,
        grid: np.ndarray,
        residual: ca.Function,
        x0: np.ndarray,
        terminal: ca.Function | None = None,
        u_bounds: tuple[np.ndarray, np.ndarray] | None = None,
        constraints: Sequence[PathConstraint] = (),
        p: np.ndarray | None = None,
        u_scale: np.ndarray | None = None,
        residual_weights: np.ndarray | None = None,
        x_scale: np.ndarray | None = None,
    ) -> None:
        self.f = f
        self.grid = np.atleast_1d(np.asarray(grid, dtype=float))
        if self.grid.ndim != 1 or self.grid.size < 1 or np.any(np.diff(self.grid) <= 0):
            raise ParameterError("grid", self.grid.size, "must be increasing times (the start time alone for a problem of stages)")
        self.stages: list[Stage] = []
        self.residual = residual
        self.terminal = terminal
        self.x0 = np.asarray(x0, dtype=float)
        self.nx, self.nu = f.size1_in(0), f.size1_in(1)
        self.u_bounds = u_bounds
        self.constraints = list(constraints)
        self.p = np.zeros(f.size1_in(3)) if p is None else np.asarray(p, dtype=float)
        self.u_scale = np.ones(self.nu) if u_scale is None else np.asarray(u_scale, dtype=float).reshape(self.nu)
        nr = residual.size1_out(0)
        self.residual_weights = np.ones(nr) if residual_weights is None else np.asarray(residual_weights, dtype=float).reshape(nr)
        self.x_scale = np.ones(self.nx) if x_scale is None else np.asarray(x_scale, dtype=float).reshape(self.nx)

    def transcribe(
        self,
        discretisation: Discretisation | None = None,
        solver: str = "sqp",
        relax: Sequence[str] = (),
        compiled: bool = False,
        tol: float = 1e-8,
        max_iter: int = 100,
        options: dict[str, Any] | None = None,
    ) -> Transcription:
        """The NLP of this problem, built once; :meth:`Transcription.run` solves it for any
        initial state, parameter value and time offset.

        Parameters
        ----------
        solver : {"sqp", "ipopt", "fatrop"}
            CasADi's SQP (Gauss-Newton Hessian, PIQP), IPOPT (exact Hessian) or FATROP (exact
            Hessian, the stage structure given: stage by stage the state, then the controls, the
            scheme's variables and the slacks, the gap rows first; not with ``relax``).
        relax : sequence of str
            Build the least-violation problem instead: the named path constraints (and, with
            ``"control bounds"``, the control bounds) may be violated by tau times their scale;
            tau >= 0 is minimised (the original objective only breaks ties).
        compiled : bool
            Generate the interval's Function and its Jacobian as C, compile and cache on disk.
        options : dict, optional
            Extra options of the CasADi solver.
        """
        if solver not in SOLVERS:
            raise ParameterError("solver", solver, f"must be one of {', '.join(SOLVERS)}")
        if self.stages or self.grid.size < 2:
            raise ParameterError("grid", self.grid.size, "a problem of stages is solved by solve_stages; a grid needs two times at least")
        names = {c.name for c in self.constraints} | {CONTROL_BOUNDS}
        unknown = [r for r in relax if r not in names]
        if unknown:
            raise ParameterError("relax", unknown[0], f"must name constraints of the problem: {', '.join(sorted(names))}")
        return Transcription(self, discretisation or MultipleShooting(), solver, tuple(relax), compiled, tol, max_iter, options or {})

    def solve(
        self,
        discretisation: Discretisation | None = None,
        X_guess: np.ndarray | None = None,
        U_guess: np.ndarray | None = None,
        tol: float = 1e-8,
        max_iter: int = 100,
        violation_tol: float = 1e-5,
        solver: str = "sqp",
        relax: Sequence[str] = (),
        compiled: bool = False,
    ) -> OCPSolution:
        """Transcribe and solve once (see :meth:`transcribe` and :meth:`Transcription.solution`).

        Raises
        ------
        InfeasibleError
            If the solver does not succeed, or the solution violates a hard (not relaxed, not
            soft) constraint, a bound or the dynamics by more than ``violation_tol``.
        """
        nlp = self.transcribe(discretisation, solver, relax, compiled, tol, max_iter)
        return nlp.solution(nlp.run(nlp.initial(X_guess, U_guess)), violation_tol)

    # -- stages --------------------------------------------------------------------------------------

    def stage(
        self,
        intervals: int,
        end: float | FreeTime,
        f: ca.Function | None = None,
        constraints: Sequence[PathConstraint] | None = None,
        end_constraints: Sequence[PathConstraint] = (),
        residual: ca.Function | None = None,
        min_duration: float = 0.0,
    ) -> Stage:
        """Append a stage after the last one (the first starts at the grid's start time): its
        dynamics (default the problem's ``f``), path constraints (default the problem's), end
        conditions, residual (default the problem's) and ``intervals`` intervals up to ``end``,
        a time [s] or a :class:`FreeTime`."""
        if self.grid.size != 1:
            raise ParameterError("grid", self.grid.size, "a problem of stages takes its start time alone as grid")
        if isinstance(intervals, bool) or not isinstance(intervals, int) or intervals < 1:
            raise ParameterError("intervals", intervals, "must be an integer >= 1")
        start = self.stages[-1].end_guess if self.stages else float(self.grid[0])
        new = Stage(self.f if f is None else f, intervals, end, tuple(self.constraints if constraints is None else constraints),
                    tuple(end_constraints), residual, float(min_duration))  # fmt: skip
        if not new.end_guess > start:
            raise ParameterError("end", new.end_guess, f"must come after the stage's start ({start} s)")
        self.stages.append(new)
        return new

    def solve_stages(
        self, guess: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]], discretisation: Discretisation | None = None,
        tol: float = 1e-8, max_iter: int = 500, violation_tol: float = 1e-5,
    ) -> OCPSolution:  # fmt: skip
        """Solve the problem of stages with IPOPT and the exact Hessian (CasADi Opti), from a
        guess (t (K+1,), X (nx, K+1), U (nu, K)) on each stage's nominal grid; returns the solution
        on the nodes of all stages (where two meet, once), with each stage's end time, and its
        measured violation (:meth:`stage_violations`). The controls are scaled by ``u_scale``; the
        states are not (``x_scale`` serves the SQP transcription).

        Raises
        ------
        InfeasibleError
            If IPOPT does not succeed, or the solution violates a constraint, a bound, a stage's
            end condition or the dynamics by more than ``violation_tol`` (relative).
        """
        if not self.stages:
            raise ParameterError("stages", 0, "add stages with OptimalControl.stage first")
        if len(guess) != len(self.stages):
            raise ParameterError("guess", len(guess), f"must give one (t, X, U) per stage ({len(self.stages)})")
        disc = discretisation or MultipleShooting()
        nx, nu, p = self.nx, self.nu, self.p
        opti = ca.Opti()
        times: list[Any] = [ca.MX(float(self.grid[0]))]
        for st in self.stages:
            times.append(opti.variable() if st.free else ca.MX(st.end_guess))
            if st.free:
                opti.set_initial(times[-1], st.end_guess)
        x_k = opti.variable(nx)
        opti.subject_to(x_k == self.x0)
        opti.set_initial(x_k, self.x0)
        lo_u, hi_u = ((np.asarray(b, dtype=float).reshape(nu, 1) / self.u_scale[:, None]) for b in self.u_bounds) if self.u_bounds else (None, None)
        W = ca.DM(self.residual_weights)
        cost: Any = 0
        node_X, node_V, node_t = [x_k], [], [times[0]]
        for j, (st, (_, Xg, Ug)) in enumerate(zip(self.stages, guess)):
            T0, T1, K = times[j], times[j + 1], st.intervals
            phi, nz, points = _stage_function(self, disc, st.f, st.constraints, st.residual)
            if st.free or (j and self.stages[j - 1].free):
                opti.subject_to(T1 - T0 >= st.min_duration)
            hj = (T1 - T0) / K
            Xj, Vj = opti.variable(nx, K), opti.variable(nu, K)
            Zj = opti.variable(nz, K) if nz else ca.MX(0, K)
            opti.set_initial(Xj, np.asarray(Xg, dtype=float)[:, 1:])
            opti.set_initial(Vj, np.asarray(Ug, dtype=float).reshape(nu, K) / self.u_scale[:, None])
            if nz:
                opti.set_initial(Zj, np.column_stack([disc.guess(Xg[:, k], Xg[:, k + 1]) for k in range(K)]))
            if lo_u is not None:
                opti.subject_to(opti.bounded(ca.vec(ca.repmat(ca.DM(lo_u), 1, K)), ca.vec(Vj), ca.vec(ca.repmat(ca.DM(hi_u), 1, K))))
            tk = T0 + hj * ca.DM(np.arange(K)).T
            x_end, eqs, path, r = phi.map(K)(ca.horzcat(x_k, Xj[:, :-1]), ca.repmat(ca.DM(self.u_scale), 1, K) * Vj, Zj, tk, hj, p)
            opti.subject_to(ca.vec(x_end) == ca.vec(Xj))
            if nz:
                opti.subject_to(ca.vec(eqs) == 0)
            rows = _rows([c for _ in range(points) for c in st.constraints], [])
            _subject_to_rows(opti, path / ca.repmat(ca.DM(rows["scale"]), 1, K), rows["lo"], rows["hi"])
            cost = cost + hj * ca.sumsqr(ca.repmat(W, 1, K) * r)
            if st.end_constraints:
                ends = _rows(list(st.end_constraints), [])
                values = ca.vertcat(*[c.g(Xj[:, -1], self.u_scale * Vj[:, -1], T1, p) for c in st.end_constraints])
                _subject_to_rows(opti, values / ca.DM(ends["scale"]), ends["lo"], ends["hi"])
            node_X.append(Xj)
            node_V.append(Vj)
            node_t += [tk[:, 1:], T1] if K > 1 else [T1]
            x_k = Xj[:, -1]
        objective = cost + (self.terminal(x_k, times[-1], p) if self.terminal is not None else 0)
        opti.minimize(objective)
        opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": tol, "max_iter": max_iter, "mu_strategy": "adaptive"})
        started = time.perf_counter()
        try:
            with native_stderr_silenced(stdout=True):
                sol = opti.solve()
        except RuntimeError:
            raise InfeasibleError(f"ipopt: the problem of stages did not converge: {opti.stats().get('return_status')}") from None
        stats = sol.stats()
        elapsed = time.perf_counter() - started
        X = np.column_stack([np.asarray(sol.value(v)).reshape(nx, -1, order="F") for v in node_X])
        U = np.column_stack([np.asarray(sol.value(v)).reshape(nu, -1, order="F") for v in node_V]) * self.u_scale[:, None]
        t = np.concatenate([np.atleast_1d(sol.value(v)).ravel() for v in node_t])
        ends = np.array([float(sol.value(v)) for v in times[1:]])
        if lo_u is not None:  # IPOPT relaxes bounds by ~1e-8; the controls handed on are inside them
            U = np.clip(U, lo_u * self.u_scale[:, None], hi_u * self.u_scale[:, None])
        violations = self.stage_violations(disc, t, X, U)
        solution = OCPSolution(
            t=t, X=X, U=U, cost=float(sol.value(objective)), status=str(stats.get("return_status")), iterations=int(stats.get("iter_count", -1)),
            solve_time=elapsed, max_violation=max(violations.values(), default=0.0), discretisation=f"{len(self.stages)} stages, {disc.name}",
            violations=violations, timing={"total": elapsed}, stage_ends=ends,
        )  # fmt: skip
        if solution.max_violation > violation_tol:
            worst = max(violations, key=violations.get)  # type: ignore[arg-type]
            raise InfeasibleError(f"ipopt: {solution.status}; largest violation {solution.max_violation:.3g} ({worst})")
        return solution

    def stage_violations(self, disc: Discretisation, t: np.ndarray, X: np.ndarray, U: np.ndarray,
                         p: np.ndarray | None = None) -> dict[str, float]:  # fmt: skip
        """Largest relative violation of each constraint group of a problem of stages at a numeric
        solution (node times t, states X and controls U over all stages): each stage measured by
        :meth:`violations` on its own nodes, and its end conditions."""
        p = self.p if p is None else np.asarray(p, dtype=float)
        out: dict[str, float] = {"initial state": float(np.max(np.abs(X[:, 0] - self.x0)))}
        start = 0
        for st in self.stages:
            K = st.intervals
            grid = t[start : start + K + 1]
            Xj, Uj = X[:, start : start + K + 1], U[:, start : start + K]
            if grid.size != K + 1 or Uj.shape[1] != K or np.any(np.diff(grid) <= 0):
                raise ParameterError("t", t.size, f"must hold the stages' {sum(s.intervals for s in self.stages) + 1} increasing node times")
            piece = OptimalControl(st.f, grid, st.residual or self.residual, Xj[:, 0], u_bounds=self.u_bounds, constraints=st.constraints, p=p)
            for name, value in piece.violations(disc, Xj, Uj, p).items():
                if name != "initial state":
                    out[name] = max(out.get(name, 0.0), value)
            for c in st.end_constraints:
                value = np.array(c.g(Xj[:, -1], Uj[:, -1], grid[-1], p)).ravel()
                lo, hi = _column(c.lower, c.rows), _column(c.upper, c.rows)
                out[c.name] = max(out.get(c.name, 0.0), float(np.max(np.maximum(lo - value, 0.0) + np.maximum(value - hi, 0.0))) / c.scale)
            start += K
        return out

    # -- checks --------------------------------------------------------------------------------------

    def violations(self, disc: Discretisation, X: np.ndarray, U: np.ndarray, p: np.ndarray | None = None,
                   t_offset: float = 0.0) -> dict[str, float]:  # fmt: skip
        """Largest relative violation of each constraint group at a numeric solution: the dynamics
        by re-integrating each interval, the path constraints at the nodes and at the interior
        points of the re-integrated intervals (RK4 substeps), the initial state and the bounds."""
        p = self.p if p is None else p
        K = self.grid.size - 1
        h = np.diff(self.grid)
        t = self.grid + t_offset
        out: dict[str, float] = {}
        x_next = np.array(disc.transition(self.f).map(K)(X[:, :-1], U, t[None, :-1], h[None, :], p))
        scale = np.maximum(np.abs(X[:, 1:]).max(axis=1, keepdims=True), 1e-12)
        out["dynamics"] = float(np.max(np.abs(x_next - X[:, 1:]) / scale))
        out["initial state"] = float(np.max(np.abs(X[:, 0] - self.x0)))
        shooting = MultipleShooting(max(2, getattr(disc, "substeps", 2)))
        phi, _, points = _stage_function(self, shooting)
        path = np.array(phi.map(K)(X[:, :-1], U, np.zeros((0, K)), t[None, :-1], h[None, :], p)[2])
        node = np.array(_node_path(self)(X[:, -1], U[:, -1], t[-1], p)).ravel()
        row = 0
        for point in range(points):
            for c in self.constraints:
                m = c.rows
                values = path[row : row + m]
                if point == 0:
                    values = np.column_stack([values, node[row : row + m]])
                lo, hi = _column(c.lower, m)[:, None], _column(c.upper, m)[:, None]
                excess = float(np.max(np.maximum(lo - values, 0.0) + np.maximum(values - hi, 0.0))) / c.scale
                out[c.name] = max(out.get(c.name, 0.0), excess)
                row += m
        if self.u_bounds is not None:
            lo, hi = (np.asarray(b, dtype=float).reshape(self.nu, 1) for b in self.u_bounds)
            span = np.maximum(hi - lo, 1e-12)
            out[CONTROL_BOUNDS] = float(np.max((np.maximum(lo - U, 0) + np.maximum(U - hi, 0)) / span))
        return out


@checked()
def initial_point(
    ocp: OptimalControl, disc: Discretisation, K: int, nz: int, n_soft: int, X_guess: np.ndarray | None = None, U_guess: np.ndarray | None = None
) -> np.ndarray:
    """The scaled decision vector (stages x_k, v_k, z_k, slacks, then x_K) from guesses (nx, K+1)
    and (nu, K) in physical units (default: the initial state held, no force), the controls
    clipped to their bounds and the slacks at zero; shared by the transcription and the
    structured problem."""
    nu = ocp.nu
    Xg = np.repeat(ocp.x0[:, None], K + 1, axis=1) if X_guess is None else np.asarray(X_guess, dtype=float)
    Ug = np.zeros((nu, K)) if U_guess is None else np.asarray(U_guess, dtype=float).reshape(nu, K)
    Vg = Ug / ocp.u_scale[:, None]
    if ocp.u_bounds is not None:
        lo, hi = (np.asarray(b, dtype=float).reshape(nu, 1) / ocp.u_scale[:, None] for b in ocp.u_bounds)
        Vg = np.clip(Vg, lo, hi)
    Zg = np.column_stack([disc.guess(Xg[:, k], Xg[:, k + 1]) for k in range(K)]) if nz else np.zeros((0, K))
    Xs = Xg / ocp.x_scale[:, None]
    return np.concatenate([np.vstack([Xs[:, :-1], Vg, Zg, np.zeros((n_soft, K))]).ravel(order="F"), Xs[:, -1]])


def _stage_function(
    ocp: OptimalControl, disc: Discretisation, f: ca.Function | None = None, constraints: Sequence[PathConstraint] | None = None,
    residual: ca.Function | None = None,
) -> tuple[ca.Function, int, int]:  # fmt: skip
    """Phi(x, u, z, t, h, p) -> (x_end, equalities, raw path values at the node, the interior points
    and the interval's end, raw residual at the node): one interval, with no number of a
    particular solve in it; ``f``, ``constraints`` and ``residual`` default to the problem's (a
    stage gives its own)."""
    nx, nu, npar = ocp.nx, ocp.nu, ocp.p.size
    f = ocp.f if f is None else f
    constraints = ocp.constraints if constraints is None else constraints
    residual = ocp.residual if residual is None else residual
    nz = disc.extra_variables(nx)
    x, u, z = ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("z", nz)
    t, h, p = ca.SX.sym("t"), ca.SX.sym("h"), ca.SX.sym("p", npar)
    interval = disc.interval(f, x, u, z, t, h, p)
    # The node, the scheme's interior points and the interval's end just before the next node:
    # at a kink of the road the left limit there differs from the next node's value.
    points = [(x, t)] + interval.interior + [(interval.x_end, t + h - 2e-9)]
    path = [c.g(xi, u, ti, p) for xi, ti in points for c in constraints]
    phi = ca.Function("stage", [x, u, z, t, h, p], [interval.x_end, interval.equalities, ca.vertcat(*path), residual(x, u, t, p)])
    return phi, nz, len(points)


def _subject_to_rows(opti: ca.Opti, values: Any, lo: np.ndarray, hi: np.ndarray) -> None:
    """lo <= values <= hi row by row (values (rows, columns)): equalities where lo = hi, one-sided
    rows where a bound is infinite."""
    equal = np.nonzero(lo == hi)[0].tolist()
    lower = np.nonzero((lo != hi) & np.isfinite(lo))[0].tolist()
    upper = np.nonzero((lo != hi) & np.isfinite(hi))[0].tolist()
    columns = values.size2()
    if equal:
        opti.subject_to(ca.vec(values[equal, :]) == ca.vec(ca.repmat(ca.DM(lo[equal]), 1, columns)))
    if lower:
        opti.subject_to(ca.vec(values[lower, :]) >= ca.vec(ca.repmat(ca.DM(lo[lower]), 1, columns)))
    if upper:  # (vectors: Opti reads an inequality of matrices as a semidefinite one)
        opti.subject_to(ca.vec(values[upper, :]) <= ca.vec(ca.repmat(ca.DM(hi[upper]), 1, columns)))


def _node_path(ocp: OptimalControl) -> ca.Function:
    """The raw path values at a node (the last one, with the last control held)."""
    x, u, t, p = ca.SX.sym("x", ocp.nx), ca.SX.sym("u", ocp.nu), ca.SX.sym("t"), ca.SX.sym("p", ocp.p.size)
    return ca.Function("node_path", [x, u, t, p], [ca.vertcat(*[c.g(x, u, t, p) for c in ocp.constraints])])


class Transcription:
    """The NLP of an :class:`OptimalControl` problem, built once, solved many times.

    Variables, stage by stage: node state x_k / x_scale, scaled control v_k = u_k / u_scale, the
    scheme's added variables z_k, slacks of the soft constraints; then x_K / x_scale and, for a
    least-violation problem, tau. Constraints, stage by stage: the gap, the scheme's equalities,
    the path constraints at the node, the interior points and the interval's end (which is the
    next node's left limit: the last node needs no block of its own). NLP parameters:
    [p, t_offset]. This is the structure HPIPM's interface detects.
    """

    def __init__(self, ocp: OptimalControl, disc: Discretisation, solver: str, relax: tuple[str, ...], compiled: bool,
                 tol: float, max_iter: int, options: dict[str, Any]) -> None:  # fmt: skip
        if solver == "fatrop" and relax:
            raise ParameterError("relax", relax[0], "FATROP takes the problem's stage structure, which the least-violation rows break")
        self.ocp, self.disc, self.solver, self.relax, self.compiled = ocp, disc, solver, relax, compiled
        nx, nu = ocp.nx, ocp.nu
        grid = ocp.grid
        K = grid.size - 1
        h = np.diff(grid)
        phi, nz, points = _stage_function(ocp, disc)
        if compiled:
            built = compile_functions([phi, interruptible(phi.jacobian)], f"wheelhop_ocp_{disc.name}")
            phi = built["stage"]
        self.K, self.nz, self.points = K, nz, points
        soft = [c for c in ocp.constraints if c.soft is not None]
        if soft and relax:
            raise ParameterError("relax", relax[0], "a least-violation problem takes no soft constraints")
        self.n_soft = sum(c.rows for c in soft)
        ns = nx + nu + nz + self.n_soft
        self.ns = ns
        relaxed = bool(relax)
        nw = ns * K + nx + (1 if relaxed else 0)
        self.nw = nw
        W = ca.MX.sym("w", nw)
        Pn = ca.MX.sym("p", ocp.p.size + 1)
        p, t_off = Pn[: ocp.p.size], Pn[ocp.p.size]
        stages = ca.reshape(W[: ns * K], ns, K)
        D = ca.DM(ocp.x_scale)
        X, V, Z, S = D * stages[:nx, :], stages[nx : nx + nu, :], stages[nx + nu : nx + nu + nz, :], stages[nx + nu + nz :, :]
        x_last = D * W[ns * K : ns * K + nx]
        tau = W[nw - 1] if relaxed else None
        U = ca.repmat(ca.DM(ocp.u_scale), 1, K) * V
        t_nodes = ca.DM(grid[None, :-1]) + t_off
        x_end, eqs, path, r = phi.map(K)(X, U, Z, t_nodes, h[None, :], ca.repmat(p, 1, K))
        gaps = (x_end - ca.horzcat(X[:, 1:], x_last)) / ca.repmat(D, 1, K)
        if solver == "fatrop":
            gaps = -gaps  # FATROP takes the gap as x_{k+1} - F(x_k, u_k)
        # Rows of every stage block: each constraint at each point, scaled; a soft row's slack
        # widens it on both sides.
        stage_rows = _rows([c for _ in range(points) for c in ocp.constraints], soft)
        path_s = path / ca.repmat(ca.DM(stage_rows["scale"]), 1, K)
        g_parts = [gaps, eqs]
        lbg_stage = [np.zeros(nx), np.zeros(nz)]
        ubg_stage = [np.zeros(nx), np.zeros(nz)]
        if self.n_soft:
            Ms = ca.DM(stage_rows["slack_map"])  # (rows, n_soft): which slack relaxes which row
            g_parts += [path_s + Ms @ S, path_s - Ms @ S]
            lbg_stage += [stage_rows["lo"], np.full(path.size1(), -np.inf)]
            ubg_stage += [np.full(path.size1(), np.inf), stage_rows["hi"]]
        else:
            g_parts.append(path_s)
            lbg_stage.append(stage_rows["lo"])
            ubg_stage.append(stage_rows["hi"])
        g = ca.vec(ca.vertcat(*g_parts))
        lbg = np.tile(np.concatenate(lbg_stage), K)
        ubg = np.tile(np.concatenate(ubg_stage), K)
        if relaxed:
            g, lbg, ubg = self._relaxation(g, lbg, ubg, tau, V, stage_rows, K)
        residuals = [ca.vec(ca.repmat(ca.DM(ocp.residual_weights), 1, K) * r * ca.repmat(ca.DM(np.sqrt(h)).T, r.size1(), 1))]
        penalty_l1 = 0.0
        if self.n_soft:
            rho = np.array([[c.soft[0], c.soft[1]] for c in soft for _ in range(c.rows)])  # type: ignore[index]
            residuals.append(ca.vec(ca.repmat(ca.DM(np.sqrt(rho[:, 1])), 1, K) * S))
            penalty_l1 = ca.dot(ca.DM(rho[:, 0]), ca.sum2(S))
        rvec = ca.vertcat(*residuals)
        objective = ca.sumsqr(residuals[0])
        E_hess = None
        if ocp.terminal is not None:
            t_last = grid[-1] + t_off
            objective = objective + ocp.terminal(x_last, t_last, p)
            xs, ts, ps = ca.SX.sym("xs", nx), ca.SX.sym("ts"), ca.SX.sym("ps", ocp.p.size)
            E_hess = interruptible(lambda: ca.Function("E_hess", [xs, ts, ps], [ca.hessian(ocp.terminal(xs, ts, ps), xs)[0]]))(x_last, t_last, p)
        total = objective + ca.sumsqr(ca.vertcat(*residuals[1:])) + penalty_l1 if self.n_soft else objective
        f_nlp = tau + 1e-6 * total if relaxed else total
        self.objective = ca.Function("objective", [W, Pn], [objective])
        self.lbg, self.ubg = lbg, ubg
        opts = self._options(W, Pn, g, rvec, E_hess, relaxed, tol, max_iter)
        opts.update(options)
        with native_stderr_silenced(stdout=True):
            self.nlpsol = interruptible(ca.nlpsol, "ocp", PLUGINS[solver], {"x": W, "p": Pn, "f": f_nlp, "g": g}, opts)

    # -- building --------------------------------------------------------------------------------

    def _relaxation(self, g, lbg, ubg, tau, V, stage_rows, K):  # type: ignore[no-untyped-def]
        """The least-violation form: each relaxed row gets two rows g + tau >= lo and g - tau <= hi
        (in the constraint's scaled units); relaxed control bounds become |v| <= 1 + tau."""
        ocp, nx, nz = self.ocp, self.ocp.nx, self.nz
        stage_flag = np.concatenate([np.zeros(nx + nz), [c.name in self.relax for c in stage_rows["constraint"]]])
        flag = np.tile(stage_flag, K).astype(bool)
        hard = ~flag
        parts = [g[np.nonzero(hard)[0].tolist()]] if hard.any() else []
        lb, ub = [lbg[hard]], [ubg[hard]]
        idx = np.nonzero(flag)[0].tolist()
        if idx:
            gs = g[idx]
            parts += [gs + tau, gs - tau]
            lb += [lbg[flag], np.full(len(idx), -np.inf)]
            ub += [np.full(len(idx), np.inf), ubg[flag]]
        if CONTROL_BOUNDS in self.relax and ocp.u_bounds is not None:
            lo, hi = (np.asarray(b, dtype=float).ravel() / ocp.u_scale for b in ocp.u_bounds)
            v = ca.vec(V)
            parts += [v + tau, v - tau]
            lb += [np.tile(lo, K), np.full(K * ocp.nu, -np.inf)]
            ub += [np.full(K * ocp.nu, np.inf), np.tile(hi, K)]
        return ca.vertcat(*parts), np.concatenate(lb), np.concatenate(ub)

    def _options(self, W, Pn, g, rvec, E_hess, relaxed: bool, tol: float, max_iter: int) -> dict[str, Any]:  # type: ignore[no-untyped-def]
        opts: dict[str, Any] = {"print_time": False, "record_time": True}
        if self.solver == "fatrop":
            # The stage structure given: per stage the state, then the controls, scheme variables
            # and slacks as FATROP's controls; the gap rows first, then the stage's other rows. Not
            # expanded to SX by default: measured, options={"expand": True} solves the rigid road's
            # OCP in 0.13 s against 0.92 s, but at N = 5 expanding the exact Hessian took over 3 GB
            # and minutes.
            K, nx = self.K, self.ocp.nx
            ng = self.lbg.size // K - nx
            opts.update({"structure_detection": "manual", "N": K, "nx": [nx] * (K + 1), "nu": [self.ns - nx] * K + [0], "ng": [ng] * K + [0],
                         "equality": (self.lbg == self.ubg).tolist(),
                         "fatrop": {"print_level": 0, "tol": tol, "max_iter": max_iter}})  # fmt: skip
            return opts
        if self.solver == "ipopt":
            opts["ipopt"] = {"print_level": 0, "sb": "yes", "tol": tol, "max_iter": max_iter, "mu_strategy": "adaptive"}
            return opts
        # Gauss-Newton: 2 J_r' J_r, plus the terminal term's exact Hessian (the energy is quadratic).
        Jr = interruptible(ca.jacobian, rvec, W)
        H = 2.0 * ca.mtimes(Jr.T, Jr)
        if E_hess is not None:
            nx, nw = self.ocp.nx, self.nw
            offset = self.ns * self.K
            H = H + ca.diagcat(ca.MX(offset, offset), E_hess, ca.MX(nw - offset - nx, nw - offset - nx))
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g.numel())
        scale = 1e-6 if relaxed else 1.0
        hess = ca.Function("gauss_newton", [W, Pn, lam_f, lam_g], [lam_f * scale * H], ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])
        opts.update({
            "hess_lag": hess, "qpsol": "piqp", "qpsol_options": {"error_on_fail": False}, "max_iter": max_iter,
            "tol_pr": max(tol, 1e-10), "tol_du": 1e-6, "print_header": False, "print_iteration": False, "print_status": False,
        })  # fmt: skip
        return opts

    # -- solving -------------------------------------------------------------------------------------

    def bounds(self, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of the variables for the initial state ``x0``."""
        ocp, nx, nu, ns, K = self.ocp, self.ocp.nx, self.ocp.nu, self.ns, self.K
        lbx, ubx = np.full(self.nw, -np.inf), np.full(self.nw, np.inf)
        lbx[:nx] = ubx[:nx] = x0 / ocp.x_scale
        if ocp.u_bounds is not None and CONTROL_BOUNDS not in self.relax:
            lo, hi = (np.asarray(b, dtype=float).ravel() / ocp.u_scale for b in ocp.u_bounds)
            for k in range(K):
                lbx[k * ns + nx : k * ns + nx + nu] = lo
                ubx[k * ns + nx : k * ns + nx + nu] = hi
        lbx[[k * ns + nx + nu + self.nz + j for k in range(K) for j in range(self.n_soft)]] = 0.0
        if self.relax:
            lbx[-1] = 0.0
        return lbx, ubx

    def initial(self, X_guess: np.ndarray | None = None, U_guess: np.ndarray | None = None) -> np.ndarray:
        """An initial point from guesses (nx, K+1) and (nu, K) in physical units."""
        w0 = initial_point(self.ocp, self.disc, self.K, self.nz, self.n_soft, X_guess, U_guess)
        return np.append(w0, 0.0) if self.relax else w0

    def run(self, w0: np.ndarray, x0: np.ndarray | None = None, p: np.ndarray | None = None, t_offset: float = 0.0,
            lam_g0: np.ndarray | None = None, lam_x0: np.ndarray | None = None) -> dict[str, Any]:  # fmt: skip
        """One call of the solver from ``w0`` (initial state ``x0``, default the problem's)."""
        ocp = self.ocp
        x0 = ocp.x0 if x0 is None else np.asarray(x0, dtype=float)
        p = ocp.p if p is None else np.asarray(p, dtype=float)
        lbx, ubx = self.bounds(x0)
        args: dict[str, Any] = {"x0": w0, "p": np.append(p, t_offset), "lbx": lbx, "ubx": ubx, "lbg": self.lbg, "ubg": self.ubg}
        if lam_g0 is not None:
            args["lam_g0"] = lam_g0
        if lam_x0 is not None:
            args["lam_x0"] = lam_x0
        started = time.perf_counter()
        with native_stderr_silenced(stdout=True):
            sol = self.nlpsol(**args)
        elapsed = time.perf_counter() - started
        return {
            "w": np.array(sol["x"]).ravel(), "lam_g": np.array(sol["lam_g"]).ravel(), "lam_x": np.array(sol["lam_x"]).ravel(),
            "stats": self.nlpsol.stats(), "elapsed": elapsed, "x0": x0, "p": p, "t_offset": t_offset,
        }  # fmt: skip

    def unpack(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(X (nx, K+1), U (nu, K) in physical units, Z or None) from the variables."""
        ocp, nx, nu, ns, K = self.ocp, self.ocp.nx, self.ocp.nu, self.ns, self.K
        st = w[: ns * K].reshape(K, ns).T
        X = np.column_stack([st[:nx], w[ns * K : ns * K + nx]]) * ocp.x_scale[:, None]
        U = st[nx : nx + nu] * ocp.u_scale[:, None]
        Z = st[nx + nu : nx + nu + self.nz] if self.nz else None
        return X, U, Z

    def solution(self, raw: dict[str, Any], violation_tol: float = 1e-5) -> OCPSolution:
        """The :class:`OCPSolution` of a run, checked.

        Raises
        ------
        InfeasibleError
            If the solver did not succeed, or the solution violates a hard constraint, a bound or
            the dynamics by more than ``violation_tol`` (relative).
        """
        ocp = self.ocp
        X, U, Z = self.unpack(raw["w"])
        if ocp.u_bounds is not None and CONTROL_BOUNDS not in self.relax:
            # The solver relaxes bounds by ~1e-8; the controls handed on are inside them.
            lo, hi = (np.asarray(b, dtype=float).reshape(ocp.nu, 1) for b in ocp.u_bounds)
            U = np.clip(U, lo, hi)
        violations = ocp.violations(self.disc, X, U, raw["p"], raw["t_offset"])
        exempt = set(self.relax) | {c.name for c in ocp.constraints if c.soft is not None}
        checked = {k: v for k, v in violations.items() if k not in exempt}
        stats = raw["stats"]
        status = str(stats.get("return_status", "unknown"))
        solution = OCPSolution(
            t=ocp.grid + raw["t_offset"], X=X, U=U, cost=float(self.objective(raw["w"], np.append(raw["p"], raw["t_offset"]))),
            status=status, iterations=int(stats.get("iter_count", -1)), solve_time=raw["elapsed"],
            max_violation=max(checked.values(), default=0.0), discretisation=self.disc.name, violations=violations,
            timing=_timing(stats, raw["elapsed"]), relaxation=float(raw["w"][-1]) if self.relax else None, Z=Z,
        )  # fmt: skip
        if not bool(stats.get("success")) or solution.max_violation > violation_tol:
            worst = max(checked, key=checked.get) if checked else "none"
            raise InfeasibleError(
                f"{self.solver}: {status} after {solution.iterations} iterations; largest violation {solution.max_violation:.3g} ({worst})"
            )
        return solution


def _rows(constraints: list[PathConstraint], soft: list[PathConstraint]) -> dict[str, Any]:
    """Scales, bounds, slack map and constraint of each scaled path row of a block."""
    scale, lo, hi, owner = [], [], [], []
    n_soft = sum(c.rows for c in soft)
    offsets, offset = {}, 0
    for c in soft:
        offsets[c.name] = offset
        offset += c.rows
    slack_map = []
    for c in constraints:
        for j in range(c.rows):
            scale.append(c.scale)
            lo.append(_column(c.lower, c.rows)[j] / c.scale)
            hi.append(_column(c.upper, c.rows)[j] / c.scale)
            owner.append(c)
            row = np.zeros(n_soft)
            if c.soft is not None:
                row[offsets[c.name] + j] = 1.0
            slack_map.append(row)
    return {"scale": np.array(scale), "lo": np.array(lo), "hi": np.array(hi), "constraint": owner,
            "slack_map": np.array(slack_map).reshape(len(scale), n_soft)}  # fmt: skip


def _column(value: float | np.ndarray, rows: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    return np.full(rows, float(arr)) if arr.ndim == 0 else arr.reshape(rows)


def _timing(stats: dict[str, Any], elapsed: float) -> dict[str, float]:
    """Where the solve's wall time went: function (and derivative) evaluations, the QP or the
    solver's own linear algebra, and the rest."""
    functions = sum(v for k, v in stats.items() if k.startswith("t_wall_nlp_"))
    qp = float(stats.get("t_wall_QP", 0.0))
    return {"functions": float(functions), "qp": qp, "solver": max(elapsed - functions - qp, 0.0), "total": elapsed}
