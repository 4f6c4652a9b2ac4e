"""Full-preview optimal control of the active suspension across a bump, and its hybrid variant.

The road ahead is known over the whole horizon. The problem, on the simulator's own symbolic
problem with the actuator force u between body and wheel::

    minimise   integral (acc^2 + w_u u^2 + w_Q (Q - Q0)^2) dt + w_T (E(x_end) - E(x0))
    subject to |u| <= u_max, |travel - travel0| <= travel_max, and, to keep the wheel on the road,
               Q >= Q_min at every node and every RK4 substep (contact law "bonded", s = 1).

Each problem is first posed as its **least-violation** problem (minimise the largest relative
violation tau of the travel and force limits; 0 where the limits admit a solution), which is
always feasible and is solved in one or two SQP iterations. Where tau = 0 the OCP itself is then
solved from that point; where it is not, no SQP iterations are spent on an infeasible problem:

1. keeping contact is feasible: the contact-keeping OCP is solved;
2. otherwise (``hybrid="auto"``) the **hybrid OCP**, which lets the wheel fly: the contact state is
   replaced by the unilateral law's smooth switch (:mod:`wheelhop.ocp.optimal.plant`), whose width
   is reduced by homotopy (2000 N to ``ControllerSettings.contact_smoothing``), each solve warm
   started from the previous one, all with one NLP built once (eps is a parameter);
3. where even that is infeasible, :class:`PreviewInfeasible` reports the least violation:
   "needs 0.163 m of travel (limit 0.15 m) and 15.9 kN (limit 14.7 kN)". A violated solution is
   never presented as feasible.

Every solution is replayed on the IDAS hybrid simulator (unilateral law) with the optimal force
held over each interval; the replay must match the prediction: switch times within 1 ms and
displacements within 1 mm.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache, default_cache
from wheelhop.model.errors import InfeasibleError, ParameterError
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.result import SimulationResult
from wheelhop.model.solvers.simulate import simulate
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.optimal.actuators import PiecewiseConstantForce
from wheelhop.ocp.optimal.discretisation import Discretisation, MultipleShooting
from wheelhop.ocp.optimal.multiphase import phases_of, solve_multiphase
from wheelhop.ocp.optimal.optimal_control import CONTROL_BOUNDS, OCPSolution, OptimalControl
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.optimal.problem import build_problem
from wheelhop.ocp.settings import ControllerSettings, ControlLimits
from wheelhop.ocp.structured.sqp import StructuredProblem

#: Tolerances of the replay check: switch times [s] and displacements [m].
REPLAY_TIME_TOL = 1e-3
REPLAY_DISPLACEMENT_TOL = 1e-3
HOMOTOPY = (2000.0, 500.0, 100.0)


@checked()
def horizon_grid(scenario: Scenario, settings: ControllerSettings) -> np.ndarray:
    """Node times of the OCP: a uniform grid of ``ocp_dt`` over the horizon, with the road's kinks
    as nodes (neighbours closer than a quarter interval dropped)."""
    V, road = scenario.V, scenario.profile
    first_kink = min((k / V for k in road.kinks), default=scenario.bump.t0)
    start = max(0.0, first_kink - settings.ocp_lead)
    end = min(scenario.tmax, start + settings.ocp_horizon)
    if end - start < 2 * settings.ocp_dt:
        raise ParameterError("ocp_horizon", settings.ocp_horizon, f"must cover at least two intervals of {settings.ocp_dt} s")
    count = int(round((end - start) / settings.ocp_dt))
    grid = start + settings.ocp_dt * np.arange(count + 1)
    kinks = np.array([k / V for k in road.kinks if start < k / V < end])
    if kinks.size:
        keep = np.min(np.abs(grid[:, None] - kinks[None, :]), axis=1) > settings.ocp_dt / 4
        keep[0] = keep[-1] = True
        grid = np.union1d(grid[keep], kinks)
    return grid


@checked()
def sample(result: SimulationResult, t: np.ndarray) -> np.ndarray:
    """States of a simulation at times t (right limits at repeated output times), shape (nx, nt)."""
    keep = np.append(np.diff(result.t) > 0, True)
    return np.array([np.interp(t, result.t[keep], result.x[keep, i]) for i in range(result.x.shape[1])])


@dataclass(frozen=True)
class ReplayCheck:
    """How well the hybrid simulator, driven by the optimal force, reproduces the OCP's prediction."""

    predicted_events: list[tuple[float, str]]
    replay_events: list[tuple[float, str]]
    event_time_error: float  # [s], largest over matched events (inf if the sequences differ)
    displacement_error: float  # [m], largest |u1|, |u2| difference at the nodes
    passed: bool

    def as_dict(self) -> dict[str, Any]:
        return {
            "predicted_events": [{"t": t, "kind": k} for t, k in self.predicted_events],
            "replay_events": [{"t": t, "kind": k} for t, k in self.replay_events],
            "event_time_error_s": self.event_time_error if np.isfinite(self.event_time_error) else None,
            "displacement_error_m": self.displacement_error,
            "passed": self.passed,
        }


