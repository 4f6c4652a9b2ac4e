"""The nonlinear MPC: the real-time iteration against the LQR, against the preview LQR, and its
constraints on the hybrid simulator."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
import scipy.linalg

from wheelhop.model import Parameters, Scenario, Structure, simulate
from wheelhop.model.physics.roads import CosineBump
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.baselines import PreviewLQR
from wheelhop.ocp.controllers.nmpc import NMPC, RecedingHorizon
from wheelhop.ocp.optimal.discretisation import MultipleShooting
from wheelhop.ocp.optimal.optimal_control import OptimalControl
from wheelhop.ocp.optimal.preview import solve_full_preview
from wheelhop.ocp.settings import ControlLimits

A = np.array([[0.0, 1.0, 0.0, 0.0], [-40.0, -0.8, 40.0, 0.8], [0.0, 0.0, 0.0, 1.0], [130.0, 2.6, -1700.0, -4.0]])
B = np.array([0.0, -0.002, 0.0, 0.006])
RIGID = Structure(N=0)


def cost(result) -> float:
    rate = result.body_acc**2 + 1e-8 * result.u**2 + 1e-9 * (result.Q - result.params.static_load) ** 2
    return float(np.trapezoid(rate, result.t))


def test_real_time_iteration_on_a_linear_model_is_the_lqr() -> None:
    """On a linear model with the cost-to-go of the discrete Riccati equation as terminal cost,
    every horizon length gives the infinite-horizon LQR: one SQP step (one QP, solved to HPIPM's
    residual tolerance 1e-10) per sample returns -K x, with K from scipy's DARE of the scheme's own
    discrete map and quadrature."""
    h, H = 0.01, 30
    Q, R = np.diag([10.0, 1.0, 50.0, 0.1]), 1e-6
    x, u, t, p = ca.SX.sym("x", 4), ca.SX.sym("u"), ca.SX.sym("t"), ca.SX.sym("p")
    f = ca.Function("f", [x, u, t, p], [ca.DM(A) @ x + ca.DM(B) * u])
    disc = MultipleShooting(substeps=1)
    F = disc.transition(f)
    Phi = np.array(ca.Function("J", [x, u], [ca.jacobian(F(x, u, 0, h, 0), x)])(np.zeros(4), 0.0))
    Gam = np.array(ca.Function("J", [x, u], [ca.jacobian(F(x, u, 0, h, 0), u)])(np.zeros(4), 0.0))
    P = scipy.linalg.solve_discrete_are(Phi, Gam, h * Q, np.array([[h * R]]))
    K = np.linalg.solve(h * R + Gam.T @ P @ Gam, Gam.T @ P @ Phi).ravel()
    residual = ca.Function("r", [x, u, t, p], [ca.vertcat(ca.DM(np.sqrt(np.diag(Q))) * x, math.sqrt(R) * u)])
    terminal = ca.Function("E", [x, t, p], [ca.bilin(ca.DM(P), x, x)])
    ocp = OptimalControl(f, h * np.arange(H + 1), residual, np.zeros(4), terminal=terminal, p=np.zeros(1))
    mpc = RecedingHorizon(ocp, disc, iterations=1, compiled=False, qp_tolerance=1e-10)
    for x0 in (np.array([0.05, 0.0, -0.02, 0.3]), np.array([-0.01, 0.2, 0.004, -0.1])):
        mpc.reset()
        assert float(mpc.step(x0, 0.0)[0]) == pytest.approx(-float(K @ x0), rel=1e-6, abs=1e-6 * abs(float(K @ x0)))


@pytest.fixture(scope="module")
def small_bump() -> Scenario:
    return Scenario(tmax=2.0).with_values(hE=0.03)


def test_nmpc_with_no_active_constraint_is_not_worse_than_preview_lqr(paper: Parameters, small_bump: Scenario) -> None:
    """A 3 cm bump on the rigid road with wide limits: no constraint is active, and the NMPC (the
    nonlinear model, the same preview and cost) is at least as good as the preview LQR."""
    wide = ControlLimits(u_max=1e5, travel_max=1.0, Q_min=0.0)
    nmpc = NMPC(ControlCase.build(paper, small_bump, RIGID, wide))
    with_nmpc = simulate(paper, small_bump, structure=RIGID, actuator=nmpc)
    with_lqr = simulate(paper, small_bump, structure=RIGID, actuator=PreviewLQR(ControlCase.build(paper, small_bump, RIGID, wide)))
    assert nmpc.horizon.stats.summary()["soft_violation_samples"] == 0
    assert cost(with_nmpc) <= cost(with_lqr) * (1 + 1e-3)


def test_nmpc_holds_the_limits_where_the_ocp_shows_they_can_be(paper: Parameters) -> None:
    """A smooth 8 cm bump at 15 km/h with 5 kN and +-5 cm: the full-preview OCP keeps contact
    within the limits, and so does the closed-loop NMPC on the hybrid simulator (within the
    QP's tolerance), close to the OCP's cost."""
    scenario = Scenario(road=CosineBump(1.0, 0.08, start=2.0), tmax=1.5)
    limits = ControlLimits(u_max=5000.0, travel_max=0.05)
    ocp = solve_full_preview(ControlCase.build(paper, scenario, RIGID, limits), hybrid="never")
    assert ocp.replay.t_lc == 0.0
    unconstrained = simulate(paper, scenario, structure=RIGID, actuator=PreviewLQR(ControlCase.build(paper, scenario, RIGID, limits)))
    assert unconstrained.travel_max > 1.1 * limits.travel_max  # the limits bind
    nmpc = NMPC(ControlCase.build(paper, scenario, RIGID, limits))
    result = simulate(paper, scenario, structure=RIGID, actuator=nmpc)
    assert result.t_lc == 0.0 and result.Q_min >= limits.Q_min * 0.99
    assert result.travel_max <= limits.travel_max * 1.01
    assert cost(result) <= 1.15 * cost(ocp.replay)
