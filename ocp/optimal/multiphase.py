"""The multi-phase hybrid OCP: the smooth-contact solution refined on the exact hybrid dynamics.

The smooth contact switch of the hybrid OCP (:mod:`wheelhop.ocp.optimal.preview`) approximates
the unilateral law; its replay on the hybrid simulator can drift by a millimetre after a
touch-down. This refinement takes the mode sequence of the smooth solution and solves one phase
per contact or flight interval, each with the exact dynamics of its mode (s = 1 or s = 0):

- the switch instants are free: each phase's intervals are its duration / K_j (time-scaled
  phases); the road's kinks stay fixed phase boundaries, so that no interval straddles a jump of
  the road's rate;
- at a lift-off the tyre's spring-damper force Q = k2 dz + c2 dz' is zero; during contact it is
  >= 0;
- a flight in which the wheel rises above the road ends where dz = 0 (and contact then presses,
  Q >= 0); a flight in which it never does (dz > 0 throughout, the tyre merely unloaded) ends
  where Q = 0 again. Inside a flight no constraint holds the mode: it starts with Q < 0 and
  dz > 0 and goes on with dz < 0, and the unilateral law's flight condition, not (dz > 0 and
  Q > 0), is not smooth; an early touch-down would show in the replay check;
- the objective, limits and terminal term are the hybrid OCP's, warm started from its solution.

It is a problem of stages of the OCP layer (:meth:`OptimalControl.stage`), one stage per phase,
on the problem builder's cost, bounds and constraints (:mod:`wheelhop.ocp.optimal.problem`),
solved with IPOPT and the exact Hessian; its violation is measured like every other solution's,
and its replay must meet the 1 ms / 1 mm check.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.physics.contact import ContactState
from wheelhop.ocp.optimal.discretisation import MultipleShooting
from wheelhop.ocp.optimal.optimal_control import FreeTime, OCPSolution, OptimalControl, PathConstraint
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.optimal.problem import build_problem, stage_terms
from wheelhop.ocp.settings import ControlLimits, ControlWeights

#: The shortest phase [s].
MIN_PHASE = 5e-4


@dataclass(frozen=True)
class Phase:
    """One phase: its contact state, whether its start and end are free switch instants, how a
    flight is held (``"dz"``: the wheel above the road; ``"Q"``: the tyre unloaded), and its
    number of intervals."""

    state: ContactState
    start: float
    end: float
    free_start: bool
    free_end: bool
    flight_kind: str
    intervals: int


@checked()
def phases_of(sol: OCPSolution, plant: Plant, eps: float, kinks: list[float], dt: float) -> list[Phase]:
    """The phases of a smooth hybrid solution: its switches (sign changes of min(k2 dz, Q)) and
    the road's kinks split the horizon; each phase gets about duration / dt intervals."""
    U = np.append(sol.U[0], sol.U[0, -1])
    out = plant.evaluate(sol.X, U, sol.t, eps)
    k2 = plant.params.vehicle.k2
    g = np.minimum(k2 * out["dz"], out["Q_if_contact"])
    switches = []
    for k in range(g.size - 1):
        if (g[k] > 0) != (g[k + 1] > 0):
            switches.append(float(sol.t[k] + (sol.t[k + 1] - sol.t[k]) * g[k] / (g[k] - g[k + 1])))
    fixed = [t for t in kinks if sol.t[0] < t < sol.t[-1] and all(abs(t - s) > 2 * MIN_PHASE for s in switches)]
    marks = sorted([(t, True) for t in switches] + [(t, False) for t in fixed])
    bounds = [(float(sol.t[0]), False), *marks, (float(sol.t[-1]), False)]
    phases = []
    for (a, free_a), (b, free_b) in zip(bounds[:-1], bounds[1:]):
        inside = (sol.t > a) & (sol.t < b)
        mid = 0.5 * (a + b)
        state = ContactState.CONTACT if np.interp(mid, sol.t, g) > 0 else ContactState.FLIGHT
        kind = "dz" if not inside.any() or np.median(out["dz"][inside]) <= 0 else "Q"
        phases.append(Phase(state, a, b, free_a, free_b, kind, max(2, int(round((b - a) / dt)))))
    return phases


@checked()
def multiphase_problem(plant: Plant, phases: list[Phase], limits: ControlLimits, weights: ControlWeights) -> OptimalControl:
    """The multi-phase OCP as a problem of stages (:meth:`OptimalControl.stage`): the problem of
    :func:`~wheelhop.ocp.optimal.problem.build_problem` (cost, bounds, terminal term), one stage
    per phase with the exact dynamics of its contact state, Q >= 0 in contact, and the switching
    condition at each free end."""
    ocp = build_problem(plant, np.array([phases[0].start]), limits, weights, keep_contact=False, p=plant.q)
    x, u, t, q = ca.SX.sym("x", plant.nx), ca.SX.sym("u"), ca.SX.sym("t"), ca.SX.sym("q", plant.q.size)
    _, _, Q_raw, _, dz, _ = plant.in_state(ContactState.CONTACT)[1](x, u, t, q)
    unloaded = PathConstraint("switch: Q = 0", ca.Function("Q_switch", [x, u, t, q], [Q_raw]), 0.0, 0.0, scale=plant.Q0)
    landed = PathConstraint("switch: dz = 0", ca.Function("dz_switch", [x, u, t, q], [dz]), 0.0, 0.0)
    for ph in phases:
        f, outputs = plant.in_state(ph.state)
        contact = ph.state is ContactState.CONTACT
        residual, constraints = stage_terms(plant, outputs, limits, 0.0 if contact else None)
        ends: tuple[PathConstraint, ...] = ()
        if ph.free_end:
            ends = (unloaded,) if contact or ph.flight_kind == "Q" else (landed,)
        ocp.stage(ph.intervals, FreeTime(ph.end) if ph.free_end else ph.end, f, constraints, ends, residual,
                  MIN_PHASE if ph.free_start or ph.free_end else 0.0)  # fmt: skip
    return ocp


@checked()
def solve_multiphase(
    plant: Plant, phases: list[Phase], X_guess: np.ndarray, t_guess: np.ndarray, U_guess: np.ndarray,
    limits: ControlLimits, weights: ControlWeights, substeps: int = 3,
) -> tuple[OCPSolution, list[tuple[float, str]]]:  # fmt: skip
    """Solve the multi-phase OCP (see the module docstring) from the smooth solution (t_guess,
    X_guess, U_guess); returns the solution on the nodes of all phases (the nodes where phases
    meet appear once), its violation measured, and its switches (time, name).

    Raises
    ------
    InfeasibleError
        If IPOPT does not succeed, or the solution violates a constraint or a switching
        condition.
    """
    ocp = multiphase_problem(plant, phases, limits, weights)
    guess = []
    for ph in phases:
        tg = np.linspace(ph.start, ph.end, ph.intervals + 1)
        X = np.array([np.interp(tg, t_guess, X_guess[i]) for i in range(plant.nx)])
        guess.append((tg, X, np.interp(tg[:-1], t_guess[:-1], U_guess)[None, :]))
    solution = ocp.solve_stages(guess, MultipleShooting(substeps))
    events = [(float(end), "lift-off" if ph.state is ContactState.CONTACT else "touch-down")
              for ph, end in zip(phases, solution.stage_ends) if ph.free_end]  # fmt: skip
    return dataclasses.replace(solution, discretisation=f"multi-phase {solution.discretisation}"), events