@dataclass(frozen=True)
class LeastViolation:
    """The least growth of the limits that admits a solution: both limits times (1 + tau).

    Attributes
    ----------
    contact : str
        ``"bonded"`` (keeping the wheel on the road) or ``"unilateral"`` (flight allowed).
    tau : float
        The least largest relative violation of the travel and force limits.
    limits : ControlLimits
        The limits in force.
    """

    contact: str
    tau: float
    limits: ControlLimits

    @property
    def travel_needed(self) -> float:
        return float(self.limits.travel_max) * (1.0 + self.tau)  # type: ignore[arg-type]

    @property
    def force_needed(self) -> float:
        return float(self.limits.u_max) * (1.0 + self.tau)  # type: ignore[arg-type]

    def message(self) -> str:
        how = "keeping the wheel on the road" if self.contact == "bonded" else "even letting the wheel fly"
        return (f"{how} needs {self.travel_needed:.3f} m of travel (limit {self.limits.travel_max:.3f} m) and "
                f"{self.force_needed / 1e3:.2f} kN of force (limit {self.limits.u_max / 1e3:.2f} kN), {100 * self.tau:.1f} % more of both")  # fmt: skip

    def as_dict(self) -> dict[str, Any]:
        return {"contact": self.contact, "tau": self.tau, "travel_needed_m": self.travel_needed, "force_needed_N": self.force_needed,
                "message": self.message()}  # fmt: skip


class PreviewInfeasible(InfeasibleError):
    """No solution within the limits; ``reports`` hold the least violations found."""

    def __init__(self, reports: list[LeastViolation]) -> None:
        self.reports = reports
        super().__init__("the limits admit no solution: " + "; ".join(r.message() for r in reports))


@dataclass(frozen=True)
class PreviewResult:
    """A full-preview (or hybrid) OCP solution with its replay on the hybrid simulator."""

    solution: OCPSolution
    contact: str  # the contact law: "bonded" (wheel kept on the road) or "unilateral" (smoothed: the hybrid OCP)
    replay: SimulationResult
    check: ReplayCheck
    limits: ControlLimits
    solves: list[dict[str, Any]] = field(default_factory=list)
    keeping_contact: LeastViolation | None = None  # why contact could not be kept, if it could not
    smooth_cost: float | None = None  # the smooth-contact objective, where the multi-phase OCP refined it

    @property
    def hybrid(self) -> bool:
        return self.contact != "bonded"


def _predicted_events(plant: Plant, sol: OCPSolution, eps: float) -> list[tuple[float, str]]:
    """Switches of the OCP trajectory: sign changes of min(k2 dz, Q) (contact iff positive),
    located by linear interpolation between nodes."""
    U = np.append(sol.U[0], sol.U[0, -1])
    out = plant.evaluate(sol.X, U, sol.t, eps)
    g = np.minimum(plant.params.vehicle.k2 * out["dz"], out["Q_if_contact"])
    events = []
    for k in range(g.size - 1):
        if (g[k] > 0) != (g[k + 1] > 0):
            t = sol.t[k] + (sol.t[k + 1] - sol.t[k]) * g[k] / (g[k] - g[k + 1])
            events.append((float(t), "lift-off" if g[k] > 0 else "touch-down"))
    return events


@checked()
def replay_check(plant: Plant, sol: OCPSolution, replay: SimulationResult, predicted: list[tuple[float, str]]) -> ReplayCheck:
    """Compare the replay with the prediction (see module docstring)."""
    observed = [(e.t, e.name) for e in replay.switches]
    if [k for _, k in observed] == [k for _, k in predicted]:
        time_error = max((abs(a - b) for (a, _), (b, _) in zip(observed, predicted)), default=0.0)
    else:
        time_error = float("inf")
    X = sample(replay, sol.t)
    displacement = float(np.max(np.abs(X[:2] - sol.X[:2])))
    passed = time_error <= REPLAY_TIME_TOL and displacement <= REPLAY_DISPLACEMENT_TOL
    return ReplayCheck(predicted, observed, time_error, displacement, passed)


#: Relative violation below which the limits count as met.
FEASIBLE = 1e-6
#: The constraints a least-violation problem relaxes: the limits a designer can change.
LIMITS = ("travel", CONTROL_BOUNDS)


