"""The plant's optimal control problem, written once: the residual of the objective, the travel
and tyre-force constraints, the force bounds and the terminal term, on a
:class:`~wheelhop.ocp.optimal.plant.Plant`. The full-preview OCP and its hybrid and multi-phase
variants (:mod:`wheelhop.ocp.optimal.preview`, :mod:`wheelhop.ocp.optimal.multiphase`) and the
NMPC (:mod:`wheelhop.ocp.controllers.nmpc`) all build their problems here::

    minimise   integral (acc^2 + w_u u^2 + w_Q (Q - Q0)^2) dt + w_T (E(x_end) - E(x0))
    subject to |u| <= u_max, |travel - travel0| <= travel_max, and, to keep the wheel on the road,
               Q >= Q_min at every node and every interior point of the scheme.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.ocp.optimal.optimal_control import OptimalControl, PathConstraint
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.settings import ControlLimits, ControlWeights

#: The names of the problem's path constraints.
TRAVEL, TYRE_FORCE = "travel", "tyre force"


@checked()
def stage_terms(
    plant: Plant, outputs: ca.Function, limits: ControlLimits, Q_floor: float | None, soft: tuple[float, float] | None = None
) -> tuple[ca.Function, list[PathConstraint]]:
    """The residual r = (acc, u, Q - Q0) (weighed by :func:`residual_weights`) and the path
    constraints (travel; with ``Q_floor`` [N], the tyre force Q_if_contact >= Q_floor) of the
    plant with these ``outputs`` (the plant's own, or those of one contact state)."""
    x, u, t, q = ca.SX.sym("x", plant.nx), ca.SX.sym("u"), ca.SX.sym("t"), ca.SX.sym("q", plant.q.size)
    acc, Q, Q_raw, travel, _, _ = outputs(x, u, t, q)
    residual = ca.Function("residual", [x, u, t, q], [ca.vertcat(acc, u, Q - plant.static_load(q))])
    constraints = [PathConstraint(TRAVEL, ca.Function("travel", [x, u, t, q], [travel - plant.static_travel(q)]),
                                  -limits.travel_max, limits.travel_max, scale=limits.travel_max, soft=soft)]  # fmt: skip
    if Q_floor is not None:
        constraints.append(PathConstraint(TYRE_FORCE, ca.Function("tyre", [x, u, t, q], [Q_raw]), Q_floor, np.inf, scale=plant.Q0, soft=soft))
    return residual, constraints


@checked()
def residual_weights(weights: ControlWeights) -> np.ndarray:
    """W_r of the residual (acc, u, Q - Q0): (1, sqrt(w_u), sqrt(w_Q))."""
    return np.array([1.0, np.sqrt(weights.w_u), np.sqrt(weights.w_Q)])


@checked()
def energy_terminal(plant: Plant, weights: ControlWeights) -> ca.Function:
    """w_T (E(x) - E(x0)): the energy left at the end of the horizon."""
    x, t, q = ca.SX.sym("x", plant.nx), ca.SX.sym("t"), ca.SX.sym("q", plant.q.size)
    return ca.Function("terminal", [x, t, q], [weights.w_T * (plant.energy(x) - plant.E0)])


@checked()
def build_problem(
    plant: Plant,
    grid: np.ndarray,
    limits: ControlLimits,
    weights: ControlWeights,
    keep_contact: bool,
    soft: tuple[float, float] | None = None,
    terminal: ca.Function | None = None,
    p: np.ndarray | None = None,
    x_scale: np.ndarray | None = None,
) -> OptimalControl:
    """The OCP of the module docstring on a plant and grid (``grid`` the start time alone for a
    problem of stages), with resolved limits; its parameter vector is the plant's q = [base, eps]
    (default value: eps = 1 N).

    ``keep_contact`` adds Q >= Q_min; ``soft`` makes the travel and tyre-force constraints soft
    with these (L1, quadratic) penalties; ``terminal`` replaces the energy term (the NMPC's
    cost-to-go).
    """
    residual, constraints = stage_terms(plant, plant.outputs, limits, limits.Q_min if keep_contact else None, soft)
    return OptimalControl(
        plant.f, grid, residual, plant.x0, terminal=energy_terminal(plant, weights) if terminal is None else terminal,
        u_bounds=(np.array([-limits.u_max]), np.array([limits.u_max])), constraints=constraints,
        p=plant.with_eps(1.0) if p is None else p, u_scale=np.array([limits.u_max]), residual_weights=residual_weights(weights),
        x_scale=x_scale,
    )  # fmt: skip
