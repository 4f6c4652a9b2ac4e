"""Discretisations of an optimal control problem, as swappable objects (in the manner of rockit).

Each turns the dynamics xdot = f(x, u, t, p) over one interval [t, t + h] with the control held
into the interval's end state, the equality constraints of any variables it adds (collocation
states) and the interior points where path constraints must hold too. The OCP layer
(:mod:`wheelhop.ocp.optimal.optimal_control`) maps the scheme's interval over the grid; the node
states X[:, k] sit at the grid times, so costs and path constraints are written once, on the nodes.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.native import interruptible
from wheelhop.model.solvers.rk4 import rk4

# Stage times at an interval's ends are taken this far [s] inside it, so that a kink of the road
# at a node never contributes its far side.
_INSET = 1e-9


@dataclass(frozen=True)
class Interval:
    """One interval of a scheme, symbolic: the end state, the equalities on the added variables z,
    and the interior points (state, time) where path constraints must also hold."""

    x_end: ca.SX
    equalities: ca.SX
    interior: list[tuple[ca.SX, ca.SX]]


class Discretisation(ABC):
    """Turns continuous dynamics into the constraints of one interval."""

    name: str = "discretisation"

    def extra_variables(self, nx: int) -> int:
        """Number of variables the scheme adds per interval (e.g. collocation states)."""
        return 0

    @abstractmethod
    def interval(self, f: ca.Function, x: ca.SX, u: ca.SX, z: ca.SX, t: ca.SX, h: ca.SX, p: ca.SX) -> Interval:
        """The interval [t, t + h] from node state x with control u held, added variables z."""

    def guess(self, x_start: np.ndarray, x_end: np.ndarray) -> np.ndarray:
        """An initial guess of the added variables of an interval, from its end states (nz,)."""
        return np.zeros(0)

    @abstractmethod
    def transition(self, f: ca.Function) -> ca.Function:
        """``x_next = F(x, u, t, h, p)``: the state after one interval, as this scheme computes it."""


@dataclass(frozen=True)
class MultipleShooting(Discretisation):
    """Direct multiple shooting with ``substeps`` classical RK4 steps per interval; path
    constraints also hold at the substep points. Three substeps by default: with two, at
    20 km/h the replay of the contact-keeping optimum lost contact for 1.3 ms between two check
    points (the tyre force's prediction error there was 140 N against a 500 N margin)."""

    substeps: int = 3
    name: str = "multiple-shooting"

    def __post_init__(self) -> None:
        if isinstance(self.substeps, bool) or not isinstance(self.substeps, int) or self.substeps < 1:
            raise ParameterError("substeps", self.substeps, "must be an integer >= 1")

    def interval(self, f: ca.Function, x: ca.SX, u: ca.SX, z: ca.SX, t: ca.SX, h: ca.SX, p: ca.SX) -> Interval:
        rate = lambda xk, tk: (f(xk, u, tk, p), ca.SX(0, 1))  # noqa: E731
        points, _ = rk4(rate, x, t, h, self.substeps, inset=_INSET)
        interior = [(points[j], t + (j + 1) * h / self.substeps) for j in range(self.substeps - 1)]
        return Interval(points[-1], ca.SX(0, 1), interior)

    def transition(self, f: ca.Function) -> ca.Function:
        nx, nu, npar = f.size1_in(0), f.size1_in(1), f.size1_in(3)
        x, u, t, h, p = ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("t"), ca.SX.sym("h"), ca.SX.sym("p", npar)
        return ca.Function("rk4_interval", [x, u, t, h, p], [self.interval(f, x, u, ca.SX(0, 1), t, h, p).x_end])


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

    @checked()
    def extra_variables(self, nx: int) -> int:
        return nx * self.degree

    @checked()
    def interval(self, f: ca.Function, x: ca.SX, u: ca.SX, z: ca.SX, t: ca.SX, h: ca.SX, p: ca.SX) -> Interval:
        tau, C, D = self._coefficients()
        d, nx = self.degree, x.numel()
        cols = [x] + [z[j * nx : (j + 1) * nx] for j in range(d)]
        eqs = []
        for r in range(1, d + 1):
            slope = sum(C[j, r] * cols[j] for j in range(d + 1))
            inset = _INSET if (r == d and tau[r] == 1.0) else 0.0
            eqs.append(slope - h * f(cols[r], u, t + tau[r] * h - inset, p))
        x_end = sum(D[j] * cols[j] for j in range(d + 1))
        interior = [(cols[j], t + tau[j] * h) for j in range(1, d + 1) if tau[j] < 1.0]
        return Interval(x_end, ca.vertcat(*eqs), interior)

    @checked()
    def guess(self, x_start: np.ndarray, x_end: np.ndarray) -> np.ndarray:
        tau, _, _ = self._coefficients()
        return np.concatenate([x_start + tau[j] * (x_end - x_start) for j in range(1, self.degree + 1)])

    @checked()
    def transition(self, f: ca.Function) -> ca.Function:
        """One interval solved by Newton's method on the collocation equations (for replays and
        tests; inside the OCP the equations are constraints)."""
        nx, nu, npar = f.size1_in(0), f.size1_in(1), f.size1_in(3)
        x, u, t, h, p = ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("t"), ca.SX.sym("h"), ca.SX.sym("p", npar)
        z = ca.SX.sym("z", nx * self.degree)
        step = self.interval(f, x, u, z, t, h, p)
        G = ca.Function("G", [z, x, u, t, h, p], [step.equalities])
        solve = interruptible(ca.rootfinder, "collocation_newton", "newton", G, {"abstol": 1e-13, "max_iter": 50})
        zs = solve(ca.repmat(x, self.degree, 1), x, u, t, h, p)
        x_end = ca.Function("x_end", [z, x, u, t, h, p], [step.x_end])(zs, x, u, t, h, p)
        return ca.Function("collocation_interval", [x, u, t, h, p], [x_end])
