"""Full-preview optimal control of a vehicle with axles on the rigid road, replayed on the hybrid
simulator.

The problem is :func:`~wheelhop.ocp.optimal.problem.build_problem` on the
:class:`~wheelhop.ocp.optimal.axle_plant.AxlePlant` (one actuator per axle, the per-axle limits of
the case, the tyre forces kept above Q_min,i: contact law ``"bonded"``), on the quarter car's
horizon with each axle's road kinks as nodes. It is solved as the quarter car's is
(:func:`~wheelhop.ocp.optimal.preview.solve_full_preview`): the Gauss-Newton SQP on the structured
QP, and where that does not return a verified solution, the least-violation problem decides
between the OCP on the whole NLP and, where keeping contact is infeasible, the **hybrid OCP**
(``hybrid="auto"``): each tyre's contact state replaced by the unilateral law's smooth switch, its
width reduced by homotopy (2000 N to ``ControllerSettings.contact_smoothing``), solved by IPOPT
with the exact Hessian, each solve warm started from the previous one; where even that is
infeasible, :class:`~wheelhop.ocp.optimal.preview.PreviewInfeasible` with the least violation.
(The quarter car's multi-phase refinement of the hybrid solution is not done here.)

The solution's forces, held over each interval, are replayed on the hybrid simulator
(:func:`~wheelhop.model.solvers.crossing.simulate_crossing`, unilateral contact: each tyre may
lift off on its own); the replay must have the prediction's switches, each axle's, within 1 ms
(none where the OCP kept every tyre on the road) and its positions within 1 mm at the nodes.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache, default_cache
from wheelhop.model.errors import InfeasibleError, ParameterError
from wheelhop.model.solvers.crossing import simulate_crossing
from wheelhop.model.solvers.crossing_result import CrossingResult
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.optimal.actuators import PiecewiseConstantForce
from wheelhop.ocp.optimal.axle_plant import AxlePlant, axle_run
from wheelhop.ocp.optimal.discretisation import Discretisation, MultipleShooting
from wheelhop.ocp.optimal.optimal_control import OCPSolution
from wheelhop.ocp.optimal.preview import (
    FEASIBLE,
    HOMOTOPY,
    REPLAY_DISPLACEMENT_TOL,
    REPLAY_TIME_TOL,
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
    the predicted and the replay's switches (time, axle, kind), the largest difference of their
    times [s] (inf where the sequences differ), ``lift_offs`` in the replay, the largest position
    difference at the nodes [m] (bodies' z and the axles' u_i; the pitch times the largest |a_i|),
    and whether both are within the tolerances."""

    lift_offs: int
    displacement_error: float
    passed: bool
    predicted_events: tuple[tuple[float, int, str], ...] = ()
    replay_events: tuple[tuple[float, int, str], ...] = ()
    event_time_error: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        return {"lift_offs": self.lift_offs, "displacement_error_m": self.displacement_error, "passed": self.passed,
                "predicted_events": [{"t": t, "axle": a, "kind": k} for t, a, k in self.predicted_events],
                "replay_events": [{"t": t, "axle": a, "kind": k} for t, a, k in self.replay_events],
                "event_time_error_s": self.event_time_error if np.isfinite(self.event_time_error) else None}  # fmt: skip


@dataclass(frozen=True)
class AxlePreviewResult:
    """A full-preview OCP solution of a vehicle with axles with its replay."""

    solution: OCPSolution
    replay: CrossingResult
    check: AxleReplayCheck
    plant: AxlePlant
    solves: list[dict[str, Any]] = field(default_factory=list)
    contact: str = "bonded"  # "unilateral": the hybrid OCP (smoothed contact, flight allowed)
    keeping_contact: LeastViolation | None = None  # why contact could not be kept, if it could not

    @property
    def hybrid(self) -> bool:
        return self.contact != "bonded"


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


def _predicted_events(plant: AxlePlant, sol: OCPSolution, eps: float) -> list[tuple[float, int, str]]:
    """Each axle's switches along the OCP trajectory: sign changes of min(k_t dz, Q) (contact iff
    positive), located by linear interpolation between nodes, in time order."""
    U = np.hstack([sol.U, sol.U[:, -1:]])
    out = plant.evaluate(sol.X, U, sol.t, eps)
    kt = np.array([a.k_tyre for a in plant.vehicle.all_axles()])[:, None]
    g = np.minimum(kt * out["dz"], out["Q_if_contact"])
    events = []
    for i in range(g.shape[0]):
        for k in range(g.shape[1] - 1):
            if (g[i, k] > 0) != (g[i, k + 1] > 0):
                t = sol.t[k] + (sol.t[k + 1] - sol.t[k]) * g[i, k] / (g[i, k] - g[i, k + 1])
                events.append((float(t), i + 1, "lift-off" if g[i, k] > 0 else "touch-down"))
    return sorted(events)


