"""The preview-control study: every controller over the same bump, on the hybrid simulator."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from wheelhop.analysis.studies.progress import progress
from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache, default_cache
from wheelhop.model.physics.parameters import to_kmh
from wheelhop.model.solvers.result import SimulationResult
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.base import CONTROLLERS, Controller  # the package's import registers the built-in controllers
from wheelhop.ocp.settings import ControlLimits, ControlWeights


@checked()
def control_cost(result: SimulationResult, weights: ControlWeights) -> float:
    """integral (acc^2 + w_u u^2 + w_Q (Q - Q0)^2) dt over the run, from the output points."""
    Q0 = result.params.static_load
    rate = result.body_acc**2 + weights.w_u * result.u**2 + weights.w_Q * (result.Q - Q0) ** 2
    return float(np.trapezoid(rate, result.t))


@checked()
def actuator_energy(result: SimulationResult) -> float:
    """integral |u (u1' - u2')| dt [J]: the mechanical energy the actuator handles."""
    n = result.n
    power = result.u * (result.x[:, n] - result.x[:, n + 1])
    return float(np.trapezoid(np.abs(power), result.t))


@checked()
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


@checked()
def run_controller(name: str, case: ControlCase, cache: Cache | None = None) -> tuple[SimulationResult | None, dict[str, Any]]:
    """Run the controller registered as ``name`` (:data:`CONTROLLERS`) over the case's road
    (unilateral contact); the OCP is solved and replayed. Returns the run (None where the OCP is
    infeasible) and its row: :func:`metrics`, the controller's own figures and, where it times its
    steps, ``timings`` and ``method``."""
    controller: Controller = CONTROLLERS[name](case, cache=cache)
    result, extra = controller.run()
    stats = getattr(controller, "stats", None)
    if isinstance(stats, dict) and "timings" in stats:
        extra = {**extra, "timings": stats["timings"], "method": stats.get("method")}
    if result is None:
        return None, {"controller": name, **extra}
    return result, {**metrics(name, result, case.weights), **extra}


@checked()
def preview_study(
    case: ControlCase,
    controllers: Sequence[str] | None = None,
    cache: Cache | None = None,
    show_progress: bool = True,
) -> tuple[list[dict[str, Any]], dict[str, SimulationResult]]:
    """Every requested controller (names of :data:`CONTROLLERS`; None: every registered one, in
    the order registered) over the case's road; returns the metrics and the runs by name.
    ``cache`` defaults to :data:`wheelhop.model.cache.default_cache`."""
    controllers = CONTROLLERS.names() if controllers is None else tuple(controllers)
    for name in controllers:
        CONTROLLERS.get(name)  # an unknown name is refused before anything runs
    cache = default_cache if cache is None else cache
    rows, runs = [], {}
    for name in progress(list(controllers), "controllers", show_progress):
        result, row = run_controller(name, case, cache)
        rows.append(row)
        if result is not None:
            runs[name] = result
    return rows, runs


@checked()
def format_table(rows: list[dict[str, Any]], V: float, limits: ControlLimits) -> str:
    """The controllers' figures as text; the OCP with its replay check, a controller that times its
    steps with its step times (``limits`` the case's, resolved)."""
    lines = [f"preview control over the road at {to_kmh(V):.1f} km/h; |u| <= {limits.u_max:g} N, "
             f"|travel| <= {limits.travel_max:g} m, Q >= {limits.Q_min:g} N",
             f"{'controller':<12} {'acc RMS':>8} {'acc peak':>9} {'Q min N':>9} {'T_LC s':>8} {'travel m':>9} {'|u| max N':>10} {'energy J':>9}"]  # fmt: skip
    for r in rows:
        if r.get("status") == "infeasible":
            lines.append(f"{r['controller']:<12} infeasible: {r['reason']}")
            continue
        lines.append(f"{r['controller']:<12} {r['acc_rms']:8.3f} {r['acc_peak']:9.2f} {r['Q_min'] if abs(r['Q_min']) >= 0.5 else 0.0:9.0f} {r['t_lc']:8.4f} "
                     f"{r['travel_max']:9.4f} {r['u_max']:10.0f} {r['energy']:9.1f}")  # fmt: skip
        if "timings" in r:
            tm = r["timings"]
            parts = [f"{part} median {1e3 * tm[part]['median']:.1f} ms (95 %: {1e3 * tm[part]['p95']:.1f}, worst {1e3 * tm[part]['max']:.1f})"
                     for part in ("step", "prep", "feedback") if part in tm]  # fmt: skip
            lines.append(f"{'':<12} {r.get('method') or 'steps'}: " + "; ".join(parts))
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
