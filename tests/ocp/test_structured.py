"""The structured OCP machinery: Gauss-Newton SQP on the HPIPM QP against IPOPT with the exact
Hessian, for multiple shooting and collocation; the measured violations; the real-time iteration's
phases; the plain fallback without a C compiler."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from wheelhop.model import Parameters, Scenario, Structure, simulate
from wheelhop.model.errors import InfeasibleError, ParameterError, WheelhopWarning
from wheelhop.model.solvers.compiler import library_key
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.nmpc import NMPC, RecedingHorizon
from wheelhop.ocp.optimal.discretisation import Collocation, MultipleShooting
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.optimal.preview import horizon_grid, sample, solve_full_preview
from wheelhop.ocp.optimal.problem import build_problem
from wheelhop.ocp.settings import ControllerSettings, ControlLimits, ControlWeights
from wheelhop.ocp.structured.sqp import StructuredProblem
from wheelhop.ocp.structured.stages import stage_functions

RIGID = Structure(N=0)
#: IPOPT's tolerance in the reference solves.
IPOPT_TOL = 1e-8


@pytest.fixture(scope="module")
def preview_ocp(paper: Parameters):
    """The full-preview OCP on the rigid road (1 s, 5 ms), the paper's bump, derived limits, and
    the passive trajectory as the guess."""
    scenario = Scenario()
    settings = ControllerSettings(ocp_horizon=1.0)
    limits = ControlLimits().resolved(paper, scenario)
    plant = Plant(paper, scenario, RIGID, "bonded")
    grid = horizon_grid(scenario, settings)
    ocp = build_problem(plant, grid, limits, ControlWeights(), keep_contact=True)
    return ocp, sample(simulate(paper, scenario, structure=RIGID, contact="bonded"), grid)


def gap_bound(nlp, cost: float) -> float:
    """How far (relative) IPOPT's objective may be from the optimum: it stops with each
    complementarity product below about its tolerance, so the duality gap is at most the number of
    inequality pairs (finite bounds of variables and rows) times the tolerance."""
    lbx, ubx = nlp.bounds(nlp.ocp.x0)
    pairs = np.isfinite(nlp.lbg).sum() + np.isfinite(nlp.ubg).sum() + np.isfinite(lbx).sum() + np.isfinite(ubx).sum()
    return float(pairs * IPOPT_TOL / abs(cost))


@pytest.mark.parametrize("disc", [MultipleShooting(), Collocation(3, "radau")], ids=["shooting", "collocation"])
def test_gauss_newton_sqp_on_hpipm_reaches_ipopts_optimum(preview_ocp, disc) -> None:
    """The same NLP solved by IPOPT with the exact Hessian and by the Gauss-Newton SQP on the
    structured QP: the same objective within IPOPT's duality gap, the same constraint violations
    (measured on both, the dynamics re-integrated), and the same controls within 1 % of u_max."""
    ocp, X0 = preview_ocp
    problem = StructuredProblem(ocp, disc, compiled=False)
    raw = problem.solve(problem.initial(X0))
    assert raw["stats"]["success"] and raw["stats"]["iter_count"] <= 10
    nlp = ocp.transcribe(disc, solver="ipopt", tol=IPOPT_TOL)
    ref = nlp.run(nlp.initial(X0))
    assert ref["stats"]["success"]
    cost_ref = float(nlp.objective(ref["w"], np.append(ocp.p, 0.0)))
    cost = float(problem.linearise(raw["w"])["cost"])
    assert abs(cost - cost_ref) <= gap_bound(nlp, cost_ref) * abs(cost_ref)
    X, U, _ = problem.unpack(raw["w"])
    X_ref, U_ref, _ = nlp.unpack(ref["w"])
    assert np.max(np.abs(U - U_ref)) <= 0.01 * ocp.u_scale[0]
    mine, theirs = ocp.violations(disc, X, U), ocp.violations(disc, X_ref, U_ref)
    assert mine["dynamics"] < 1e-8 and theirs["dynamics"] < 1e-6
    for name in ("travel", "tyre force"):
        assert mine[name] == pytest.approx(theirs[name], abs=1e-4)


@pytest.mark.parametrize("disc", [MultipleShooting(), Collocation(3, "radau")], ids=["shooting", "collocation"])
def test_fatrop_on_the_stage_structure_reaches_ipopts_optimum(preview_ocp, disc) -> None:
    """FATROP (CasADi's nlpsol, the stage structure given) and IPOPT on the same transcription: both
    interior point methods at the same tolerance, so the objectives agree within the sum of their
    duality gaps, the controls within 1 % of u_max, and the measured violations agree."""
    ocp, X0 = preview_ocp
    runs = {}
    for solver in ("ipopt", "fatrop"):
        nlp = ocp.transcribe(disc, solver=solver, tol=IPOPT_TOL)
        raw = nlp.run(nlp.initial(X0))
        assert raw["stats"]["success"], solver
        runs[solver] = (nlp, raw, float(nlp.objective(raw["w"], np.append(ocp.p, 0.0))))
    (ipopt, ref, cost_ref), (fatrop, raw, cost) = runs["ipopt"], runs["fatrop"]
    assert abs(cost - cost_ref) <= 2 * gap_bound(ipopt, cost_ref) * abs(cost_ref)
    X, U, _ = fatrop.unpack(raw["w"])
    X_ref, U_ref, _ = ipopt.unpack(ref["w"])
    assert np.max(np.abs(U - U_ref)) <= 0.01 * ocp.u_scale[0]
    mine, theirs = ocp.violations(disc, X, U), ocp.violations(disc, X_ref, U_ref)
    for name in ("travel", "tyre force"):
        assert mine[name] == pytest.approx(theirs[name], abs=1e-4)
    with pytest.raises(ParameterError, match="relax"):
        ocp.transcribe(disc, solver="fatrop", relax=("travel",))


def test_a_solution_is_checked_not_assumed(preview_ocp) -> None:
    """Collocation keeps Q >= Q_min at its points; between them (re-integrated) the tyre force dips
    below: the violation is measured and the solution refused at a tolerance below it, accepted
    above it."""
    ocp, X0 = preview_ocp
    problem = StructuredProblem(ocp, Collocation(3, "radau"), compiled=False)
    raw = problem.solve(problem.initial(X0))
    X, U, _ = problem.unpack(raw["w"])
    dip = ocp.violations(problem.disc, X, U)["tyre force"]
    assert dip > 1e-5
    with pytest.raises(InfeasibleError, match="tyre force"):
        problem.solution(raw, violation_tol=0.5 * dip)
    assert problem.solution(raw, violation_tol=2 * dip).max_violation == pytest.approx(dip)


def test_sqp_iterations_per_sample_converge_to_ipopts_horizon_optimum(paper: Parameters) -> None:
    """With enough SQP iterations at one sample the receding-horizon step is the optimum of the
    horizon's OCP: its first control equals IPOPT's (exact Hessian) to 1e-4 of u_max."""
    controller = NMPC(ControlCase.build(paper, Scenario(tmax=1.0), RIGID), compiled=False)
    ocp = controller.horizon.ocp
    x = ocp.x0 + np.array([0.01, -0.005, 0.1, 0.0])
    many = RecedingHorizon(ocp, MultipleShooting(controller.substeps), iterations=15, compiled=False, qp_tolerance=1e-10)
    u = float(many.step(x, 1.9)[0])
    nlp = ocp.transcribe(MultipleShooting(controller.substeps), solver="ipopt", tol=IPOPT_TOL)
    ref = nlp.run(nlp.initial(np.repeat(x[:, None], ocp.grid.size, axis=1)), x0=x, t_offset=1.9)
    assert ref["stats"]["success"]
    assert u == pytest.approx(float(nlp.unpack(ref["w"])[1][0, 0]), abs=1e-4 * ocp.u_scale[0])
    assert many.method == "sqp" and many.stats.iterations == [15]


def test_the_ocp_and_the_nmpc_share_one_core_library(paper: Parameters, preview_ocp) -> None:
    """The full-preview OCP (hard limits, energy terminal) and the NMPC's horizon (soft limits, its
    cost-to-go, another grid) on the same plant and scheme (the NMPC's substeps): the same core
    Function (one compiled library, by its key), different stage Functions."""
    ocp, _ = preview_ocp
    controller = NMPC(ControlCase.build(paper, Scenario(), RIGID), compiled=False)
    nmpc = controller.horizon.problem
    mine, theirs = stage_functions(ocp, nmpc.disc), stage_functions(nmpc.ocp, nmpc.disc)
    assert mine.layout.n_soft == 0 < theirs.layout.n_soft
    assert library_key([mine.core], "-O1") == library_key([theirs.core], "-O1")
    assert library_key([mine.stage], "-O1") != library_key([theirs.stage], "-O1")


def test_nmpc_reports_its_method_and_phase_times(paper: Parameters) -> None:
    """The real-time iteration's stats: method, iterations per sample, and prep / feedback / step
    figures in CPU time, the step being prep + feedback sample by sample."""
    controller = NMPC(ControlCase.build(paper, Scenario(tmax=0.3), RIGID), compiled=False)
    simulate(paper, controller.scenario, structure=RIGID, actuator=controller)
    stats = controller.stats
    assert stats["method"] == "rti" and stats["iterations_per_sample"] == 1 and stats["clock"] == "process_time"
    times = controller.horizon.stats.times["cpu"]
    assert len(times["step"]) == stats["steps"] == 30  # t = 0, 0.01, ..., 0.29 s
    assert np.allclose(times["step"], np.add(times["prep"], times["feedback"]))
    for phase in ("prep", "feedback", "step"):
        figures = stats["timings"][phase]
        assert 0 < figures["median"] <= figures["p95"] <= figures["max"] == max(times[phase])


def test_without_a_compiler_the_plain_path_is_taken_with_a_warning(preview_ocp, tmp_path, monkeypatch) -> None:
    """No C compiler on the path and an empty cache: one WheelhopWarning, the plain Functions, a
    verified solution."""
    ocp, X0 = preview_ocp
    monkeypatch.setenv("WHEELHOP_CACHE", str(tmp_path))
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("CC", raising=False)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        problem = StructuredProblem(ocp, MultipleShooting(), compiled=None)
    assert [w.category for w in caught] == [WheelhopWarning] and "plain" in str(caught[0].message)
    assert not problem.compiled
    assert problem.solution(problem.solve(problem.initial(X0))).max_violation < 1e-8


def test_full_preview_takes_the_structured_path_and_verifies_it(paper: Parameters) -> None:
    """solve_full_preview's default method solves the contact-keeping OCP by the structured SQP
    (no least-violation solve before it), and what it returns is measured and replayed."""
    result = solve_full_preview(ControlCase.build(paper, Scenario(), RIGID, settings=ControllerSettings(ocp_horizon=1.0)), compiled=False)
    assert [s["problem"] for s in result.solves] == ["structured"] and result.solves[0]["status"] == "Solve_Succeeded"
    assert set(result.solution.violations) >= {"dynamics", "travel", "tyre force", "control bounds"}
    assert result.solution.max_violation <= 1e-8 and result.check.passed and result.replay.t_lc == 0.0