@checked()
def axle_replay_check(plant: AxlePlant, sol: OCPSolution, replay: CrossingResult, predicted: list | None = None) -> AxleReplayCheck:
    """Compare the replay with the prediction (see :class:`AxleReplayCheck`; ``predicted``: the
    OCP's switches, none by default)."""
    predicted = [] if predicted is None else predicted
    names = [point.name for point in plant.vehicle.contact_points]
    observed = [(e.t, names.index(e.contact) + 1 if e.contact in names else 1, e.name) for e in replay.switches()]
    if [(a, k) for _, a, k in observed] == [(a, k) for _, a, k in predicted]:
        time_error = max((abs(a[0] - b[0]) for a, b in zip(observed, predicted)), default=0.0)
    else:
        time_error = float("inf")
    o = 2 * replay.N
    keep = np.append(np.diff(replay.t) > 0, True)
    npos = plant.n_positions
    X = np.array([np.interp(sol.t, replay.t[keep], replay.x[keep, o + i]) for i in range(npos)])
    positions = sol.X[plant.offset : plant.offset + npos]
    lever = np.ones(npos)
    lever[1 : npos - plant.nu] = max(abs(a.position) for a in plant.vehicle.all_axles())  # the pitch angles, as displacements at the axles
    error = float(np.max(np.abs(X - positions) * lever[:, None]))
    lifts = sum(1 for _, _, k in observed if k == "lift-off")
    passed = time_error <= REPLAY_TIME_TOL and error <= REPLAY_DISPLACEMENT_TOL
    return AxleReplayCheck(lifts, error, passed, tuple(predicted), tuple(observed), time_error)


@checked()
def solve_axle_preview(
    case: ControlCase,
    discretisation: Discretisation | None = None,
    cache: Cache | None = None,
    method: str = "structured",
    hybrid: str = "auto",
) -> AxlePreviewResult:
    """The full-preview OCP of the case's vehicle with axles, replayed (see the module docstring);
    ``method`` and ``hybrid`` (``"auto"``: the hybrid OCP where keeping contact is infeasible;
    ``"never"``) as for :func:`~wheelhop.ocp.optimal.preview.solve_full_preview`.

    Raises
    ------
    PreviewInfeasible
        Where the limits admit no solution (with the least violations).
    """
    if hybrid not in ("auto", "never"):
        raise ParameterError("hybrid", hybrid, "must be 'auto' or 'never'")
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
            keeping = LeastViolation("bonded", float(relaxed.relaxation), case.limits)  # type: ignore[arg-type]
            if hybrid == "never":
                raise PreviewInfeasible([keeping])
            return _solve_hybrid(case, grid, X_guess, disc, cache, solves, keeping)
        sol = nlp.solution(nlp.run(nlp.initial(relaxed.X, relaxed.U)))
        solves.append({"contact": "bonded", **sol.report()})
    replay = replay_axles(case, sol, cache)
    return AxlePreviewResult(sol, replay, axle_replay_check(plant, sol, replay), plant, solves)


def _solve_hybrid(
    case: ControlCase, grid: np.ndarray, X_guess: np.ndarray, disc: Discretisation, cache: Cache, solves: list[dict[str, Any]],
    keeping: LeastViolation,
) -> AxlePreviewResult:  # fmt: skip
    """The hybrid OCP (smoothed unilateral contact at each axle, homotopy in its width), replayed."""
    plant = AxlePlant(case.vehicle, case.scenario, "unilateral", cache, case.params.g, case.params, case.structure)  # type: ignore[arg-type]
    ocp = build_problem(plant, grid, case.axles, case.weights, keep_contact=False)  # type: ignore[arg-type]
    nlp = ocp.transcribe(disc, solver="ipopt", max_iter=500)
    guess: tuple[np.ndarray, np.ndarray | None] = (X_guess, None)
    sol: OCPSolution | None = None
    eps = case.settings.contact_smoothing
    for eps in [*HOMOTOPY, case.settings.contact_smoothing]:
        try:
            sol = nlp.solution(nlp.run(nlp.initial(*guess), p=plant.with_eps(eps)))
        except InfeasibleError:
            relaxed = least_violation(ocp, disc, *guess, plant.with_eps(eps), False)
            solves.append({"contact": "unilateral", "eps_N": eps, "problem": "least violation", "tau": relaxed.relaxation})
            raise PreviewInfeasible([keeping, LeastViolation("unilateral", float(relaxed.relaxation), case.limits)]) from None  # type: ignore[arg-type]
        solves.append({"contact": "unilateral", "eps_N": eps, **sol.report()})
        guess = (sol.X, sol.U)
    replay = replay_axles(case, sol, cache)  # type: ignore[arg-type]
    check = axle_replay_check(plant, sol, replay, _predicted_events(plant, sol, eps))  # type: ignore[arg-type]
    return AxlePreviewResult(sol, replay, check, plant, solves, "unilateral", keeping)  # type: ignore[arg-type]
