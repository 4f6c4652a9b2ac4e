"""The optimal-control layer: LQ equivalence with a Riccati recursion, convergence orders of the
discretisations, and clear failures for infeasible problems."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
import scipy.linalg

from wheelhop.model.errors import InfeasibleError, ParameterError
from wheelhop.ocp.optimal.discretisation import Collocation, MultipleShooting
from wheelhop.ocp.optimal.optimal_control import FreeTime, OptimalControl, PathConstraint

A = np.array([[0.0, 1.0, 0.0, 0.0], [-40.0, -0.8, 40.0, 0.8], [0.0, 0.0, 0.0, 1.0], [130.0, 2.6, -1700.0, -4.0]])
B = np.array([0.0, -0.002, 0.0, 0.006])


def linear_ocp(h: float = 0.01, K: int = 60, u_bounds=None) -> tuple[OptimalControl, np.ndarray, np.ndarray, np.ndarray]:
    x, u, t, p = ca.SX.sym("x", 4), ca.SX.sym("u"), ca.SX.sym("t"), ca.SX.sym("p")
    Q = np.diag([10.0, 1.0, 50.0, 0.1])
    R = np.array([[1e-6]])
    Qf = 5.0 * Q
    f = ca.Function("f", [x, u, t, p], [ca.DM(A) @ x + ca.DM(B) * u])
    residual = ca.Function("r", [x, u, t, p], [ca.vertcat(ca.DM(np.sqrt(np.diag(Q))) * x, np.sqrt(R[0, 0]) * u)])
    terminal = ca.Function("E", [x, t, p], [ca.bilin(ca.DM(Qf), x, x)])
    x0 = np.array([0.05, 0.0, -0.02, 0.3])
    ocp = OptimalControl(f, h * np.arange(K + 1), residual, x0, terminal=terminal, u_bounds=u_bounds, p=np.zeros(1))
    return ocp, Q, R, Qf


def riccati_lq(h: float, K: int, Q: np.ndarray, R: np.ndarray, Qf: np.ndarray, x0: np.ndarray) -> tuple[np.ndarray, float]:
    """Finite-horizon discrete LQ by the backward Riccati recursion, for the RK4 map of the linear
    ODE with the control held: Phi = sum (hA)^j / j!, j <= 4, Gamma = h sum (hA)^j / (j+1)!, j <= 3."""
    M = h * A
    Phi = sum(np.linalg.matrix_power(M, j) / math.factorial(j) for j in range(5))
    Gamma = h * sum(np.linalg.matrix_power(M, j) / math.factorial(j + 1) for j in range(4)) @ B[:, None]
    P = Qf.copy()
    gains = []
    for _ in range(K):
        Kk = np.linalg.solve(h * R + Gamma.T @ P @ Gamma, Gamma.T @ P @ Phi)
        P = h * Q + Phi.T @ P @ Phi - Phi.T @ P @ Gamma @ Kk
        gains.append(Kk)
    gains.reverse()
    x, U, cost = x0.copy(), [], 0.0
    for Kk in gains:
        u = float((-Kk @ x)[0])
        cost += h * (x @ Q @ x + R[0, 0] * u * u)
        U.append(u)
        x = Phi @ x + Gamma.ravel() * u
    return np.array(U), cost + x @ Qf @ x


def test_unconstrained_linear_ocp_equals_riccati() -> None:
    h, K = 0.01, 60
    ocp, Q, R, Qf = linear_ocp(h, K)
    U, cost = riccati_lq(h, K, Q, R, Qf, ocp.x0)
    for solver in ("sqp", "ipopt"):
        sol = ocp.solve(MultipleShooting(substeps=1), tol=1e-10, solver=solver)
        np.testing.assert_allclose(sol.U[0], U, rtol=1e-6, atol=1e-6 * np.abs(U).max())
        assert sol.cost == pytest.approx(cost, rel=1e-6)
        assert sol.iterations >= 1 and sol.solve_time > 0


@pytest.mark.parametrize("disc,order", [(MultipleShooting(substeps=1), 4), (Collocation(3, "radau"), 5), (Collocation(2, "legendre"), 4)])
def test_discretisation_convergence_order(disc, order: int) -> None:
    """Global error at T = 0.4 s of the scheme's interval map on x' = A x + B u (u constant)
    against the matrix exponential, for h halving: the observed order is the scheme's."""
    x, u, t, p = ca.SX.sym("x", 4), ca.SX.sym("u"), ca.SX.sym("t"), ca.SX.sym("p")
    F = disc.transition(ca.Function("f", [x, u, t, p], [ca.DM(A) @ x + ca.DM(B) * u]))
    x0 = np.array([0.05, 0.0, -0.02, 0.3])
    T, uc = 0.4, 200.0
    E = scipy.linalg.expm(np.block([[A, B[:, None]], [np.zeros((1, 5))]]) * T)
    exact = E[:4, :4] @ x0 + E[:4, 4] * uc
    errors, hs = [], [0.04, 0.02, 0.01]
    for h in hs:
        xk = x0
        for k in range(int(round(T / h))):
            xk = np.array(F(xk, uc, k * h, h, 0.0)).ravel()
        errors.append(np.abs(xk - exact).max())
    observed = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    assert observed == pytest.approx(order, abs=0.35)


