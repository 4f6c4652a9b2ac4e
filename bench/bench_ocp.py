"""Benchmarks and targets of the optimal preview control (issue 10).

Targets: the full-preview OCP (1.5 s at 5 ms, N = 5) solved in <= 0.5 s at the same optimum as the
exact-Hessian IPOPT (objective within 1e-6 relative); the NMPC's median step <= 10 ms with N = 5
(issue 19's targets and the structured OCP: bench/bench_realtime.py),
its 5 s closed loop <= 15 s, its cost within 10 % and its acc RMS within 15 % of the OCP's;
``wheelhop preview --speed 15`` <= 20 s; at each of Table 1's six speeds a contact-keeping OCP, a
hybrid OCP whose replay passes (1 ms, 1 mm) or the least-violation report.

Run: ``python bench/bench_ocp.py`` (about 10 minutes quiet; the first run also compiles, once); the figures go to
``bench/results/bench_ocp.json``.
"""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import tempfile
import time

from common import Results, cpu_time, machine

from wheelhop.analysis.studies.preview import control_cost, run_controller
from wheelhop.model import Parameters, Scenario, Structure, from_kmh, simulate
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.nmpc import NMPC
from wheelhop.ocp.optimal.discretisation import MultipleShooting
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.optimal.preview import horizon_grid, sample
from wheelhop.ocp.optimal.problem import build_problem
from wheelhop.ocp.settings import TIGHT_LIMITS, ControllerSettings, ControlLimits, ControlWeights

PAPER = Parameters()
WEIGHTS, SETTINGS = ControlWeights(), ControllerSettings()


def ocp_solvers(results: Results, structure: Structure) -> None:
    """The same NLP (grid, functions, objective, passive initial guess) with each solver."""
    scenario = Scenario()
    limits = ControlCase.build(PAPER, scenario, structure).limits
    plant = Plant(PAPER, scenario, structure, "bonded")
    grid = horizon_grid(scenario, SETTINGS)
    ocp = build_problem(plant, grid, limits, WEIGHTS, keep_contact=True)
    X0 = sample(simulate(PAPER, scenario, structure=structure, contact="bonded"), grid)
    disc = MultipleShooting()
    candidates = [
        ("IPOPT, exact Hessian (before)", dict(solver="ipopt")),
        ("FATROP, exact Hessian, stage structure", dict(solver="fatrop")),
        ("SQP, Gauss-Newton, PIQP", dict(solver="sqp")),
        ("SQP, Gauss-Newton, PIQP, compiled", dict(solver="sqp", compiled=True)),
        ("SQP, Gauss-Newton, HPIPM", dict(solver="sqp", options={"qpsol": "hpipm", "qpsol_options": {"error_on_fail": False}})),
        ("SQP, Gauss-Newton, qrqp", dict(solver="sqp", options={"qpsol": "qrqp", "qpsol_options": {"error_on_fail": False, "print_iter": False, "print_header": False}})),
    ]  # fmt: skip
    if structure.N > 0:
        candidates.pop()  # qrqp, a dense active-set QP: minutes per solve on 4 500 variables
    print(f"\nFull-preview OCP, N = {structure.N}: {grid.size - 1} intervals, {disc.name}, {disc.substeps} RK4 steps each, passive guess")
    print(f"{'solver':<38} {'iter':>4} {'solve s':>8} {'functions':>9} {'QP/LA':>7} {'rest':>6}  objective rel. to IPOPT")
    reference = None
    for label, kwargs in candidates:
        t = time.perf_counter()
        nlp = ocp.transcribe(disc, **kwargs)
        build = time.perf_counter() - t
        best = None
        for _ in range(3):
            try:
                sol = nlp.solution(nlp.run(nlp.initial(X0)))
            except Exception as exc:  # noqa: BLE001 - a failing candidate is a result here
                print(f"{label:<38} failed: {str(exc)[:90]}")
                break
            best = sol if best is None or sol.timing["total"] < best.timing["total"] else best
        if best is None:
            continue
        reference = best.cost if reference is None else reference
        tm = best.timing
        print(f"{label:<38} {best.iterations:4d} {tm['total']:8.3f} {tm['functions']:9.3f} {tm['qp']:7.3f} {tm['solver']:6.3f}"
              f"  {(best.cost - reference) / reference:+.1e}  (build {build:.1f} s)")  # fmt: skip
        target = "<= 0.5 s" if structure.N == 5 and label != "IPOPT, exact Hessian (before)" else None
        results.add(f"full-preview OCP, N = {structure.N}: {label} (solver's own timing, best of 3)", {"value": tm["total"], "unit": "s",
                    "iterations": best.iterations, "objective_rel": (best.cost - reference) / reference, "build_s": build}, target)  # fmt: skip