@checked()
def least_violation(
    ocp: OptimalControl, disc: Discretisation, X_guess: np.ndarray, U_guess: np.ndarray | None, p: np.ndarray, compiled: bool
) -> OCPSolution:
    """The least-violation problem of ``ocp``: the smallest tau such that travel and force limits
    times (1 + tau) admit a solution."""
    nlp = ocp.transcribe(disc, relax=LIMITS, compiled=compiled, max_iter=30)
    return nlp.solution(nlp.run(nlp.initial(X_guess, U_guess), p=p))


@checked()
def solve_structured(ocp: OptimalControl, disc: Discretisation, X_guess: np.ndarray, compiled: bool | None) -> dict[str, Any]:
    """The contact-keeping OCP by the Gauss-Newton SQP on the structured QP, from ``X_guess``: its
    report, with the checked ``"solution"`` where it returned one (else the reason)."""
    problem = StructuredProblem(ocp, disc, compiled)
    try:
        sol = problem.solution(problem.solve(problem.initial(X_guess), max_iter=STRUCTURED_MAX_ITER))
    except InfeasibleError as exc:
        return {"contact": "bonded", "problem": "structured", "status": str(exc)}
    return {"contact": "bonded", "problem": "structured", "compiled": problem.compiled, **sol.report(), "solution": sol}


#: Gauss-Newton SQP iterations of the structured OCP before the least-violation path decides
#: (3-5 where it converges, measured).
STRUCTURED_MAX_ITER = 30


@checked()
def solve_full_preview(
    case: ControlCase,
    discretisation: Discretisation | None = None,
    hybrid: str = "auto",
    cache: Cache | None = None,
    method: str = "structured",
    compiled: bool | None = None,
) -> PreviewResult:
    """Solve the full-preview OCP over the bump and replay it on the hybrid simulator.

    Parameters
    ----------
    case : ControlCase
        Vehicle, road, speed and horizon, structure, the limits in force, the objective's weights,
        the horizon and grid (``ControllerSettings``), ``compiled`` (compile the interval Function
        and its Jacobian, cached on disk).
    discretisation : Discretisation, optional
        ``MultipleShooting`` (default, 3 RK4 steps per interval) or ``Collocation``.
    hybrid : {"auto", "never", "always"}
        ``"auto"``: solve the hybrid OCP where keeping contact is infeasible; ``"never"``: report
        the least violation there; ``"always"``: solve the hybrid OCP directly.
    cache : Cache, optional
        Where built models are kept (default :data:`wheelhop.model.cache.default_cache`).
    method : {"structured", "transcription"}
        The contact-keeping OCP by the Gauss-Newton SQP on the structured QP
        (:mod:`wheelhop.ocp.structured`; where it does not return a verified solution, the
        transcription's least-violation path below decides), or CasADi's SQP on the whole NLP.
    compiled : bool or None
        Compile the stage Functions (cached on disk); ``None``: the case's ``compiled`` where it is
        True, else the structured method's stage Functions where a C compiler exists (the
        transcription's are compiled only with ``True``).

    Raises
    ------
    PreviewInfeasible
        Where the limits admit no solution; it carries the least violation.
    """
    if hybrid not in ("auto", "never", "always"):
        raise ParameterError("hybrid", hybrid, "must be 'auto', 'never' or 'always'")
    if method not in ("structured", "transcription"):
        raise ParameterError("method", method, "must be 'structured' or 'transcription'")
    cache = default_cache if cache is None else cache
    params, scenario, structure, limits, weights, settings = case.params, case.scenario, case.structure, case.limits, case.weights, case.settings
    compiled = (case.compiled or None) if compiled is None else compiled
    disc = discretisation or MultipleShooting()
    grid = horizon_grid(scenario, settings)
    passive = simulate(params, scenario, structure=structure, contact="bonded", cache=cache)
    X_guess = sample(passive, grid)
    solves: list[dict[str, Any]] = []
    reports: list[LeastViolation] = []
    if hybrid != "always":
        plant = Plant(params, scenario, structure, "bonded", cache, case.static)
        ocp = build_problem(plant, grid, limits, weights, keep_contact=True)
        if method == "structured":
            found = solve_structured(ocp, disc, X_guess, compiled)
            solves.append(found)
            if isinstance(found.get("solution"), OCPSolution):
                return _finish(case, plant, found.pop("solution"), solves, None, 1.0, cache)
        compiled = bool(compiled)
        nlp = ocp.transcribe(disc, compiled=compiled)
        relaxed = least_violation(ocp, disc, X_guess, None, plant.q, compiled)
        solves.append({"contact": "bonded", "problem": "least violation", "tau": relaxed.relaxation, **relaxed.report()})
        if relaxed.relaxation <= FEASIBLE:  # type: ignore[operator]
            sol = nlp.solution(nlp.run(nlp.initial(relaxed.X, relaxed.U)))
            solves.append({"contact": "bonded", **sol.report()})
            return _finish(case, plant, sol, solves, None, 1.0, cache)
        reports.append(LeastViolation("bonded", float(relaxed.relaxation), limits))  # type: ignore[arg-type]
        if hybrid == "never":
            raise PreviewInfeasible(reports)
    plant = Plant(params, scenario, structure, "unilateral", cache, case.static)
    ocp = build_problem(plant, grid, limits, weights, keep_contact=False)
    # IPOPT with the exact Hessian: the smooth contact switch curves the dynamics, and the
    # Gauss-Newton SQP does not converge on it (measured: 100+ iterations at eps = 2000 N).
    nlp = ocp.transcribe(disc, solver="ipopt", max_iter=500)
    guess: tuple[np.ndarray, np.ndarray | None] = (X_guess, None)
    keeping_contact = reports[0] if reports else None
    best: PreviewResult | None = None
    for eps in [*HOMOTOPY, settings.contact_smoothing]:
        try:
            sol = nlp.solution(nlp.run(nlp.initial(*guess), p=plant.with_eps(eps)))
        except InfeasibleError:
            relaxed = least_violation(ocp, disc, *guess, plant.with_eps(eps), compiled)
            solves.append({"contact": "unilateral", "eps_N": eps, "problem": "least violation", "tau": relaxed.relaxation})
            reports.append(LeastViolation("unilateral", float(relaxed.relaxation), limits))  # type: ignore[arg-type]
            raise PreviewInfeasible(reports) from None
        solves.append({"contact": "unilateral", "eps_N": eps, **sol.report()})
        guess = (sol.X, sol.U)
        if eps > HOMOTOPY[-1]:
            continue
        # From eps = 100 N on, the smooth solution gives the mode sequence the multi-phase OCP
        # refines on the exact hybrid dynamics; the homotopy goes on only if that fails.
        smooth = _finish(case, plant, sol, solves, keeping_contact, eps, cache)
        if smooth.check.passed:
            return smooth
        refined = _refine(case, plant, smooth, disc, cache)
        if refined is not None and refined.check.passed:
            return refined
        candidates = [c for c in (best, smooth, refined) if c is not None]
        best = min(candidates, key=lambda c: (not c.check.passed, c.check.displacement_error))
    return best  # type: ignore[return-value]


