"""Baseline and closed-loop controllers: skyhook, LQR, preview LQR (Tomizuka), MPC."""

from __future__ import annotations

import control
import numpy as np
import pytest

from wheelhop.model import Parameters, Scenario, Structure, simulate
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.baselines import LQR, PreviewLQR, Skyhook, output_cost
from wheelhop.ocp.controllers.linear_model import relative_model
from wheelhop.ocp.controllers.mpc import MPC
from wheelhop.ocp.settings import ControllerSettings, ControlLimits, ControlWeights

RIGID = Structure(N=0)


def control_cost(result, weights: ControlWeights) -> float:
    """integral (acc^2 + w_u u^2 + w_Q (Q - Q0)^2) dt over the run, from the output points."""
    rate = result.body_acc**2 + weights.w_u * result.u**2 + weights.w_Q * (result.Q - result.params.static_load) ** 2
    return float(np.trapezoid(rate, result.t))


@pytest.fixture(scope="module")
def small_bump(paper: Parameters):
    """A 3 cm bump on the rigid road, which the linear controllers can cross in contact."""
    return paper, Scenario(tmax=2.5).with_values(hE=0.03)


def test_relative_model_is_stable_and_removes_the_road_integrator(paper: Parameters) -> None:
    m = relative_model(paper)
    assert np.linalg.eigvals(m.A).real.max() < 0
    # A constant road height is an equilibrium shift: x_rel of the shifted static state is zero.
    x = m.x0 + 0.07 * m.shift
    np.testing.assert_allclose(m.relative_state(x, 0.07), 0.0, atol=1e-15)


def test_preview_lqr_without_preview_is_dlqr(paper: Parameters) -> None:
    settings = ControllerSettings()
    weights = ControlWeights()
    c = PreviewLQR(ControlCase.build(paper, weights=weights, settings=settings), preview=0.0)
    m = relative_model(paper)
    Ad, Bu, _ = m.sampled(settings.sample_time)
    Cz, Dz, _ = output_cost(m, weights)
    K, _, _ = control.dlqr(Ad, Bu[:, None], Cz.T @ Cz, np.array([[Dz @ Dz + weights.w_u]]), (Cz.T @ Dz)[:, None])
    np.testing.assert_allclose(c.Kx, np.asarray(K).ravel(), rtol=1e-8)
    assert c.Kw.size == 0


def test_preview_helps(small_bump) -> None:
    params, road = small_bump
    weights = ControlWeights()
    case = ControlCase.build(params, road, RIGID)
    without = simulate(params, road, structure=RIGID, actuator=PreviewLQR(case, preview=0.0))
    with_preview = simulate(params, road, structure=RIGID, actuator=PreviewLQR(case, preview=0.5))
    assert control_cost(with_preview, weights) < 0.8 * control_cost(without, weights)
    c = PreviewLQR(case, preview=0.5)
    assert abs(c.Kw[-1]) < 0.25 * np.abs(c.Kw).max()  # the far preview matters less


def test_lqr_is_continuous_lqr(small_bump) -> None:
    params, road = small_bump
    c = LQR(ControlCase.build(params, road, RIGID))
    m = relative_model(params, RIGID)
    closed = m.A - np.outer(m.B_u, c.K)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(closed)), np.sort_complex(np.asarray(c.poles)), rtol=1e-8)
    assert np.linalg.eigvals(closed).real.max() < 0
    # The gain against python-control's LQR on the same weights (the controller no longer imports it).
    Cz, Dz, _ = output_cost(m, ControlWeights())
    K_ref, _, _ = control.lqr(m.A, m.B_u[:, None], Cz.T @ Cz, np.array([[Dz @ Dz + ControlWeights().w_u]]), (Cz.T @ Dz)[:, None])
    np.testing.assert_allclose(c.K, np.asarray(K_ref).ravel(), rtol=1e-9, atol=1e-12 * np.abs(c.K).max())