def test_collocation_solves_the_same_problem() -> None:
    """On a fine grid the collocation and shooting optima agree (they converge to one continuous
    problem)."""
    ocp, *_ = linear_ocp(0.005, 120)
    a = ocp.solve(MultipleShooting(2), tol=1e-10)
    b = ocp.solve(Collocation(3), tol=1e-10)
    assert b.cost == pytest.approx(a.cost, rel=1e-4)


def test_bounds_hold_at_every_node() -> None:
    ocp, *_ = linear_ocp(u_bounds=(np.array([-40.0]), np.array([40.0])))
    sol = ocp.solve()
    assert np.abs(sol.U).max() <= 40.0 * (1 + 1e-7)
    assert sol.violations["control bounds"] <= 1e-7


def test_infeasible_is_an_error_not_a_solution() -> None:
    ocp, *_ = linear_ocp()
    x, u, t, p = ca.SX.sym("x", 4), ca.SX.sym("u"), ca.SX.sym("t"), ca.SX.sym("p")
    # x0[0] = 0.05, but ask for |x[0]| <= 0.01 everywhere, the initial node included
    ocp.constraints.append(PathConstraint("x0 small", ca.Function("g", [x, u, t, p], [x[0]]), -0.01, 0.01))
    with pytest.raises(InfeasibleError, match=r"sqp: \w+ after \d+ iterations; largest violation"):
        ocp.solve()


def test_bad_grid_and_scheme() -> None:
    x, u, t, p = ca.SX.sym("x"), ca.SX.sym("u"), ca.SX.sym("t"), ca.SX.sym("p")
    f = ca.Function("f", [x, u, t, p], [u])
    with pytest.raises(ParameterError, match="grid"):
        OptimalControl(f, np.array([0.0, 0.0]), f, np.zeros(1))
    with pytest.raises(ParameterError, match="substeps = 0: must be an integer >= 1"):
        MultipleShooting(0)
    with pytest.raises(ParameterError, match="scheme = 'gauss': must be 'radau' or 'legendre'"):
        Collocation(3, "gauss")


def test_stages_with_a_free_switching_time_reach_the_closed_form() -> None:
    """x' = u from x = 0, cost integral u^2: the first stage must end at x = 1 at a free time T1,
    the second (u^2 still paid, its own dynamics x' = 2u) lasts to t = 2 and at least 0.5 s. The
    optimum holds u = 1 / T1 over the first stage (cost 1 / T1) and u = 0 after, so T1 takes the
    latest time, 1.5 s: cost 2/3. RK4 is exact here (piecewise constant u, linear x), so the
    solver's tolerance is the test's. With the switch fixed at 1 s the cost is 1."""
    x, u, t, p = ca.SX.sym("x"), ca.SX.sym("u"), ca.SX.sym("t"), ca.SX.sym("p")
    f = ca.Function("f", [x, u, t, p], [u])
    fast = ca.Function("f2", [x, u, t, p], [2 * u])
    residual = ca.Function("r", [x, u, t, p], [u])
    arrive = PathConstraint("arrive", ca.Function("arrive", [x, u, t, p], [x - 1.0]), 0.0, 0.0)
    results = {}
    for end in (FreeTime(1.0), 1.0):
        ocp = OptimalControl(f, [0.0], residual, np.zeros(1), u_bounds=(np.array([-10.0]), np.array([10.0])), p=np.zeros(1))
        ocp.stage(4, end, end_constraints=[arrive])
        ocp.stage(2, 2.0, f=fast, min_duration=0.5)
        guess = [(np.linspace(0, 1, 5), np.zeros((1, 5)), np.zeros((1, 4))), (np.linspace(1, 2, 3), np.zeros((1, 3)), np.zeros((1, 2)))]
        results[isinstance(end, FreeTime)] = ocp.solve_stages(guess)
    free, fixed = results[True], results[False]
    assert free.stage_ends == pytest.approx([1.5, 2.0], abs=1e-6)
    assert free.cost == pytest.approx(2.0 / 3.0, rel=1e-6) and fixed.cost == pytest.approx(1.0, rel=1e-6)
    np.testing.assert_allclose(free.U[0, :4], 1.0 / 1.5, rtol=1e-6)
    np.testing.assert_allclose(free.U[0, 4:], 0.0, atol=1e-6)
    assert free.t.size == 7 and free.X[0, 4] == pytest.approx(1.0, abs=1e-8) and free.max_violation <= 1e-8
    with pytest.raises(ParameterError, match="solve_stages"):
        ocp.transcribe()