def _replay(case: ControlCase, sol: OCPSolution, cache: Cache | None) -> SimulationResult:
    """The solution's force, held over each interval, on the hybrid simulator (unilateral law)."""
    actuator = PiecewiseConstantForce(sol.t[:-1], sol.U[0], sol.t[-1])
    return simulate(case.params, case.scenario, structure=case.structure, contact="unilateral", actuator=actuator, cache=cache)


def _refine(case: ControlCase, plant: Plant, smooth: PreviewResult, disc: Discretisation, cache: Cache | None) -> PreviewResult | None:
    """The smooth hybrid solution refined by the multi-phase OCP, if it solves (its violation
    measured) and its replay passes where the smooth one's did not."""
    sol = smooth.solution
    kinks = plant.scenario.kink_times()
    eps = smooth.solves[-1].get("eps_N", case.settings.contact_smoothing)
    phases = phases_of(sol, plant, eps, kinks, case.settings.ocp_dt)
    try:
        refined, events = solve_multiphase(plant, phases, sol.X, sol.t, sol.U[0], case.limits, case.weights, getattr(disc, "substeps", 3))
    except InfeasibleError as exc:
        smooth.solves.append({"contact": "unilateral", "problem": "multi-phase", "status": str(exc)})
        return None
    replay = _replay(case, refined, cache)
    check = replay_check(plant, refined, replay, events)
    solves = [*smooth.solves, {"contact": "unilateral", "problem": "multi-phase", "phases": len(phases), **refined.report()}]
    if not check.passed and check.displacement_error >= smooth.check.displacement_error:
        smooth.solves.append(solves[-1])
        return None
    return PreviewResult(refined, "unilateral", replay, check, case.limits, solves, smooth.keeping_contact, smooth_cost=sol.cost)


def _finish(
    case: ControlCase, plant: Plant, sol: OCPSolution, solves: list[dict[str, Any]], keeping_contact: LeastViolation | None, eps: float,
    cache: Cache | None,
) -> PreviewResult:  # fmt: skip
    replay = _replay(case, sol, cache)
    bonded = plant.contact_law.name == "bonded"
    predicted = [] if bonded else _predicted_events(plant, sol, eps)
    check = replay_check(plant, sol, replay, predicted)
    return PreviewResult(sol, plant.contact_law.name, replay, check, case.limits, solves, keeping_contact)