def test_skyhook_damps_the_body(small_bump) -> None:
    params, road = small_bump
    passive = simulate(params, road, structure=RIGID)
    sky = simulate(params, road, structure=RIGID, actuator=Skyhook(ControlCase.build(params, road, RIGID)))
    assert sky.rms("acc", 1.0) < 0.5 * passive.rms("acc", 1.0)  # the ringing after the bump


def test_mpc_respects_limits_on_a_small_bump(small_bump) -> None:
    params, road = small_bump
    limits = ControlLimits(u_max=3000.0, travel_max=0.03)
    mpc = MPC(ControlCase.build(params, road, RIGID, limits))
    result = simulate(params, road, structure=RIGID, actuator=mpc)
    assert np.abs(result.u).max() <= limits.u_max
    assert result.travel_max <= limits.travel_max + 2e-3  # linear model, nonlinear plant
    assert result.t_lc == 0.0
    assert np.median(mpc.stats.solve_times) < 0.05 and mpc.stats.failures == 0


def test_mpc_skips_the_qp_only_at_its_optimum(paper: Parameters) -> None:
    """Where the MPC takes the unconstrained minimiser without qpOASES, qpOASES on the same QP gives
    the same point (to its tolerance); and over the paper's bump some samples do need the QP."""
    road = Scenario(tmax=1.0)
    mpc = MPC(ControlCase.build(paper, road, RIGID))
    taken = []
    check = mpc._unconstrained

    def recording(*qp: np.ndarray) -> np.ndarray | None:
        v = check(*qp)
        if v is not None and len(taken) < 20:
            taken.append((qp, v))
        return v

    mpc._unconstrained = recording  # type: ignore[method-assign]
    simulate(paper, road, structure=RIGID, actuator=mpc)
    assert len(taken) == 20 and 0 < mpc.stats.qp_solves < len(mpc.stats.solve_times)
    for (g, lba, uba, lbx, ubx), v in taken:
        x = np.array(mpc._solver(h=mpc._H, g=g, a=mpc._A, lba=lba, uba=uba, lbx=lbx, ubx=ubx)["x"]).ravel()
        np.testing.assert_allclose(v, x, rtol=0, atol=1e-8)


def test_unconstrained_mpc_is_the_preview_lqr(small_bump) -> None:
    """With no constraint active, the MPC's QP (horizon H, Riccati terminal cost) has the same
    minimiser as the preview LQR with H samples of preview: the two are built independently
    (condensed prediction against the Tomizuka recursion) and must give the same forces."""
    params, road = small_bump
    wide = ControlLimits(u_max=1e6, travel_max=10.0, Q_min=0.0)
    settings = ControllerSettings(mpc_horizon=0.3, preview=0.3)
    case = ControlCase.build(params, road, RIGID, wide, settings=settings)
    mpc = simulate(params, road, structure=RIGID, actuator=MPC(case))
    lqr = simulate(params, road, structure=RIGID, actuator=PreviewLQR(case))
    assert np.abs(mpc.u).max() > 100.0
    np.testing.assert_allclose(mpc.u, lqr.u, rtol=0, atol=1e-6 * np.abs(lqr.u).max())


def test_mpc_keeps_contact_over_the_paper_bump_and_beats_the_preview_lqr(paper: Parameters) -> None:
    """The paper's bump on the rigid road, where the bonded linear model is exact in contact, with
    the derived limits. The MPC's tyre-force row sees the road velocity at each sample (with the
    interval mean, as the state uses, it put Q 10 kN low on the crest and lost contact for 5 ms at
    a cost of 20 against the preview LQR's 11): it keeps the wheel on the road, and so pays less
    than the preview LQR, which has no tyre-force row and flies for 49 ms."""
    road = Scenario(tmax=2.0)
    weights = ControlWeights()
    case = ControlCase.build(paper, road, RIGID)
    mpc = simulate(paper, road, structure=RIGID, actuator=MPC(case))
    lqr = simulate(paper, road, structure=RIGID, actuator=PreviewLQR(case))
    assert mpc.t_lc == 0.0 and lqr.t_lc > 0.02
    assert control_cost(mpc, weights) < 0.6 * control_cost(lqr, weights)
