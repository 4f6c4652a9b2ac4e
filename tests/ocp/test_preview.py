"""The full-preview OCP across the paper's bump: derived limits, the least-violation report, the
hybrid and multi-phase OCPs, and the replays on the hybrid simulator."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelhop.model import ContactState, Parameters, Scenario, Structure, from_kmh, simulate
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.roads import Pothole
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.optimal.actuators import PiecewiseConstantForce
from wheelhop.ocp.optimal.discretisation import MultipleShooting
from wheelhop.ocp.optimal.multiphase import multiphase_problem, phases_of, solve_multiphase
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.optimal.preview import (
    REPLAY_DISPLACEMENT_TOL,
    REPLAY_TIME_TOL,
    PreviewInfeasible,
    horizon_grid,
    replay_check,
    sample,
    solve_full_preview,
)
from wheelhop.ocp.optimal.problem import build_problem
from wheelhop.ocp.settings import TIGHT_LIMITS, ControllerSettings, ControlLimits, ControlWeights

RIGID = Structure(N=0)


def check_constraints(result, plant: Plant, limits: ControlLimits) -> dict:
    """Every node of the OCP and every output point of the replay within the limits."""
    sol = result.solution
    assert np.abs(sol.U).max() <= limits.u_max * (1 + 1e-6)
    out = plant.evaluate(sol.X, np.append(sol.U[0], sol.U[0, -1]), sol.t)
    assert np.abs(out["travel"] - plant.travel0).max() <= limits.travel_max * (1 + 1e-6)
    replay = result.replay
    assert np.abs(replay.u).max() <= limits.u_max * (1 + 1e-9)
    assert replay.travel_max <= limits.travel_max + REPLAY_DISPLACEMENT_TOL
    return out


def test_default_limits_are_derived_from_the_vehicle_and_the_road(paper: Parameters) -> None:
    case = ControlCase.build(paper)
    limits = case.limits
    assert case.describe_limits() == {"u_max": limits.u_max, "u_max_from": "m1 g", "travel_max": 0.15, "travel_max_from": "road height",
                                      "Q_min": 500.0}  # fmt: skip
    assert limits.u_max == pytest.approx(paper.vehicle.m1 * paper.g)  # m1 g = 14.7 kN
    assert limits.travel_max == pytest.approx(0.15)  # the bump's height
    pothole = Scenario(road=Pothole(0.08, 0.6, 0.05, start=3.0), tmax=2.0)
    assert ControlCase.build(paper, pothole).limits.travel_max == pytest.approx(0.08)
    assert ControlCase.build(paper, limits=ControlLimits(u_max=5e3)).limits.u_max == 5e3  # a set limit stays
    assert ControlCase.build(paper, limits=ControlLimits(u_max=5e3)).describe_limits()["u_max_from"] == "set"
    with pytest.raises(ParameterError, match="u_max = -1.0: must be > 0"):
        ControlLimits(u_max=-1.0)


@pytest.mark.parametrize("N", [0, 5])
def test_default_limits_keep_the_wheel_on_the_road(paper: Parameters, N: int) -> None:
    """With the derived limits the OCP keeps Q >= Q_min at every node and substep at 15 km/h; the
    replay keeps contact (T_LC = 0), matches the prediction within 1 mm, and the body acceleration
    RMS over [0, tmax] is cut by more than half against the passive car."""
    structure = Structure(N=N)
    result = solve_full_preview(ControlCase.build(paper, structure=structure), hybrid="never")
    limits = result.limits
    out = check_constraints(result, Plant(paper, structure=structure), limits)
    assert out["Q_if_contact"].min() >= limits.Q_min * (1 - 1e-6)
    assert result.contact == "bonded" and not result.hybrid
    assert result.replay.t_lc == 0.0 and result.replay.Q_min > 0.0
    assert result.check.passed and result.check.displacement_error <= REPLAY_DISPLACEMENT_TOL
    assert result.replay.acc_rms <= 0.5 * simulate(paper, structure=structure).acc_rms
    assert result.solves[-1]["status"] == "Solve_Succeeded" and result.solves[-1]["iterations"] <= 5


def test_gauss_newton_sqp_reaches_ipopts_optimum(paper: Parameters) -> None:
    """The fast solver (SQP, Gauss-Newton, PIQP) and IPOPT with the exact Hessian on one OCP:
    the same objective within 1e-6 (relative)."""
    scenario = Scenario()
    plant = Plant(paper, scenario, RIGID, "bonded")
    grid = horizon_grid(scenario, ControllerSettings())
    ocp = build_problem(plant, grid, ControlCase.build(paper, scenario, RIGID).limits, ControlWeights(), keep_contact=True)
    guess = sample(simulate(paper, scenario, structure=RIGID, contact="bonded"), grid)
    fast = ocp.solve(X_guess=guess)
    exact = ocp.solve(X_guess=guess, solver="ipopt")
    assert fast.cost == pytest.approx(exact.cost, rel=1e-6)
    assert fast.iterations <= 3 < exact.iterations
    assert set(fast.timing) == {"functions", "qp", "solver", "total"}


def test_tight_limits_report_the_least_violation(paper: Parameters) -> None:
    """5 kN and 0.10 m cannot take the 15 cm bump in contact: the report names the travel and
    force needed, and those are the least: 0.1 % more admits a solution, 5 % less does not."""
    with pytest.raises(PreviewInfeasible) as info:
        solve_full_preview(ControlCase.build(paper, structure=RIGID, limits=TIGHT_LIMITS), hybrid="never")
    (report,) = info.value.reports
    assert report.contact == "bonded" and report.tau > 0.1
    assert report.travel_needed == pytest.approx(0.10 * (1 + report.tau))
    assert "keeping the wheel on the road needs" in str(info.value) and "of travel (limit 0.100 m)" in str(info.value)
    grown = dataclasses.replace(TIGHT_LIMITS, u_max=report.force_needed * 1.001, travel_max=report.travel_needed * 1.001)
    assert solve_full_preview(ControlCase.build(paper, structure=RIGID, limits=grown), hybrid="never").check.passed
    shrunk = dataclasses.replace(TIGHT_LIMITS, u_max=report.force_needed * 0.95, travel_max=report.travel_needed * 0.95)
    with pytest.raises(PreviewInfeasible):
        solve_full_preview(ControlCase.build(paper, structure=RIGID, limits=shrunk), hybrid="never")


@pytest.fixture(scope="module")
def flight(paper: Parameters):
    """25 km/h on the rigid road, where the derived limits cannot keep contact: the case (its OCP
    horizon cut to the bump: from 0.1 s before it, 0.6 s long) and its full-preview OCP."""
    scenario = Scenario(V=from_kmh(25), tmax=1.2)
    case = ControlCase.build(paper, scenario, RIGID, settings=ControllerSettings(ocp_lead=0.1, ocp_horizon=0.6))
    return case, solve_full_preview(case)


def test_hybrid_ocp_replays_on_the_hybrid_simulator(flight) -> None:
    """At 25 km/h the derived limits cannot keep contact; the hybrid OCP lets the wheel fly and
    its replay reproduces its switch times within 1 ms and its displacements within 1 mm."""
    case, result = flight
    assert result.hybrid and result.keeping_contact is not None and result.keeping_contact.tau > 0
    check_constraints(result, Plant(case.params, case.scenario, RIGID, "unilateral"), result.limits)
    check = result.check
    assert check.predicted_events and [k for _, k in check.predicted_events] == [k for _, k in check.replay_events]
    assert check.event_time_error <= REPLAY_TIME_TOL and check.displacement_error <= REPLAY_DISPLACEMENT_TOL
    assert check.passed
    assert result.solution.max_violation <= 1e-5


@pytest.fixture(scope="module")
def refined(flight):
    """The multi-phase OCP from the smooth hybrid solution of :func:`flight`: the plant, the phases,
    the problem of stages, its solution and switches."""
    case, smooth = flight
    plant = Plant(case.params, case.scenario, RIGID, "unilateral")
    phases = phases_of(smooth.solution, plant, 100.0, case.scenario.kink_times(), 0.005)
    sol, events = solve_multiphase(plant, phases, smooth.solution.X, smooth.solution.t, smooth.solution.U[0], case.limits, case.weights)
    return plant, phases, multiphase_problem(plant, phases, case.limits, case.weights), sol, events


def test_multiphase_meets_its_guards_and_replays_exactly(flight, refined) -> None:
    """The multi-phase OCP on the exact hybrid dynamics, from the smooth hybrid OCP's solution:
    Q = 0 at every lift-off, dz = 0 at every touch-down (a flight that takes the wheel above the
    road), its measured violation within the solver's tolerance, and a replay within 0.1 ms and
    0.1 mm, tighter than the smooth OCP it starts from."""
    case, smooth = flight
    plant, phases, _, sol, events = refined
    assert smooth.smooth_cost is None and smooth.solves[-1]["eps_N"] == 100.0  # the smooth solution itself
    assert [p.state for p in phases].count(ContactState.FLIGHT) >= 1
    assert sol.max_violation == max(sol.violations.values()) <= 1e-5
    assert {"dynamics", "travel", "tyre force", "control bounds", "switch: Q = 0"} <= set(sol.violations)
    contact_out = plant.in_state(ContactState.CONTACT)[1]
    for t_switch, name in events:
        k = int(np.argmin(np.abs(sol.t - t_switch)))
        _, _, Q_raw, _, dz, _ = (float(v) for v in contact_out(sol.X[:, k], sol.U[0, min(k, sol.U.shape[1] - 1)], t_switch, plant.q))
        if name == "lift-off":
            assert abs(Q_raw) < 1e-6 * plant.Q0
        else:
            assert abs(dz) < 1e-9 or abs(Q_raw) < 1e-6 * plant.Q0
    replay = simulate(case.params, case.scenario, structure=RIGID, actuator=PiecewiseConstantForce(sol.t[:-1], sol.U[0], sol.t[-1]))
    check = replay_check(plant, sol, replay, events)
    assert check.event_time_error <= 1e-4 and check.displacement_error <= 1e-4
    assert check.displacement_error < smooth.check.displacement_error


def test_a_violated_multiphase_solution_reports_its_violation(flight, refined) -> None:
    """The violation check of a problem of stages measures what it is given: the multi-phase
    solution as solved reports what the solve reported; with one force 50 % beyond u_max, a
    control-bound violation of 0.25 (of the bounds' span 2 u_max); with the body's displacement
    moved at one node, a gap in the dynamics; with the wheel's state at the first lift-off moved
    by 0.1 mm (its velocity held), the switching condition's residual k2 * 0.1 mm / Q0."""
    case, _ = flight
    plant, phases, ocp, sol, _ = refined
    disc = MultipleShooting()
    assert max(ocp.stage_violations(disc, sol.t, sol.X, sol.U).values()) == pytest.approx(sol.max_violation, abs=1e-12)
    U = sol.U.copy()
    U[0, 3] = 1.5 * case.limits.u_max
    assert ocp.stage_violations(disc, sol.t, sol.X, U)["control bounds"] == pytest.approx(0.25, rel=1e-12)
    X = sol.X.copy()
    X[0, 10] += 1e-3
    assert ocp.stage_violations(disc, sol.t, X, sol.U)["dynamics"] > 1e-4
    ends = np.cumsum([p.intervals for p in phases])
    first = next(j for j, p in enumerate(phases) if p.free_end and p.state is ContactState.CONTACT)
    X = sol.X.copy()
    X[1, ends[first]] += 1e-4
    moved = ocp.stage_violations(disc, sol.t, X, sol.U)
    expected = case.params.vehicle.k2 * 1e-4 / plant.Q0  # Q = k2 dz + c2 dz': dz moved by 0.1 mm
    assert moved["switch: Q = 0"] == pytest.approx(expected, abs=sol.violations["switch: Q = 0"] + 1e-12)


def test_bad_hybrid_option(paper: Parameters) -> None:
    with pytest.raises(ParameterError, match="hybrid = 'sometimes'"):
        solve_full_preview(ControlCase.build(paper), hybrid="sometimes")
