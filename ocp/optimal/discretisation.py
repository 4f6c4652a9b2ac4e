"""Discretisations of an optimal control problem, as swappable objects (in the manner of rockit).

Each turns the dynamics xdot = f(x, u, t, p) on a time grid into equality constraints of a CasADi
``Opti`` problem, with piecewise-constant controls. Both keep the node states X[:, k] at the grid
times, so costs and path constraints are written once, on the nodes.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import casadi as ca
import numpy as np

from wheelhop.model.errors import ParameterError
from wheelhop.model.solvers.rk4 import rk4

# Stage times at an interval's ends are taken this far [s] inside it (see MultipleShooting).
_INSET = 1e-9


class Discretisation(ABC):
    """Turns continuous dynamics into the constraints of an Opti problem."""

    name: str = "discretisation"

    @abstractmethod
    def transcribe(
        self, opti: ca.Opti, f: ca.Function, X: ca.MX, U: ca.MX, grid: np.ndarray, P: ca.MX, X_guess: np.ndarray
    ) -> list[tuple[ca.MX, np.ndarray]]:
        """Add the dynamics between the node states X (nx, K+1) under controls U (nu, K); X_guess
        (nx, K+1) initialises any variables the scheme adds.

        Returns the scheme's interior points, as (states (nx, K), times (K,)) pairs, one pair per
        interior point of an interval, so that path constraints can hold between the nodes too.
        """

    @abstractmethod
    def transition(self, f: ca.Function) -> ca.Function:
        """``x_next = F(x, u, t, h, p)``: the state after one interval, as this scheme computes it."""

    def interior_states(self, f: ca.Function, X: np.ndarray, U: np.ndarray, grid: np.ndarray, p: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """The interior points of a numeric solution, recomputed from its nodes (for checks)."""
        return []


@dataclass(frozen=True)
class MultipleShooting(Discretisation):
    """Direct multiple shooting with ``substeps`` classical RK4 steps per interval; path
    constraints also hold at the substep points."""

    substeps: int = 2
    name: str = "multiple-shooting"

    def __post_init__(self) -> None:
        if isinstance(self.substeps, bool) or not isinstance(self.substeps, int) or self.substeps < 1:
            raise ParameterError("substeps", self.substeps, "must be an integer >= 1")

    def transition(self, f: ca.Function) -> ca.Function:
        return self._rk4(f, all_points=False)

    def _rk4(self, f: ca.Function, all_points: bool) -> ca.Function:
        nx, nu, npar = f.size1_in(0), f.size1_in(1), f.size1_in(3)
        x, u, t, h, p = ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("t"), ca.SX.sym("h"), ca.SX.sym("p", npar)
        # The interval's ends are evaluated just inside it: a kink of the road at a node then
        # never contributes its far side.
        rate = lambda xk, tk: (f(xk, u, tk, p), ca.SX(0, 1))  # noqa: E731
        points, _ = rk4(rate, x, t, h, self.substeps, inset=_INSET)
        return ca.Function("rk4_interval", [x, u, t, h, p], points if all_points else [points[-1]])

    def transcribe(
        self, opti: ca.Opti, f: ca.Function, X: ca.MX, U: ca.MX, grid: np.ndarray, P: ca.MX, X_guess: np.ndarray
    ) -> list[tuple[ca.MX, np.ndarray]]:
        K = grid.size - 1
        h = np.diff(grid)
        outs = self._substeps(f).map(K)(X[:, :-1], U, grid[None, :-1], h[None, :], P)
        outs = outs if isinstance(outs, (list, tuple)) else [outs]
        opti.subject_to(outs[-1] == X[:, 1:])
        return [(outs[j], grid[:-1] + (j + 1) * h / self.substeps) for j in range(self.substeps - 1)]

    def interior_states(self, f: ca.Function, X: np.ndarray, U: np.ndarray, grid: np.ndarray, p: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        K = grid.size - 1
        h = np.diff(grid)
        outs = self._substeps(f).map(K)(X[:, :-1], U, grid[None, :-1], h[None, :], p)
        outs = outs if isinstance(outs, (list, tuple)) else [outs]
        return [(np.array(outs[j]), grid[:-1] + (j + 1) * h / self.substeps) for j in range(self.substeps - 1)]

    def _substeps(self, f: ca.Function) -> ca.Function:
        """The states after each RK4 substep of an interval (the last is the interval's end)."""
        return self._rk4(f, all_points=True)


@dataclass(frozen=True)
class Collocation(Discretisation):
    """Direct collocation with Lagrange polynomials of ``degree`` on Radau or Legendre points."""

    degree: int = 3
    scheme: str = "radau"
    name: str = "collocation"

    def __post_init__(self) -> None:
        if isinstance(self.degree, bool) or not isinstance(self.degree, int) or not 1 <= self.degree <= 9:
            raise ParameterError("degree", self.degree, "must be an integer from 1 to 9")
        if self.scheme not in ("radau", "legendre"):
            raise ParameterError("scheme", self.scheme, "must be 'radau' or 'legendre'")

    def _coefficients(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Collocation points tau, derivative matrix C (d+1, d+1) and end weights D (d+1,)."""
        d = self.degree
        tau = np.append(0.0, ca.collocation_points(d, self.scheme))
        C = np.zeros((d + 1, d + 1))
        D = np.zeros(d + 1)
        for j in range(d + 1):
            basis = np.poly1d([1.0])
            for r in range(d + 1):
                if r != j:
                    basis *= np.poly1d([1.0, -tau[r]]) / (tau[j] - tau[r])
            D[j] = basis(1.0)
            derivative = np.polyder(basis)
            for r in range(d + 1):
                C[j, r] = derivative(tau[r])
        return tau, C, D

    def transition(self, f: ca.Function) -> ca.Function:
        """One interval solved by Newton's method on the collocation equations (for replays and
        tests; inside the OCP the equations are constraints)."""
        nx, nu, npar = f.size1_in(0), f.size1_in(1), f.size1_in(3)
        tau, C, D = self._coefficients()
        d = self.degree
        x, u, t, h, p = ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("t"), ca.SX.sym("h"), ca.SX.sym("p", npar)
        Z = ca.SX.sym("Z", nx, d)
        cols = [x] + [Z[:, j] for j in range(d)]
        eqs = []
        for r in range(1, d + 1):
            slope = sum(C[j, r] * cols[j] for j in range(d + 1))
            eqs.append(slope - h * f(cols[r], u, t + tau[r] * h - (_INSET if r == d and tau[r] == 1.0 else 0.0), p))
        G = ca.Function("G", [ca.vec(Z), x, u, t, h, p], [ca.vertcat(*eqs)])
        solve = ca.rootfinder("collocation_newton", "newton", G, {"abstol": 1e-13, "max_iter": 50})
        Zs = ca.reshape(solve(ca.repmat(x, d, 1), x, u, t, h, p), nx, d)
        x_end = D[0] * x + sum(D[j + 1] * Zs[:, j] for j in range(d))
        return ca.Function("collocation_interval", [x, u, t, h, p], [x_end])

    def transcribe(
        self, opti: ca.Opti, f: ca.Function, X: ca.MX, U: ca.MX, grid: np.ndarray, P: ca.MX, X_guess: np.ndarray
    ) -> list[tuple[ca.MX, np.ndarray]]:
        tau, C, D = self._coefficients()
        d = self.degree
        nx = X.shape[0]
        K = grid.size - 1
        h = np.diff(grid)
        Xc = opti.variable(nx * d, K)
        # Initial guess: interpolate the node guess to the collocation points.
        opti.set_initial(Xc, np.vstack([X_guess[:, :-1] + tau[j] * np.diff(X_guess, axis=1) for j in range(1, d + 1)]))
        cols = [X[:, :-1]] + [Xc[j * nx : (j + 1) * nx, :] for j in range(d)]
        fm = f.map(K)
        for r in range(1, d + 1):
            slope = sum(C[j, r] * cols[j] for j in range(d + 1))
            inset = _INSET if (r == d and tau[r] == 1.0) else 0.0
            rate = fm(cols[r], U, grid[None, :-1] + tau[r] * h[None, :] - inset, P)
            opti.subject_to(slope == rate * ca.repmat(ca.DM(h).T, nx, 1))
        opti.subject_to(X[:, 1:] == sum(D[j] * cols[j] for j in range(d + 1)))
        return [(cols[j], grid[:-1] + tau[j] * h) for j in range(1, d + 1) if tau[j] < 1.0]
