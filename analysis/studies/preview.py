"""The preview-control study: every controller over the same bump, on the hybrid simulator.

For a case with a vehicle with axles (``ControlCase.build(..., vehicle=...)``) the controllers that
apply to it (:meth:`~wheelhop.ocp.controllers.base.Controller.applies`) run on the crossing model's
rigid road, and each row carries ``pitch_acc_rms`` and ``axles``: front first, each axle's
``Q_rms``, ``Q_min``, ``travel`` (the largest |travel - travel0|), ``u_rms``, ``lift_offs`` and
``t_lc`` (:func:`axle_metrics`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from wheelhop.analysis.studies.progress import progress
from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache, default_cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.axles import BodiesOnAxles
from wheelhop.model.physics.parameters import to_kmh
from wheelhop.model.solvers.crossing_result import CrossingResult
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
def body_accelerations(vehicle: BodiesOnAxles, y: np.ndarray, u: np.ndarray, g: float) -> np.ndarray:
    """The bodies' q'' (n, nq) [m/s^2, rad/s^2] at the vehicle's states ``y`` (n, states) with the
    actuator forces ``u`` (n, axles) [N]: M_q q'' = g G - sum (S_i + u_i) C_i."""
    Mq, diagonal, Gv, C = type(vehicle).bodies(vehicle.values())
    nq, n = len(Gv), vehicle.n_axles
    M = np.diag(np.array(Mq, dtype=float)) if diagonal else np.array(Mq, dtype=float).reshape(nq, nq)
    Cb = np.array([[float(c) for c in row] for row in C])
    axles = vehicle.all_axles()
    ks, cs = np.array([a.k_suspension for a in axles]), np.array([a.c_suspension for a in axles])
    S = ks * (y[:, :nq] @ Cb.T - y[:, nq : nq + n]) + cs * (y[:, nq + n : 2 * nq + n] @ Cb.T - y[:, 2 * nq + n :]) + u
    return np.linalg.solve(M, g * np.array(Gv, dtype=float)[:, None] - Cb.T @ S.T).T


@checked()
def axle_metrics(name: str, result: CrossingResult, case: ControlCase) -> dict[str, Any]:
    """The figures of one controller of a vehicle with axles (the module docstring): ``acc_rms``
    and ``acc_peak`` of the body at its centre of gravity [m/s^2], ``pitch_acc_rms`` [rad/s^2],
    ``u_max`` [N], ``energy`` (integral sum |u_i stroke_i'| dt) [J], ``cost`` (the OCP's
    objective from the output points) and ``axles``."""
    vehicle = case.vehicle
    if vehicle is None:
        raise ParameterError("case", "quarter car", "has no vehicle with axles")
    n, t = vehicle.n_axles, result.t
    y = result.x[:, 2 * result.N :]
    Cb = np.array([[float(c) for c in row] for row in type(vehicle).bodies(vehicle.values())[3]])
    nq = Cb.shape[1]
    stroke = y[:, :nq] @ Cb.T - y[:, nq : nq + n]
    rate = y[:, nq + n : 2 * nq + n] @ Cb.T - y[:, 2 * nq + n :]
    u = result.u if result.u is not None else np.zeros((t.size, n))
    qdd = body_accelerations(vehicle, y, u, case.params.g)
    above = qdd @ Cb.T
    R = result.signals["R"]
    Q0 = np.array([W for W, _ in vehicle.static_loads(case.params.g)])
    duration = t[-1] - t[0]
    rms = lambda v: float(np.sqrt(np.trapezoid(v * v, t) / duration))  # noqa: E731
    w = case.weights
    cost = float(np.trapezoid(np.sum(above**2 + w.w_u * u**2 + w.w_Q * (R - Q0) ** 2, axis=1), t))
    axles = []
    for i in range(n):
        lifts = [e.t for e in result.switches(0) if e.name == "lift-off" and e.contact in (vehicle.contact_points[i].name, None)]
        lands = [e.t for e in result.switches(0) if e.name == "touch-down" and e.contact in (vehicle.contact_points[i].name, None)]
        flight = sum(b - a for a, b in zip(lifts, lands + [t[-1]] * (len(lifts) - len(lands))))
        axles.append({"axle": i + 1, "Q_rms": rms(R[:, i]), "Q_min": float(np.min(R[:, i])), "travel": float(np.max(np.abs(stroke[:, i] - stroke[0, i]))),
                      "u_rms": rms(u[:, i]), "lift_offs": len(lifts), "t_lc": float(flight)})  # fmt: skip
    return {
        "controller": name,
        "acc_rms": rms(qdd[:, 0]),
        "acc_peak": float(np.max(np.abs(qdd[:, 0]))),
        "pitch_acc_rms": rms(qdd[:, 1]),
        "u_max": float(np.max(np.abs(u))),
        "energy": float(np.trapezoid(np.sum(np.abs(u * rate), axis=1), t)),
        "cost": cost,
        "axles": axles,
    }


@checked()
def run_controller(name: str, case: ControlCase, cache: Cache | None = None) -> tuple[SimulationResult | CrossingResult | None, dict[str, Any]]:
    """Run the controller registered as ``name`` (:data:`CONTROLLERS`) over the case's road
    (unilateral contact); the OCP is solved and replayed. Returns the run (None where the OCP is
    infeasible) and its row: :func:`metrics`, the controller's own figures and, where it times its
    steps, ``timings`` and ``method``."""
    cls = CONTROLLERS[name]
    if not cls.applies(case):
        raise ParameterError("controller", name, f"does not control this case (controllers of it: {', '.join(applicable(case))})")
    controller: Controller = cls(case, cache=cache)
    result, extra = controller.run()
    stats = getattr(controller, "stats", None)
    if isinstance(stats, dict) and "timings" in stats:
        extra = {**extra, "timings": stats["timings"], "method": stats.get("method")}
    if result is None:
        return None, {"controller": name, **extra}
    row = metrics(name, result, case.weights) if case.vehicle is None else axle_metrics(name, result, case)
    return result, {**row, **extra}


@checked()
def check_controllers(case: ControlCase, controllers: Sequence[str] | None) -> tuple[str, ...]:
    """The controllers to run: those named (an unknown name, or one that does not control the
    case, refused), or every one that does (:func:`applicable`)."""
    names = applicable(case) if controllers is None else tuple(controllers)
    for name in names:
        if not CONTROLLERS.get(name).applies(case):
            raise ParameterError("controller", name, f"does not control this case (controllers of it: {', '.join(applicable(case))})")
    return names


@checked()
def applicable(case: ControlCase) -> tuple[str, ...]:
    """The registered controllers that control this case, in the order registered."""
    return tuple(name for name, cls in CONTROLLERS.items() if cls.applies(case))


@checked()
def preview_study(
    case: ControlCase,
    controllers: Sequence[str] | None = None,
    cache: Cache | None = None,
    show_progress: bool = True,
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Every requested controller (names of :data:`CONTROLLERS`; None: every registered one that
    controls the case, :func:`applicable`, in the order registered) over the case's road; returns
    the metrics and the runs by name. ``cache`` defaults to :data:`wheelhop.model.cache.default_cache`."""
    controllers = check_controllers(case, controllers)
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


