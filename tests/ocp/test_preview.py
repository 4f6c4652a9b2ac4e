"""The full-preview OCP across the paper's bump, its hybrid variant, and the replays."""

from __future__ import annotations

import numpy as np
import pytest

from wheelhop.model import Parameters, Structure, simulate
from wheelhop.model.errors import InfeasibleError, ParameterError
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.optimal.preview import REPLAY_DISPLACEMENT_TOL, REPLAY_TIME_TOL, solve_full_preview
from wheelhop.ocp.settings import ControlLimits


def check_constraints(result, plant: Plant, limits: ControlLimits) -> None:
    """Every node of the OCP and every output point of the replay within the limits."""
    sol = result.solution
    assert np.abs(sol.U).max() <= limits.u_max * (1 + 1e-6)
    out = plant.evaluate(sol.X, np.append(sol.U[0], sol.U[0, -1]), sol.t)
    assert np.abs(out["travel"] - plant.travel0).max() <= limits.travel_max * (1 + 1e-6)
    replay = result.replay
    assert np.abs(replay.u).max() <= limits.u_max * (1 + 1e-9)
    assert replay.travel_max <= limits.travel_max + REPLAY_DISPLACEMENT_TOL
    return out


@pytest.mark.parametrize("N", [0, 5])
def test_enough_force_keeps_the_wheel_on_the_road(paper: Parameters, N: int) -> None:
    """With 15 kN the OCP keeps Q >= Q_min at every node and substep; the replay on the hybrid
    simulator keeps contact (T_LC = 0), matches the prediction within 1 mm, and the body
    acceleration RMS over [0, tmax] is cut by more than half against the passive car."""
    structure = Structure(N=N)
    limits = ControlLimits(u_max=15e3)
    result = solve_full_preview(paper, structure=structure, limits=limits, hybrid="never")
    out = check_constraints(result, Plant(paper, structure=structure), limits)
    assert out["Q_if_contact"].min() >= limits.Q_min * (1 - 1e-6)
    assert result.contact == "bonded" and not result.hybrid
    assert result.replay.t_lc == 0.0 and result.replay.Q_min > 0.0
    assert result.check.passed and result.check.displacement_error <= REPLAY_DISPLACEMENT_TOL
    passive = simulate(paper, structure=structure)
    assert result.replay.acc_rms <= 0.5 * passive.acc_rms
    assert result.solves[0]["status"] == "Solve_Succeeded" and result.solves[0]["iterations"] > 0


def test_default_limits_cannot_keep_contact(paper: Parameters) -> None:
    """With 5 kN and +-0.10 m the 15 cm bump cannot be crossed in contact: a clear error, never a
    violated solution."""
    with pytest.raises(InfeasibleError, match="keeping the wheel on the road is infeasible with these limits: IPOPT"):
        solve_full_preview(paper, structure=Structure(N=0), hybrid="never")


def test_hybrid_ocp_replays_on_the_hybrid_simulator(paper: Parameters) -> None:
    """Where contact cannot be kept (here 5 kN, travel +-0.2 m), the hybrid OCP lets the wheel fly;
    the replay reproduces its switch times within 1 ms and its displacements within 1 mm."""
    structure = Structure(N=0)
    limits = ControlLimits(travel_max=0.2)
    result = solve_full_preview(paper, structure=structure, limits=limits, hybrid="auto")
    assert result.hybrid and result.infeasible_reason
    assert [s["eps_N"] for s in result.solves if "eps_N" in s] == [2000.0, 500.0, 100.0, 20.0]
    check_constraints(result, Plant(paper, structure=structure, contact="unilateral"), limits)
    check = result.check
    assert check.predicted_events and [k for _, k in check.predicted_events] == [k for _, k in check.replay_events]
    assert check.event_time_error <= REPLAY_TIME_TOL
    assert check.displacement_error <= REPLAY_DISPLACEMENT_TOL
    assert check.passed


def test_bad_hybrid_option(paper: Parameters) -> None:
    with pytest.raises(ParameterError, match="hybrid = 'sometimes'"):
        solve_full_preview(paper, hybrid="sometimes")
