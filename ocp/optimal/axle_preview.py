"""Full-preview optimal control of a vehicle with axles on the rigid road, replayed on the hybrid
simulator.

The problem is :func:`~wheelhop.ocp.optimal.problem.build_problem` on the
:class:`~wheelhop.ocp.optimal.axle_plant.AxlePlant` (one actuator per axle, the per-axle limits of
the case, the tyre forces kept above Q_min,i: contact law ``"bonded"``), on the quarter car's
horizon with each axle's road kinks as nodes. It is solved as the quarter car's is
(:func:`~wheelhop.ocp.optimal.preview.solve_full_preview`): the Gauss-Newton SQP on the structured
QP, and where that does not return a verified solution, the least-violation problem decides
between the OCP on the whole NLP and :class:`~wheelhop.ocp.optimal.preview.PreviewInfeasible`
with the least violation. (The hybrid OCP that lets the wheels fly is the quarter car's alone.)

The solution's forces, held over each interval, are replayed on the hybrid simulator
(:func:`~wheelhop.model.solvers.crossing.simulate_crossing`, unilateral contact: each tyre may
lift off on its own); the replay must keep every tyre on the road and match the prediction's
positions within 1 mm at the nodes.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache, default_cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.solvers.crossing import simulate_crossing
from wheelhop.model.solvers.crossing_result import CrossingResult
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.optimal.actuators import PiecewiseConstantForce
from wheelhop.ocp.optimal.axle_plant import AxlePlant, axle_run
from wheelhop.ocp.optimal.discretisation import Discretisation, MultipleShooting
from wheelhop.ocp.optimal.optimal_control import OCPSolution
from wheelhop.ocp.optimal.preview import (
    FEASIBLE,
    REPLAY_DISPLACEMENT_TOL,
    LeastViolation,
    PreviewInfeasible,
    horizon_grid,
    least_violation,
    solve_structured,
)
from wheelhop.ocp.optimal.problem import build_problem

#: Node times closer than this fraction of an interval to an axle's kink are dropped.
KINK_GAP = 0.25


@dataclass(frozen=True)
class AxleReplayCheck:
    """How well the hybrid simulator, driven by the optimal forces, reproduces the prediction:
    ``lift_offs`` in the replay (none where the OCP kept every tyre on the road), the largest
    position difference at the nodes [m] (bodies' z and the axles' u_i; the pitch times the
    largest |a_i|), and whether both are within the tolerance."""

    lift_offs: int
    displacement_error: float
    passed: bool

    def as_dict(self) -> dict[str, Any]:
        return {"lift_offs": self.lift_offs, "displacement_error_m": self.displacement_error, "passed": self.passed}


@dataclass(frozen=True)
class AxlePreviewResult:
    """A full-preview OCP solution of a vehicle with axles with its replay."""

    solution: OCPSolution
    replay: CrossingResult
    check: AxleReplayCheck
    plant: AxlePlant
    solves: list[dict[str, Any]] = field(default_factory=list)


@checked()
def axle_grid(case: ControlCase, plant: AxlePlant) -> np.ndarray:
    """The quarter car's horizon grid (:func:`~wheelhop.ocp.optimal.preview.horizon_grid`), longer by
    the rear axle's delay d_n / V (so that the rear axle meets what the front met within it), with
    each rear axle's kinks, d_i / V after the front axle's, as nodes too."""
    V, dt = case.scenario.V, case.settings.ocp_dt
    delays = np.array(plant.vehicle.offsets()) / V
    settings = dataclasses.replace(case.settings, ocp_horizon=case.settings.ocp_horizon + float(delays[-1]))
    grid = horizon_grid(case.scenario, settings)
    kinks = np.array(sorted({round(k / V + d, 12) for k in case.scenario.profile.kinks for d in delays[1:]}))
    kinks = kinks[(kinks > grid[0]) & (kinks < grid[-1])]
    if kinks.size:
        keep = np.min(np.abs(grid[:, None] - kinks[None, :]), axis=1) > KINK_GAP * dt
        keep[0] = keep[-1] = True
        grid = np.union1d(grid[keep], kinks)
    return grid


@checked()
def replay_axles(case: ControlCase, sol: OCPSolution, cache: Cache | None = None) -> CrossingResult:
    """The solution's forces, held over each interval, on the hybrid simulator (unilateral contact)."""
    actuator = PiecewiseConstantForce(sol.t[:-1], sol.U.T, sol.t[-1])
    span, traffic, structure = axle_run(case.vehicle, case.scenario, case.params, case.structure)  # type: ignore[arg-type]
    return simulate_crossing(span, traffic, structure=structure, g=case.params.g, cache=cache, actuator=actuator)