@checked()
def format_axle_table(rows: list[dict[str, Any]], case: ControlCase) -> str:
    """The figures of the controllers of a vehicle with axles as text: a line per controller, then
    one per axle."""
    ax = case.axles
    road = "rigid road" if case.structure.N == 0 else f"the paper's road, {case.structure.N} beam modes"
    lines = [f"preview control of a vehicle with {len(ax.u_max)} axles over the road at {to_kmh(case.scenario.V):.1f} km/h, {road}; "  # type: ignore[union-attr]
             f"per axle |u| <= {', '.join(f'{v:.0f}' for v in ax.u_max)} N, |travel| <= {ax.travel_max[0]:g} m, Q >= {ax.Q_min[0]:g} N",  # type: ignore[union-attr]
             f"{'controller':<14} {'acc RMS':>8} {'acc peak':>9} {'pitch RMS':>10} {'|u| max N':>10} {'energy J':>9} {'cost':>9}",
             f"{'':<14} {'axle':>8} {'Q RMS N':>9} {'Q min N':>10} {'travel m':>10} {'u RMS N':>9} {'T_LC s':>9}"]  # fmt: skip
    for r in rows:
        if r.get("status") == "infeasible":
            lines.append(f"{r['controller']:<14} infeasible: {r['reason']}")
            continue
        lines.append(
            f"{r['controller']:<14} {r['acc_rms']:8.3f} {r['acc_peak']:9.2f} {r['pitch_acc_rms']:10.3f} {r['u_max']:10.0f} {r['energy']:9.1f} {r['cost']:9.3f}"
        )
        for a in r["axles"]:
            lines.append(f"{'':<14} {a['axle']:8d} {a['Q_rms']:9.0f} {a['Q_min'] if abs(a['Q_min']) >= 0.5 else 0.0:10.0f} {a['travel']:10.4f} "
                         f"{a['u_rms']:9.0f} {a['t_lc']:9.4f}")  # fmt: skip
        if "replay_check" in r:
            c = r["replay_check"]
            kind = "hybrid OCP (flight allowed)" if r.get("hybrid") else "OCP keeping every tyre on the road"
            err = "-" if c.get("event_time_error_s") is None else f"{1e3 * c['event_time_error_s']:.2f} ms"
            lines.append(f"{'':<14} {kind}; replay: {c['lift_offs']} lift-offs, switch times {err}, positions within "
                         f"{1e3 * c['displacement_error_m']:.3f} mm: {'passed' if c['passed'] else 'NOT within 1 ms / 1 mm'}")  # fmt: skip
    return "\n".join(lines)
