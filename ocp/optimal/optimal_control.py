"""A small optimal-control layer on CasADi Opti and IPOPT: dynamics, node costs and constraints on a
time grid, transcribed by a swappable :class:`~wheelhop.ocp.optimal.discretisation.Discretisation`.

    minimise   sum_k h_k L(x_k, u_k, t_k) + E(x_K)
    subject to x_0 = x0, the discretised dynamics, u_lo <= u_k <= u_hi,
               g_lo <= g(x_k, u_k, t_k) <= g_hi at every node (node K with u_{K-1}).

Every Function takes a parameter vector p last. A solve reports IPOPT's status, iterations and
time, and the largest violation of the constraints at the solution; an unsuccessful solve raises
:class:`~wheelhop.model.errors.InfeasibleError` rather than returning a violated solution.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from wheelhop.model.errors import InfeasibleError, ParameterError
from wheelhop.ocp.optimal.discretisation import Discretisation, MultipleShooting

_SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


@dataclass(frozen=True)
class PathConstraint:
    """``lower <= g(x, u, t, p) <= upper`` at every node."""

    name: str
    g: ca.Function
    lower: float | np.ndarray
    upper: float | np.ndarray
    scale: float = 1.0  # IPOPT sees g / scale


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
        Objective value.
    status : str
        IPOPT's return status.
    iterations : int
        IPOPT iterations.
    solve_time : float
        Wall time of the solve [s].
    max_violation : float
        Largest violation of a path constraint, a bound or the dynamics at the solution (the
        dynamics measured by re-integrating each interval).
    discretisation : str
        The scheme's name.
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

    def report(self) -> dict[str, Any]:
        """Status, iterations, time and violation, for printing."""
        return {
            "status": self.status,
            "iterations": self.iterations,
            "solve_time_s": self.solve_time,
            "cost": self.cost,
            "max_violation": self.max_violation,
            "discretisation": self.discretisation,
        }


class OptimalControl:
    """An optimal control problem on a fixed time grid.

    Parameters
    ----------
    f : casadi.Function
        ``xdot = f(x, u, t, p)``.
    grid : array (K+1,)
        Node times [s], increasing.
    stage : casadi.Function
        ``L(x, u, t, p)``: the cost rate; the objective weighs node k by its interval h_k.
    x0 : array (nx,)
        Fixed initial state.
    terminal : casadi.Function, optional
        ``E(x, p)`` at the last node.
    u_bounds : (array, array), optional
        Bounds on the controls.
    constraints : list of PathConstraint
        Node constraints.
    p : array, optional
        Value of the parameter vector.
    """

    def __init__(
        self,
        f: ca.Function,
        grid: np.ndarray,
        stage: ca.Function,
        x0: np.ndarray,
        terminal: ca.Function | None = None,
        u_bounds: tuple[np.ndarray, np.ndarray] | None = None,
        constraints: list[PathConstraint] | None = None,
        p: np.ndarray | None = None,
        u_scale: np.ndarray | None = None,
    ) -> None:
        self.f = f
        self.grid = np.asarray(grid, dtype=float)
        if self.grid.ndim != 1 or self.grid.size < 2 or np.any(np.diff(self.grid) <= 0):
            raise ParameterError("grid", self.grid.size, "must be at least two increasing times")
        self.stage = stage
        self.terminal = terminal
        self.x0 = np.asarray(x0, dtype=float)
        self.nx, self.nu = f.size1_in(0), f.size1_in(1)
        self.u_bounds = u_bounds
        self.constraints = list(constraints or [])
        self.p = np.zeros(f.size1_in(3)) if p is None else np.asarray(p, dtype=float)
        # IPOPT works on u / u_scale, so that all variables are of order one.
        self.u_scale = np.ones(self.nu) if u_scale is None else np.asarray(u_scale, dtype=float).reshape(self.nu)

    def solve(
        self,
        discretisation: Discretisation | None = None,
        X_guess: np.ndarray | None = None,
        U_guess: np.ndarray | None = None,
        tol: float = 1e-8,
        max_iter: int = 500,
        violation_tol: float = 1e-5,
    ) -> OCPSolution:
        """Transcribe and solve with IPOPT.

        Raises
        ------
        InfeasibleError
            If IPOPT does not succeed, or the solution violates a constraint (at a node or an
            interior point of the scheme) or the dynamics by more than ``violation_tol``, relative
            to the constraint's scale.
        """
        disc = discretisation or MultipleShooting()
        K = self.grid.size - 1
        h = np.diff(self.grid)
        X_guess = np.repeat(self.x0[:, None], K + 1, axis=1) if X_guess is None else np.asarray(X_guess, dtype=float)
        U_guess = np.zeros((self.nu, K)) if U_guess is None else np.asarray(U_guess, dtype=float).reshape(self.nu, K)
        opti = ca.Opti()
        X = opti.variable(self.nx, K + 1)
        V = opti.variable(self.nu, K)
        U = ca.diag(ca.DM(self.u_scale)) @ V
        P = opti.parameter(self.p.size)
        opti.set_value(P, self.p)
        opti.set_initial(X, X_guess)
        opti.set_initial(V, U_guess / self.u_scale[:, None])
        opti.subject_to(X[:, 0] == self.x0)
        interior = disc.transcribe(opti, self.f, X, U, self.grid, P, X_guess)
        t_nodes = self.grid[None, :-1]
        J = ca.sum2(self.stage.map(K)(X[:, :-1], U, t_nodes, P) * ca.DM(h).T)
        if self.terminal is not None:
            J = J + self.terminal(X[:, -1], P)
        U_all = ca.horzcat(U, U[:, -1])
        for c in self.constraints:
            lo, hi = _row(c.lower, c.g.size1_out(0)) / c.scale, _row(c.upper, c.g.size1_out(0)) / c.scale
            g = c.g.map(K + 1)(X, U_all, self.grid[None, :], P) / c.scale
            opti.subject_to(opti.bounded(ca.repmat(lo, 1, K + 1), g, ca.repmat(hi, 1, K + 1)))
            for Xi, ti in interior:  # between the nodes too
                gi = c.g.map(K)(Xi, U, ti[None, :], P) / c.scale
                opti.subject_to(opti.bounded(ca.repmat(lo, 1, K), gi, ca.repmat(hi, 1, K)))
        if self.u_bounds is not None:
            lo, hi = (np.asarray(b, dtype=float).reshape(self.nu, 1) / self.u_scale[:, None] for b in self.u_bounds)
            opti.subject_to(opti.bounded(ca.repmat(lo, 1, K), V, ca.repmat(hi, 1, K)))
        opti.minimize(J)
        opti.solver(
            "ipopt",
            # Not expanded: the mapped interval Function keeps its derivatives small; expanding the
            # whole NLP to SX made building the Hessian take a minute (measured).
            {"expand": False, "print_time": False, "record_time": True},
            {"print_level": 0, "sb": "yes", "tol": tol, "max_iter": max_iter, "mu_strategy": "adaptive"},
        )
        started = time.perf_counter()
        try:
            sol = opti.solve()
            values = sol.value
            stats = sol.stats()
        except RuntimeError:
            values = opti.debug.value
            stats = opti.stats()
        elapsed = time.perf_counter() - started
        status = str(stats.get("return_status", "unknown"))
        Xs = np.array(values(X)).reshape(self.nx, K + 1)
        Us = np.array(values(U)).reshape(self.nu, K)
        if self.u_bounds is not None:
            # IPOPT relaxes bounds by ~1e-8; the controls handed on are inside them.
            lo, hi = (np.asarray(b, dtype=float).reshape(self.nu, 1) for b in self.u_bounds)
            Us = np.clip(Us, lo, hi)
        violations = self.violations(disc, Xs, Us)
        solution = OCPSolution(
            t=self.grid.copy(),
            X=Xs,
            U=Us,
            cost=float(values(J)),
            status=status,
            iterations=int(stats.get("iter_count", -1)),
            solve_time=elapsed,
            max_violation=max(violations.values(), default=0.0),
            discretisation=disc.name,
            violations=violations,
        )
        if status not in _SUCCESS or solution.max_violation > violation_tol:
            worst = max(violations, key=violations.get) if violations else "none"
            raise InfeasibleError(
                f"IPOPT: {status} after {solution.iterations} iterations; largest violation "
                f"{solution.max_violation:.3g} ({worst})"
            )
        return solution

    def violations(self, disc: Discretisation, X: np.ndarray, U: np.ndarray) -> dict[str, float]:
        """Largest relative violation of each constraint group at a numeric solution."""
        K = self.grid.size - 1
        out: dict[str, float] = {}
        F = disc.transition(self.f).map(K)
        x_next = np.array(F(X[:, :-1], U, self.grid[None, :-1], np.diff(self.grid)[None, :], self.p))
        scale = np.maximum(np.abs(X[:, 1:]).max(axis=1, keepdims=True), 1e-12)
        out["dynamics"] = float(np.max(np.abs(x_next - X[:, 1:]) / scale))
        out["initial state"] = float(np.max(np.abs(X[:, 0] - self.x0)))
        U_all = np.column_stack([U, U[:, -1]])
        interior = disc.interior_states(self.f, X, U, self.grid, self.p)
        for c in self.constraints:
            g = np.array(c.g.map(K + 1)(X, U_all, self.grid[None, :], self.p))
            for Xi, ti in interior:
                g = np.column_stack([g, np.array(c.g.map(K)(Xi, U, ti[None, :], self.p))])
            lo, hi = _row(c.lower, g.shape[0]), _row(c.upper, g.shape[0])
            excess = np.maximum(lo - g, 0.0) + np.maximum(g - hi, 0.0)
            out[c.name] = float(np.max(excess)) / c.scale
        if self.u_bounds is not None:
            lo, hi = (np.asarray(b, dtype=float).reshape(self.nu, 1) for b in self.u_bounds)
            span = np.maximum(hi - lo, 1e-12)
            out["control bounds"] = float(np.max((np.maximum(lo - U, 0) + np.maximum(U - hi, 0)) / span))
        return out


def _row(value: float | np.ndarray, rows: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    return np.full((rows, 1), float(arr)) if arr.ndim == 0 else arr.reshape(rows, 1)
