"""The plant's optimal control problem, written once: the residual of the objective, the travel
and tyre-force constraints, the force bounds and the terminal term, on a
:class:`~wheelhop.ocp.optimal.plant.Plant` (the quarter car) or an
:class:`~wheelhop.ocp.optimal.axle_plant.AxlePlant` (a vehicle with axles, an actuator at each: the
quarter car is its one-axle case). The full-preview OCP and its hybrid and multi-phase variants
(:mod:`wheelhop.ocp.optimal.preview`, :mod:`wheelhop.ocp.optimal.multiphase`, and for the axles
:mod:`wheelhop.ocp.optimal.axle_preview`) and the NMPC (:mod:`wheelhop.ocp.controllers.nmpc`)
all build their problems here::

    minimise   integral sum_i (acc_i^2 + w_u u_i^2 + w_Q (Q_i - Q0_i)^2) dt + w_T (E(x_end) - E(x0))
    subject to |u_i| <= u_max,i, |travel_i - travel0_i| <= travel_max,i, and, to keep the wheels
               on the road, Q_i >= Q_min,i at every node and every interior point of the scheme,

acc_i the body's acceleration above axle i (the quarter car's body acceleration), the limits per
axle (:class:`~wheelhop.ocp.settings.AxleLimits`; a :class:`~wheelhop.ocp.settings.ControlLimits`
holds at every axle).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.ocp.optimal.axle_plant import AxlePlant
from wheelhop.ocp.optimal.optimal_control import OptimalControl, PathConstraint
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.settings import AxleLimits, ControlLimits, ControlWeights

#: The names of the problem's path constraints.
TRAVEL, TYRE_FORCE = "travel", "tyre force"


@checked()
def per_axle(plant: Plant | AxlePlant, limits: ControlLimits | AxleLimits) -> AxleLimits:
    """The limits at each of the plant's ``nu`` actuated axles (a ControlLimits at every axle)."""
    return limits if isinstance(limits, AxleLimits) else AxleLimits.of(limits, plant.nu)


@checked()
def stage_terms(
    plant: Plant | AxlePlant,
    outputs: ca.Function,
    limits: ControlLimits | AxleLimits,
    Q_floor: float | np.ndarray | None,
    soft: tuple[float, float] | None = None,
) -> tuple[ca.Function, list[PathConstraint]]:
    """The residual r = (acc, u, Q - Q0) (each per axle; weighed by :func:`residual_weights`) and
    the path constraints (travel; with ``Q_floor`` [N], one or one per axle, the tyre forces
    Q_if_contact >= Q_floor) of the plant with these ``outputs`` (the plant's own, or those of one
    contact state)."""
    bounds = per_axle(plant, limits)
    x, u, t, q = ca.SX.sym("x", plant.nx), ca.SX.sym("u", plant.nu), ca.SX.sym("t"), ca.SX.sym("q", plant.q.size)
    acc, Q, Q_raw, travel, _, _ = outputs(x, u, t, q)
    residual = ca.Function("residual", [x, u, t, q], [ca.vertcat(acc, u, Q - plant.static_load(q))])
    travel_max = _value(bounds.travel_max)
    constraints = [PathConstraint(TRAVEL, ca.Function("travel", [x, u, t, q], [travel - plant.static_travel(q)]),
                                  -travel_max, travel_max, scale=float(np.max(travel_max)), soft=soft)]  # fmt: skip
    if Q_floor is not None:
        floor = _value(np.broadcast_to(np.asarray(Q_floor, dtype=float), (plant.nu,)))
        scale = float(np.mean(plant.Q0))
        constraints.append(PathConstraint(TYRE_FORCE, ca.Function("tyre", [x, u, t, q], [Q_raw]), floor, np.inf, scale=scale, soft=soft))
    return residual, constraints


def _value(values: tuple[float, ...] | np.ndarray) -> float | np.ndarray:
    """One axle's value as a number (the quarter car's constraints as they always were), else an array."""
    a = np.asarray(values, dtype=float)
    return float(a[0]) if a.size == 1 else a.copy()


@checked()
def residual_weights(weights: ControlWeights, n: int = 1) -> np.ndarray:
    """W_r of the residual (acc, u, Q - Q0), each of ``n`` axles: (1, sqrt(w_u), sqrt(w_Q)) repeated."""
    return np.repeat([1.0, np.sqrt(weights.w_u), np.sqrt(weights.w_Q)], n)


@checked()
def energy_terminal(plant: Plant | AxlePlant, weights: ControlWeights) -> ca.Function:
    """w_T (E(x) - E(x0)): the energy left at the end of the horizon."""
    x, t, q = ca.SX.sym("x", plant.nx), ca.SX.sym("t"), ca.SX.sym("q", plant.q.size)
    return ca.Function("terminal", [x, t, q], [weights.w_T * (plant.energy(x) - plant.E0)])


@checked()
def build_problem(
    plant: Plant | AxlePlant,
    grid: np.ndarray,
    limits: ControlLimits | AxleLimits,
    weights: ControlWeights,
    keep_contact: bool,
    soft: tuple[float, float] | None = None,
    terminal: ca.Function | None = None,
    p: np.ndarray | None = None,
    x_scale: np.ndarray | None = None,
) -> OptimalControl:
    """The OCP of the module docstring on a plant and grid (``grid`` the start time alone for a
    problem of stages), with resolved limits (one set for every axle, or per axle); its parameter
    vector is the plant's q = [base, eps] (default value: eps = 1 N).

    ``keep_contact`` adds Q_i >= Q_min,i; ``soft`` makes the travel and tyre-force constraints soft
    with these (L1, quadratic) penalties; ``terminal`` replaces the energy term (the NMPC's
    cost-to-go).
    """
    bounds = per_axle(plant, limits)
    u_max = np.array(bounds.u_max)
    residual, constraints = stage_terms(plant, plant.outputs, bounds, np.array(bounds.Q_min) if keep_contact else None, soft)
    return OptimalControl(
        plant.f, grid, residual, plant.x0, terminal=energy_terminal(plant, weights) if terminal is None else terminal,
        u_bounds=(-u_max, u_max), constraints=constraints,
        p=plant.with_eps(1.0) if p is None else p, u_scale=u_max, residual_weights=residual_weights(weights, plant.nu),
        x_scale=x_scale,
    )  # fmt: skip