def nmpc_runs(results: Results, structure: Structure, ocp_cost: float, ocp_acc: float) -> None:
    scenario = Scenario()
    limits = ControlLimits()
    default = SETTINGS.nmpc_horizon
    candidates = [("RTI, compiled", {"compiled": True}, default), ("RTI, compiled", {"compiled": True}, 0.5)]
    if structure.N == 0:
        candidates += [("RTI, plain", {"compiled": False}, default), ("RTI, compiled", {"compiled": True}, 0.8)]
    for label, kwargs, horizon in candidates:
        settings = dataclasses.replace(SETTINGS, nmpc_horizon=horizon)
        controller = NMPC(ControlCase.build(PAPER, scenario, structure, limits, WEIGHTS, settings), **kwargs)
        t, c = time.perf_counter(), cpu_time()
        result = simulate(PAPER, scenario, structure=structure, actuator=controller)
        wall, cpu = time.perf_counter() - t, cpu_time() - c
        s = controller.horizon.stats.summary()
        cost = control_cost(result, WEIGHTS)
        print(f"  NMPC {label:<15} {horizon:.1f} s: step median {1e3 * s['step_median_s']:6.1f} ms, p95 {1e3 * s['step_p95_s']:6.1f}, "
              f"worst {1e3 * s['step_max_s']:6.1f}; 5 s run {wall:5.1f} s; cost {cost:.3f} ({100 * (cost / ocp_cost - 1):+.1f} % vs OCP), "
              f"acc RMS {result.acc_rms:.3f} ({100 * (result.acc_rms / ocp_acc - 1):+.1f} %), T_LC {1e3 * result.t_lc:.1f} ms, "
              f"travel {100 * result.travel_max:.1f} cm, soft violations {s['soft_violation_samples']} (max {s['soft_violation_max']:.1e})")  # fmt: skip
        results.time(f"NMPC {label}, horizon {horizon:.1f} s, N = {structure.N}: 5 s closed loop", cpu, wall, "<= 15 s",
                     step_median_s=s["step_median_s"], step_p95_s=s["step_p95_s"], step_max_s=s["step_max_s"],
                     cost_rel=cost / ocp_cost - 1, acc_rel=result.acc_rms / ocp_acc - 1)  # fmt: skip


def controllers_at_15(results: Results, structure: Structure) -> None:
    case = ControlCase.build(PAPER, Scenario(), structure, ControlLimits(), WEIGHTS, SETTINGS)
    print(f"\n15 km/h, N = {structure.N}, derived limits {case.describe_limits()}")
    rows = {}
    for name in ("passive", "skyhook", "lqr", "preview-lqr", "mpc", "ocp"):
        t, c = time.perf_counter(), cpu_time()
        _, rows[name] = run_controller(name, case)
        r = rows[name]
        results.time(f"15 km/h, N = {structure.N}: {name}", cpu_time() - c, time.perf_counter() - t, acc_rms=r["acc_rms"], cost=r["cost"])
        print(f"  {name:<12} acc RMS {r['acc_rms']:.3f}, cost {r['cost']:.3f}, T_LC {1e3 * r['t_lc']:.1f} ms, "
              f"travel {100 * r['travel_max']:.1f} cm, |u| {r['u_max']:.0f} N ({time.perf_counter() - t:.1f} s)"
              + (f", step median {1e3 * r['mpc_step_median_s']:.1f} ms" if name == "mpc" else ""))  # fmt: skip
    nmpc_runs(results, structure, rows["ocp"]["cost"], rows["ocp"]["acc_rms"])


def speeds(results: Results, structure: Structure, limits: ControlLimits, label: str, kmh_list: tuple[int, ...]) -> None:
    print(f"\n{label}, N = {structure.N}:")
    for kmh in kmh_list:
        t, c = time.perf_counter(), cpu_time()
        _, r = run_controller("ocp", ControlCase.build(PAPER, Scenario(V=from_kmh(kmh)), structure, limits, WEIGHTS, SETTINGS))
        wall = time.perf_counter() - t
        results.time(f"{label}, N = {structure.N}, {kmh} km/h: OCP", cpu_time() - c, wall, status=r["status"])
        if r["status"] == "infeasible":
            print(f"  {kmh:3d} km/h: least violation: {r['reason'][:150]} ({wall:.0f} s)")
            continue
        c = r["replay_check"]
        kind = ("multi-phase " if r["multi_phase"] else "smooth ") + "hybrid OCP" if r["hybrid"] else "contact kept"
        smooth = f", smooth cost {r['smooth_cost']:.3f}" if r["smooth_cost"] is not None else ""
        print(f"  {kmh:3d} km/h: {kind}; T_LC {1e3 * r['t_lc']:.1f} ms, acc RMS {r['acc_rms']:.3f}, OCP cost {r['ocp_cost']:.3f}{smooth}; "
              f"replay switch times {1e3 * c['event_time_error_s']:.2f} ms, displacements {1e3 * c['displacement_error_m']:.3f} mm, "
              f"passed {c['passed']} ({wall:.0f} s)")  # fmt: skip


def preview_command(results: Results) -> None:
    """``wheelhop preview --speed 15`` (every controller) cold, into an empty compile cache (a new
    ``$WHEELHOP_CACHE``: gcc's time included), then warm from that cache; CPU of the child (gcc's
    included) and the load average at the start."""
    with tempfile.TemporaryDirectory() as empty:
        for label, target in (("cold: empty compile cache", "<= 20 s"), ("warm: compiled Functions cached", "<= 10 s")):
            load = os.getloadavg()[0]
            t, c = time.perf_counter(), cpu_time()
            subprocess.run([sys.executable, "-m", "wheelhop.analysis.cli", "preview", "--speed", "15"], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env={**os.environ, "WHEELHOP_CACHE": empty})  # fmt: skip
            wall, cpu = time.perf_counter() - t, cpu_time() - c
            print(f"\nwheelhop preview --speed 15 (every controller), {label}: {wall:.1f} s wall, {cpu:.1f} s CPU, load {load:.1f} "
                  f"(target {target})")  # fmt: skip
            results.time(f"wheelhop preview --speed 15, {label} (CPU of the child)", cpu, wall, target, load=load)


def main() -> None:
    print(machine())
    results = Results("bench_ocp")
    for N in (0, 5):
        ocp_solvers(results, Structure(N=N))
    preview_command(results)
    for N in (0, 5):
        controllers_at_15(results, Structure(N=N))
    speeds(results, Structure(), ControlLimits(), "Table 1's six speeds, derived limits", (5, 10, 15, 20, 25, 30))
    speeds(results, Structure(), TIGHT_LIMITS, "tight limits (5 kN, 0.10 m)", (10, 20))
    results.write()


if __name__ == "__main__":
    main()
