"""The preview-control study: every controller over the same bump, on the hybrid simulator."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from wheelhop.analysis.progress import progress
from wheelhop.model.errors import InfeasibleError, ParameterError
from wheelhop.model.parameters import ControlLimits, ControllerSettings, ControlWeights, Parameters
from wheelhop.model.result import SimulationResult
from wheelhop.model.roads import ParabolicBump, RoadProfile
from wheelhop.model.simulate import simulate
from wheelhop.ocp.controllers import CONTROLLERS, LQR, MPC, PreviewLQR, Skyhook
from wheelhop.ocp.preview import PreviewResult, solve_full_preview


def control_cost(result: SimulationResult, weights: ControlWeights) -> float:
    """integral (acc^2 + w_u u^2 + w_Q (Q - Q0)^2) dt over the run, from the output points."""
    v = result.params.vehicle
    Q0 = (v.m1 + v.m2) * result.params.g
    rate = result.body_acc**2 + weights.w_u * result.u**2 + weights.w_Q * (result.Q - Q0) ** 2
    return float(np.trapezoid(rate, result.t))


def actuator_energy(result: SimulationResult) -> float:
    """integral |u (u1' - u2')| dt [J]: the mechanical energy the actuator handles."""
    n = result.n
    power = result.u * (result.x[:, n] - result.x[:, n + 1])
    return float(np.trapezoid(np.abs(power), result.t))


def metrics(name: str, result: SimulationResult, weights: ControlWeights) -> dict[str, Any]:
    """The figures ``wheelhop preview`` reports for one controller."""
    return {
        "controller": name,
        "acc_rms": result.acc_rms,
        "acc_peak": result.acc_peak,
        "Q_rms": result.Q_rms,
        "Q_min": result.Q_min,
        "t_lc": result.t_lc,
        "lift_offs": result.lift_offs,
        "travel_max": result.travel_max,
        "u_max": float(np.max(np.abs(result.u))),
        "energy": actuator_energy(result),
        "cost": control_cost(result, weights),
    }


def run_controller(
    name: str,
    params: Parameters,
    road: RoadProfile,
    limits: ControlLimits,
    weights: ControlWeights,
    settings: ControllerSettings,
) -> tuple[SimulationResult | None, dict[str, Any]]:
    """Run one controller over the road (unilateral contact); the OCP is solved and replayed."""
    extra: dict[str, Any] = {}
    if name == "passive":
        actuator = None
    elif name == "skyhook":
        actuator = Skyhook(params, road, limits, settings)
    elif name == "lqr":
        actuator = LQR(params, road, limits, weights)
    elif name == "preview-lqr":
        actuator = PreviewLQR(params, road, limits, weights, settings)
    elif name == "mpc":
        actuator = MPC(params, road, limits, weights, settings)
    elif name == "ocp":
        try:
            preview: PreviewResult = solve_full_preview(params, road, limits, weights, settings)
        except InfeasibleError as exc:
            return None, {"controller": "ocp", "status": "infeasible", "reason": str(exc)}
        extra = {
            "status": "solved",
            "hybrid": preview.hybrid,
            "solves": preview.solves,
            "replay_check": preview.check.as_dict(),
        }
        if preview.infeasible_reason:
            extra["keeping_contact"] = f"infeasible: {preview.infeasible_reason}"
        return preview.replay, {**metrics("ocp", preview.replay, weights), **extra}
    else:
        raise ParameterError("--controller", name, f"must be one of {', '.join(CONTROLLERS)}")
    result = simulate(params, road, contact="unilateral", actuator=actuator)
    if isinstance(actuator, MPC):
        times = np.array(actuator.stats.solve_times)
        extra = {"mpc_step_median_s": float(np.median(times)), "mpc_max_slack": actuator.stats.max_slack}
    return result, {**metrics(name, result, weights), **extra}


def preview_study(
    params: Parameters,
    controllers: Sequence[str] = CONTROLLERS,
    road: RoadProfile | None = None,
    limits: ControlLimits | None = None,
    weights: ControlWeights | None = None,
    settings: ControllerSettings | None = None,
    show_progress: bool = True,
) -> tuple[list[dict[str, Any]], dict[str, SimulationResult]]:
    """Every requested controller over the road; returns the metrics and the runs by name."""
    for name in controllers:
        if name not in CONTROLLERS:
            raise ParameterError("--controller", name, f"must be one of {', '.join(CONTROLLERS)}")
    road = road or ParabolicBump.from_parameters(params)
    limits, weights, settings = limits or ControlLimits(), weights or ControlWeights(), settings or ControllerSettings()
    rows, runs = [], {}
    for name in progress(list(controllers), "controllers", show_progress):
        result, row = run_controller(name, params, road, limits, weights, settings)
        rows.append(row)
        if result is not None:
            runs[name] = result
    return rows, runs