@checked()
def axle_replay_check(plant: AxlePlant, sol: OCPSolution, replay: CrossingResult) -> AxleReplayCheck:
    """Compare the replay with the prediction (see :class:`AxleReplayCheck`)."""
    o = 2 * replay.N
    keep = np.append(np.diff(replay.t) > 0, True)
    npos = plant.n_positions
    X = np.array([np.interp(sol.t, replay.t[keep], replay.x[keep, o + i]) for i in range(npos)])
    predicted = sol.X[plant.offset : plant.offset + npos]
    lever = np.ones(npos)
    lever[1 : npos - plant.nu] = max(abs(a.position) for a in plant.vehicle.all_axles())  # the pitch angles, as displacements at the axles
    error = float(np.max(np.abs(X - predicted) * lever[:, None]))
    lifts = sum(1 for e in replay.switches() if e.name == "lift-off")
    return AxleReplayCheck(lifts, error, lifts == 0 and error <= REPLAY_DISPLACEMENT_TOL)


@checked()
def solve_axle_preview(
    case: ControlCase, discretisation: Discretisation | None = None, cache: Cache | None = None, method: str = "structured"
) -> AxlePreviewResult:
    """The contact-keeping full-preview OCP of the case's vehicle with axles, replayed (see the
    module docstring); ``method`` as for :func:`~wheelhop.ocp.optimal.preview.solve_full_preview`.

    Raises
    ------
    PreviewInfeasible
        Where the limits admit no solution keeping every tyre on the road (with the least violation).
    """
    if case.vehicle is None or case.axles is None:
        raise ParameterError("case", "quarter car", "has no vehicle with axles: solve_full_preview solves the quarter car's OCP")
    if method not in ("structured", "transcription"):
        raise ParameterError("method", method, "must be 'structured' or 'transcription'")
    cache = default_cache if cache is None else cache
    disc = discretisation or MultipleShooting()
    plant = AxlePlant(case.vehicle, case.scenario, "bonded", cache, case.params.g, case.params, case.structure)
    grid = axle_grid(case, plant)
    ocp = build_problem(plant, grid, case.axles, case.weights, keep_contact=True)
    X_guess = np.repeat(plant.x0[:, None], grid.size, axis=1)
    solves: list[dict[str, Any]] = []
    sol: OCPSolution | None = None
    if method == "structured":
        found = solve_structured(ocp, disc, X_guess, (case.compiled or None))
        solves.append(found)
        if isinstance(found.get("solution"), OCPSolution):
            sol = found.pop("solution")
    if sol is None:
        nlp = ocp.transcribe(disc, compiled=case.compiled)
        relaxed = least_violation(ocp, disc, X_guess, None, plant.q, case.compiled)
        solves.append({"contact": "bonded", "problem": "least violation", "tau": relaxed.relaxation, **relaxed.report()})
        if relaxed.relaxation > FEASIBLE:  # type: ignore[operator]
            raise PreviewInfeasible([LeastViolation("bonded", float(relaxed.relaxation), case.limits)])  # type: ignore[arg-type]
        sol = nlp.solution(nlp.run(nlp.initial(relaxed.X, relaxed.U)))
        solves.append({"contact": "bonded", **sol.report()})
    replay = replay_axles(case, sol, cache)
    return AxlePreviewResult(sol, replay, axle_replay_check(plant, sol, replay), plant, solves)
