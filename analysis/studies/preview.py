"""The preview-control study: every controller over the same bump, on the hybrid simulator."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from wheelhop.analysis.studies.progress import progress
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters, to_kmh
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.result import SimulationResult
from wheelhop.model.solvers.simulate import simulate
from wheelhop.ocp.controllers.baselines import LQR, PreviewLQR, Skyhook
from wheelhop.ocp.controllers.mpc import MPC
from wheelhop.ocp.controllers.nmpc import NMPC
from wheelhop.ocp.optimal.preview import PreviewInfeasible, PreviewResult, solve_full_preview
from wheelhop.ocp.settings import ControlLimits, ControllerSettings, ControlWeights

#: The controllers the study can compare.
CONTROLLERS = ("passive", "skyhook", "lqr", "preview-lqr", "mpc", "nmpc", "ocp")
#: Those it compares by default (the NMPC takes about 50 s over 5 s at N = 5: asked for by name).
DEFAULT_CONTROLLERS = ("passive", "skyhook", "lqr", "preview-lqr", "mpc", "ocp")


def control_cost(result: SimulationResult, weights: ControlWeights) -> float:
    """integral (acc^2 + w_u u^2 + w_Q (Q - Q0)^2) dt over the run, from the output points."""
    Q0 = result.params.static_load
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
    scenario: Scenario,
    structure: Structure,
    limits: ControlLimits,
    weights: ControlWeights,
    settings: ControllerSettings,
    compiled: bool = False,
) -> tuple[SimulationResult | None, dict[str, Any]]:
    """Run one controller over the road (unilateral contact); the OCP is solved and replayed.
    ``limits`` may leave the force and travel limits unset (derived)."""
    limits = limits.resolved(params, scenario)
    extra: dict[str, Any] = {}
    common = (params, scenario, structure, limits)
    if name == "passive":
        actuator = None
    elif name == "skyhook":
        actuator = Skyhook(*common, settings)
    elif name == "lqr":
        actuator = LQR(*common, weights)
    elif name == "preview-lqr":
        actuator = PreviewLQR(*common, weights, settings)
    elif name == "mpc":
        actuator = MPC(*common, weights, settings)
    elif name == "nmpc":
        actuator = NMPC(*common, weights, settings, compiled=compiled)
    elif name == "ocp":
        try:
            preview: PreviewResult = solve_full_preview(params, scenario, structure, limits, weights, settings, compiled=compiled)
        except PreviewInfeasible as exc:
            return None, {"controller": "ocp", "status": "infeasible", "reason": str(exc),
                          "least_violation": [r.as_dict() for r in exc.reports]}  # fmt: skip
        extra = {
            "status": "solved",
            "hybrid": preview.hybrid,
            "multi_phase": preview.smooth_cost is not None,
            "ocp_cost": preview.solution.cost,
            "smooth_cost": preview.smooth_cost,
            "solves": preview.solves,
            "replay_check": preview.check.as_dict(),
        }
        if preview.keeping_contact is not None:
            extra["keeping_contact"] = f"infeasible: {preview.keeping_contact.message()}"
        return preview.replay, {**metrics("ocp", preview.replay, weights), **extra}
    else:
        raise ParameterError("controller", name, f"must be one of {', '.join(CONTROLLERS)}")
    result = simulate(params, scenario, structure=structure, contact="unilateral", actuator=actuator)
    if isinstance(actuator, MPC):
        times = np.array(actuator.stats.solve_times)
        extra = {"mpc_step_median_s": float(np.median(times)), "mpc_max_slack": actuator.stats.max_slack}
    if isinstance(actuator, NMPC):
        extra = {"nmpc": actuator.horizon.stats.summary()}
    return result, {**metrics(name, result, weights), **extra}


def preview_study(
    params: Parameters,
    controllers: Sequence[str] = DEFAULT_CONTROLLERS,
    scenario: Scenario | None = None,
    structure: Structure | None = None,
    limits: ControlLimits | None = None,
    weights: ControlWeights | None = None,
    settings: ControllerSettings | None = None,
    compiled: bool = False,
    show_progress: bool = True,
) -> tuple[list[dict[str, Any]], dict[str, SimulationResult]]:
    """Every requested controller over the road; returns the metrics and the runs by name."""
    for name in controllers:
        if name not in CONTROLLERS:
            raise ParameterError("controller", name, f"must be one of {', '.join(CONTROLLERS)}")
    scenario, structure = scenario or Scenario(), structure or Structure()
    limits, weights, settings = limits or ControlLimits(), weights or ControlWeights(), settings or ControllerSettings()
    rows, runs = [], {}
    for name in progress(list(controllers), "controllers", show_progress):
        result, row = run_controller(name, params, scenario, structure, limits, weights, settings, compiled)
        rows.append(row)
        if result is not None:
            runs[name] = result
    return rows, runs


def format_table(rows: list[dict[str, Any]], V: float, limits: ControlLimits) -> str:
    """The controllers' figures as text; the OCP with its replay check (``limits`` resolved)."""
    lines = [f"preview control over the road at {to_kmh(V):.1f} km/h; |u| <= {limits.u_max:g} N, "
             f"|travel| <= {limits.travel_max:g} m, Q >= {limits.Q_min:g} N",
             f"{'controller':<12} {'acc RMS':>8} {'acc peak':>9} {'Q min N':>9} {'T_LC s':>8} {'travel m':>9} {'|u| max N':>10} {'energy J':>9}"]  # fmt: skip
    for r in rows:
        if r.get("status") == "infeasible":
            lines.append(f"{r['controller']:<12} infeasible: {r['reason']}")
            continue
        lines.append(f"{r['controller']:<12} {r['acc_rms']:8.3f} {r['acc_peak']:9.2f} {r['Q_min'] if abs(r['Q_min']) >= 0.5 else 0.0:9.0f} {r['t_lc']:8.4f} "
                     f"{r['travel_max']:9.4f} {r['u_max']:10.0f} {r['energy']:9.1f}")  # fmt: skip
        if "nmpc" in r:
            n = r["nmpc"]
            lines.append(f"{'':<12} NMPC step median {1e3 * n['step_median_s']:.1f} ms (95 %: {1e3 * n['step_p95_s']:.1f}, worst "
                         f"{1e3 * n['step_max_s']:.1f}); soft limits relaxed at {n['soft_violation_samples']} samples, "
                         f"by up to {100 * n['soft_violation_max']:.1f} %")  # fmt: skip
        if "replay_check" in r:
            c = r["replay_check"]
            kind = "hybrid OCP (flight allowed)" if r["hybrid"] else "OCP keeping contact"
            if r.get("multi_phase"):
                kind += f", refined by the multi-phase OCP (objective {r['ocp_cost']:.3f}, smooth {r['smooth_cost']:.3f})"
            err = "-" if c["event_time_error_s"] is None else f"{1e3 * c['event_time_error_s']:.2f} ms"
            lines.append(f"{'':<12} {kind}; replay: switch times {err}, displacements {1e3 * c['displacement_error_m']:.3f} mm: "
                         f"{'passed' if c['passed'] else 'NOT within 1 ms / 1 mm'}")  # fmt: skip
    return "\n".join(lines)
