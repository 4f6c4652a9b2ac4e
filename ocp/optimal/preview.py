"""Full-preview optimal control of the active suspension across a bump, and its hybrid variant.

The road ahead is known over the whole horizon. The problem, on wheelhop's own symbolic model with
the actuator force u between body and wheel:

    minimise   integral (acc^2 + w_u u^2 + w_Q (Q - Q0)^2) dt + w_T (E(x_end) - E(x0))
    subject to |u| <= u_max, |travel - travel0| <= travel_max, and, to keep the wheel on the road,
               Q >= Q_min at every node (contact model "bonded", s = 1).

Where the limits make lift-off unavoidable, that problem is infeasible and the **hybrid OCP** is
solved instead: the contact state is replaced by a smooth switch of the state (see
:mod:`wheelhop.ocp.optimal.plant`), which reproduces the unilateral law as its width shrinks; the width
is reduced by homotopy (2000 N down to ``ControllerSettings.contact_smoothing``), each solve warm
started from the previous one. A smooth contact force was chosen over relaxed complementarity
and a multi-phase formulation because it needs no mode sequence guessed in advance (the number of
flights is not known), keeps the NLP the same size and lets IPOPT work as on the smooth problem;
its approximation is then checked where it matters, on the true hybrid dynamics.

Every solution is replayed on the IDAS hybrid simulator (unilateral law) with the optimal force
held over each interval; the replay must match the prediction: switch times within 1 ms and
displacements within 1 mm.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from wheelhop.model.errors import InfeasibleError, ParameterError
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.result import SimulationResult
from wheelhop.model.solvers.simulate import simulate
from wheelhop.ocp.optimal.actuators import PiecewiseConstantForce
from wheelhop.ocp.optimal.discretisation import Discretisation, MultipleShooting
from wheelhop.ocp.optimal.optimal_control import OCPSolution, OptimalControl, PathConstraint
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.settings import ControlLimits, ControllerSettings, ControlWeights

#: Tolerances of the replay check: switch times [s] and displacements [m].
REPLAY_TIME_TOL = 1e-3
REPLAY_DISPLACEMENT_TOL = 1e-3
HOMOTOPY = (2000.0, 500.0, 100.0)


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
class PreviewResult:
    """A full-preview (or hybrid) OCP solution with its replay on the hybrid simulator."""

    solution: OCPSolution
    contact: str  # the contact law: "bonded" (wheel kept on the road) or "unilateral" (smoothed: the hybrid OCP)
    replay: SimulationResult
    check: ReplayCheck
    solves: list[dict[str, Any]] = field(default_factory=list)
    infeasible_reason: str | None = None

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


def build_problem(
    plant: Plant,
    grid: np.ndarray,
    limits: ControlLimits,
    weights: ControlWeights,
    keep_contact: bool,
) -> OptimalControl:
    """The OCP of the module docstring on a plant and grid (the parameter p is the smoothing eps)."""
    x, u, t, p = ca.SX.sym("x", plant.nx), ca.SX.sym("u"), ca.SX.sym("t"), ca.SX.sym("p")
    acc, Q, Q_raw, travel, _, _ = plant.outputs(x, u, t, p)
    stage = ca.Function("stage", [x, u, t, p], [acc**2 + weights.w_u * u**2 + weights.w_Q * (Q - plant.Q0) ** 2])
    terminal = ca.Function("terminal", [x, p], [weights.w_T * (plant.energy(x) - plant.E0)])
    constraints = [
        PathConstraint("travel", ca.Function("travel", [x, u, t, p], [travel - plant.travel0]), -limits.travel_max,
                       limits.travel_max, scale=limits.travel_max)
    ]  # fmt: skip
    if keep_contact:
        constraints.append(PathConstraint("tyre force", ca.Function("tyre", [x, u, t, p], [Q_raw]), limits.Q_min, np.inf, scale=plant.Q0))
    f = ca.Function("f", [x, u, t, p], [plant.f(x, u, t, p)])
    return OptimalControl(
        f, grid, stage, plant.x0, terminal=terminal, u_bounds=(np.array([-limits.u_max]), np.array([limits.u_max])),
        constraints=constraints, p=np.array([1.0]), u_scale=np.array([limits.u_max]),
    )  # fmt: skip


def solve_full_preview(
    params: Parameters,
    scenario: Scenario | None = None,
    structure: Structure | None = None,
    limits: ControlLimits | None = None,
    weights: ControlWeights | None = None,
    settings: ControllerSettings | None = None,
    discretisation: Discretisation | None = None,
    hybrid: str = "auto",
) -> PreviewResult:
    """Solve the full-preview OCP over the bump and replay it on the hybrid simulator.

    Parameters
    ----------
    params : Parameters
        Vehicle and road beam.
    scenario : Scenario, optional
        Road, speed and horizon; default the paper's case.
    structure : Structure, optional
        Beam modes, pressure law, load width.
    limits, weights, settings : optional
        Actuator and travel limits, objective weights, horizon and grid.
    discretisation : Discretisation, optional
        ``MultipleShooting`` (default, 2 RK4 steps per interval) or ``Collocation``.
    hybrid : {"auto", "never", "always"}
        ``"auto"``: solve the hybrid OCP where keeping contact is infeasible; ``"never"``: raise
        :class:`InfeasibleError` there; ``"always"``: solve the hybrid OCP directly.
    """
    if hybrid not in ("auto", "never", "always"):
        raise ParameterError("hybrid", hybrid, "must be 'auto', 'never' or 'always'")
    scenario = scenario or Scenario()
    limits = limits or ControlLimits()
    weights = weights or ControlWeights()
    settings = settings or ControllerSettings()
    disc = discretisation or MultipleShooting()
    grid = horizon_grid(scenario, settings)
    passive = simulate(params, scenario, structure=structure, contact="bonded")
    X_guess = sample(passive, grid)
    solves: list[dict[str, Any]] = []
    reason = None
    if hybrid != "always":
        plant = Plant(params, scenario, structure, "bonded")
        try:
            sol = build_problem(plant, grid, limits, weights, keep_contact=True).solve(disc, X_guess)
            solves.append({"contact": "bonded", **sol.report()})
            return _finish(plant, sol, structure, solves, None, 1.0)
        except InfeasibleError as exc:
            if hybrid == "never":
                raise InfeasibleError(f"keeping the wheel on the road is infeasible with these limits: {exc}") from None
            reason = str(exc)
            solves.append({"contact": "bonded", "status": str(exc)})
    plant = Plant(params, scenario, structure, "unilateral")
    U_guess = None
    for eps in [*HOMOTOPY, settings.contact_smoothing]:
        ocp = build_problem(plant, grid, limits, weights, keep_contact=False)
        ocp.p = np.array([eps])
        sol = ocp.solve(disc, X_guess, U_guess)
        solves.append({"contact": "unilateral", "eps_N": eps, **sol.report()})
        X_guess, U_guess = sol.X, sol.U
    return _finish(plant, sol, structure, solves, reason, settings.contact_smoothing)


def _finish(
    plant: Plant, sol: OCPSolution, structure: Structure | None, solves: list[dict[str, Any]], reason: str | None, eps: float
) -> PreviewResult:
    actuator = PiecewiseConstantForce(sol.t[:-1], sol.U[0], sol.t[-1])
    replay = simulate(plant.params, plant.scenario, structure=structure, contact="unilateral", actuator=actuator)
    bonded = plant.contact_law.name == "bonded"
    predicted = [] if bonded else _predicted_events(plant, sol, eps)
    return PreviewResult(sol, plant.contact_law.name, replay, replay_check(plant, sol, replay, predicted), solves, reason)
