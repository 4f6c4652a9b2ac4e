"""Benchmark of issue 19: the structured OCP, rockit on the same problem, and the real-time NMPC.

Prints, in one run, on this machine (CPU time by ``time.process_time`` and wall time; the machine
may be shared, so compare ratios within one run):

1. the full-preview OCP (paper's case, N = 5, 1.5 s at 5 ms: 301 intervals, multiple shooting with
   3 RK4 steps, passive guess): wheelhop's Gauss-Newton SQP on the structured HPIPM QP (plain and
   compiled, with the first build's time), CasADi's SQP with PIQP on the whole NLP (the previous
   default), IPOPT with the exact Hessian (the reference); each with its objective relative to
   IPOPT's and its measured largest violation;
   FATROP through CasADi's nlpsol on wheelhop's transcription (the stage structure given);
2. rockit (``pip install 'wheelhop[bench]'``) with IPOPT and with FATROP against wheelhop on one
   problem: the same grid, dynamics, cost, constraints at the RK4 points and guess, on a cosine
   bump of the paper's bump's length and height. (On the paper's parabolic bump, whose slope jumps
   at its ends, rockit's RK4 evaluates the road at those nodes from the same side for both
   neighbouring intervals, where wheelhop takes each interval's own side 1e-9 s inside: there the
   tyre damper's force differs by c2 times the slope jump, and rockit's optimum was 19 % off with a
   6 % dynamics mismatch, measured; the cosine bump's slope is continuous.) Times of rockit's
   transcription and solve together (it transcribes on its first solve), its objective evaluated by
   wheelhop's objective at rockit's solution, and its violations measured by wheelhop;
3. the NMPC at N = 5 over the paper's 5 s run: prep / feedback / step (median, p95, max; CPU and
   wall), its closed-loop cost and acc RMS against the full-preview OCP's replay, the travel.

Targets: NMPC step median <= 5 ms, max <= 15 ms, feedback <= 4 ms; OCP <= 0.25 s compiled, <= 1 s
plain, >= 50x rockit + IPOPT; first build of the compiled Functions <= 30 s.

Run: ``python bench/bench_realtime.py [--no-rockit]`` (a few minutes; rockit's transcription alone
takes about a minute); the figures go to ``bench/results/bench_realtime.json``.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from typing import Any

import casadi as ca
import numpy as np
from common import Results, machine

from wheelhop.analysis.studies.preview import control_cost, run_controller
from wheelhop.model import Parameters, Scenario, Structure, simulate
from wheelhop.model.physics.roads import CosineBump
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.nmpc import NMPC
from wheelhop.ocp.optimal.discretisation import MultipleShooting
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.optimal.preview import horizon_grid, sample
from wheelhop.ocp.optimal.problem import build_problem
from wheelhop.ocp.settings import ControllerSettings, ControlLimits, ControlWeights
from wheelhop.ocp.structured.sqp import StructuredProblem

PAPER = Parameters()
WEIGHTS, SETTINGS = ControlWeights(), ControllerSettings()
STRUCTURE = Structure(N=5)
SUBSTEPS = 3


class Clock:
    """CPU and wall time of a block."""

    def __enter__(self) -> Clock:
        self.cpu, self.wall = time.process_time(), time.perf_counter()
        return self

    def __exit__(self, *exc: object) -> None:
        self.cpu, self.wall = time.process_time() - self.cpu, time.perf_counter() - self.wall


def the_problem(scenario: Scenario | None = None) -> tuple[Any, Plant, np.ndarray, np.ndarray]:
    scenario = scenario or Scenario()
    limits = ControlLimits().resolved(PAPER, scenario)
    plant = Plant(PAPER, scenario, STRUCTURE, "bonded")
    grid = horizon_grid(scenario, SETTINGS)
    ocp = build_problem(plant, grid, limits, WEIGHTS, keep_contact=True)
    X0 = sample(simulate(PAPER, scenario, structure=STRUCTURE, contact="bonded"), grid)
    return ocp, plant, grid, X0


TARGETS = {"GN-SQP + HPIPM, structured, plain": "<= 1 s", "GN-SQP + HPIPM, structured, compiled": "<= 0.25 s"}


def row(results: Results, case: str, label: str, build: float | None, clock: Clock, iterations: int | str, cost: float, reference: float,
        violation: float) -> None:  # fmt: skip
    b = f"{build:6.1f}" if build is not None else "     -"
    results.time(f"full-preview OCP, {case}: {label}", clock.cpu, clock.wall, TARGETS.get(label) if case == "paper's bump" else None,
                 build_s=build, iterations=iterations, objective_rel=(cost - reference) / reference, violation=violation)  # fmt: skip
    print(f"  {label:<40} {b} {clock.cpu:8.3f} {clock.wall:8.3f} {iterations!s:>5}  {(cost - reference) / reference:+.1e}  {violation:.1e}")


def first_builds(results: Results, ocp: Any, disc: MultipleShooting) -> None:
    """The first build of the compiled OCP's and the NMPC's stage Functions, into an empty cache:
    the OCP's builds the core library (the interval and its Jacobian) the NMPC then shares, and
    its own small stage library; the NMPC's builds its stage library only."""
    with tempfile.TemporaryDirectory() as empty:
        previous = os.environ.get("WHEELHOP_CACHE")
        os.environ["WHEELHOP_CACHE"] = empty
        try:
            gcc0 = _children_cpu()
            with Clock() as first_ocp:
                StructuredProblem(ocp, disc, compiled=True)
            gcc1 = _children_cpu()
            with Clock() as first_nmpc:
                NMPC(ControlCase.build(PAPER, Scenario(), STRUCTURE, ControlLimits(), WEIGHTS, SETTINGS), compiled=True)
            gcc2 = _children_cpu()
        finally:
            os.environ.pop("WHEELHOP_CACHE") if previous is None else os.environ.update(WHEELHOP_CACHE=previous)
    print(f"  first build of the compiled Functions into an empty cache: OCP {first_ocp.wall:.1f} s wall ({first_ocp.cpu + gcc1 - gcc0:.1f} s CPU, "
          f"gcc's included), NMPC {first_nmpc.wall:.1f} s wall ({first_nmpc.cpu + gcc2 - gcc1:.1f} s CPU)")  # fmt: skip
    results.time("first build of the compiled OCP Functions (gcc's CPU included)", first_ocp.cpu + gcc1 - gcc0, first_ocp.wall, "<= 30 s")
    results.time("first build of the compiled NMPC Functions (gcc's CPU included)", first_nmpc.cpu + gcc2 - gcc1, first_nmpc.wall, "<= 30 s")


def _children_cpu() -> float:
    """CPU time of the finished child processes (gcc) [s]."""
    t = os.times()
    return t.children_user + t.children_system


def full_preview(
    results: Results, case: str, ocp: Any, X0: np.ndarray, first_build: bool = True
) -> tuple[float, dict[str, float], StructuredProblem]:
    disc = MultipleShooting()
    print(f"\nFull-preview OCP, N = {STRUCTURE.N}: {ocp.grid.size - 1} intervals, {disc.substeps} RK4 steps each, passive guess")
    print(f"  {'solver':<40} {'build':>6} {'CPU s':>8} {'wall s':>8} {'iter':>5}  {'obj - IPOPT':>8}  violation")
    with Clock() as c:
        nlp = ocp.transcribe(disc, solver="ipopt")
        raw = nlp.run(nlp.initial(X0))
    ref = nlp.solution(raw)
    row(results, case, "IPOPT, exact Hessian (reference)", None, c, ref.iterations, ref.cost, ref.cost, ref.max_violation)
    times: dict[str, float] = {"ipopt": c.cpu}
    with Clock() as b:
        nlp = ocp.transcribe(disc, solver="sqp")
    with Clock() as c:
        sol = nlp.solution(nlp.run(nlp.initial(X0)))
    row(results, case, "SQP + PIQP on the whole NLP (before)", b.wall, c, sol.iterations, sol.cost, ref.cost, sol.max_violation)
    with Clock() as b:
        nlp = ocp.transcribe(disc, solver="fatrop")
    with Clock() as c:
        sol = nlp.solution(nlp.run(nlp.initial(X0)))
    row(results, case, "FATROP (CasADi), exact Hessian, stage structure", b.wall, c, sol.iterations, sol.cost, ref.cost, sol.max_violation)
    if first_build:
        first_builds(results, ocp, disc)
    compiled = None
    for label, flag in (("GN-SQP + HPIPM, structured, plain", False), ("GN-SQP + HPIPM, structured, compiled", True)):
        with Clock() as b:
            problem = StructuredProblem(ocp, disc, compiled=flag)
        best = None
        for _ in range(3):
            with Clock() as c:
                sol = problem.solution(problem.solve(problem.initial(X0)))
            best = c if best is None or c.cpu < best.cpu else best
        row(results, case, label, b.wall, best, sol.iterations, sol.cost, ref.cost, sol.max_violation)
        times[label] = best.cpu
        compiled = problem if flag else compiled
    print("  (best of 3 solves; builds from the disk cache)")
    return ref.cost, times, compiled


def grid_of(FunctionGrid: type, normalized: np.ndarray) -> Any:
    """rockit's grid of the given normalised node times (its FunctionGrid returns a row, which its
    integral over the control grid does not take: a column here)."""

    class Nodes(FunctionGrid):  # type: ignore[misc, valid-type]
        def __call__(self, t0, T, N):  # type: ignore[no-untyped-def]
            return t0 + ca.DM(normalized) * T

    return Nodes(lambda N: normalized.tolist())


def rockit_runs(
    results: Results, ocp: Any, X0: np.ndarray, ref_cost: float, problem: StructuredProblem, ipopt_cpu: float, compiled_cpu: float
) -> None:
    try:
        import rockit
        from rockit.sampling_method import FunctionGrid
    except ImportError:
        print("\nrockit: not installed (pip install 'wheelhop[bench]'); skipped")
        return
    grid = ocp.grid
    K, T = grid.size - 1, float(grid[-1] - grid[0])
    for solver, options in (("ipopt", {"ipopt": {"print_level": 0, "tol": 1e-8, "sb": "yes"}, "print_time": False}),
                            ("fatrop", {"structure_detection": "auto", "fatrop": {"print_level": 0, "tol": 1e-8}, "print_time": False})):  # fmt: skip
        with Clock() as build:
            r = rockit.Ocp(t0=float(grid[0]), T=T)
            x, u = r.state(ocp.nx), r.control(ocp.nu)
            p = ca.DM(ocp.p)
            r.set_der(x, ocp.f(x, u, r.t, p))
            res = ca.DM(ocp.residual_weights) * ocp.residual(x, u, r.t, p)
            r.add_objective(r.integral(ca.sumsqr(res), grid="control"))
            r.add_objective(r.at_tf(ocp.terminal(x, r.t, p)))
            for c in ocp.constraints:
                g = c.g(x, u, r.t, p) / c.scale
                lo, hi = float(c.lower) / c.scale, float(c.upper) / c.scale
                r.subject_to((lo <= g) if not np.isfinite(hi) else (lo <= (g <= hi)), grid="integrator", include_last=True)
            lo_u, hi_u = (float(np.ravel(b)[0]) for b in ocp.u_bounds)
            r.subject_to(lo_u <= (u <= hi_u))
            r.subject_to(r.at_t0(x) == ca.DM(ocp.x0))
            r.set_initial(x, X0)
            r.method(rockit.MultipleShooting(N=K, M=SUBSTEPS, intg="rk", grid=grid_of(FunctionGrid, (grid - grid[0]) / T)))
            r.solver(solver, options)
        try:
            with Clock() as run:
                sol = r.solve()
        except Exception as exc:  # noqa: BLE001 - a failing solver is a result here
            print(f"  rockit + {solver}: failed ({str(exc).splitlines()[-1][:120]}); transcription {build.wall:.1f} s wall")
            continue
        _, X = sol.sample(x, grid="control")
        _, U = sol.sample(u, grid="control")
        w = problem.initial(np.array(X).T.reshape(ocp.nx, K + 1), np.array(U)[:K].reshape(ocp.nu, K))
        cost = float(problem.linearise(w)["cost"])
        Xr, Ur, _ = problem.unpack(w)
        measured = ocp.violations(MultipleShooting(SUBSTEPS), Xr, Ur)
        print(f"  rockit + {solver:<7} transcription and solve {build.cpu + run.cpu:6.1f} s CPU ({build.wall + run.wall:6.1f} wall); "
              f"objective {(cost - ref_cost) / ref_cost:+.1e} rel. to IPOPT; "
              f"{(build.cpu + run.cpu) / compiled_cpu:5.0f}x the structured compiled OCP's CPU time; its violations measured by wheelhop: "
              + ", ".join(f"{k} {v:.1e}" for k, v in measured.items()))  # fmt: skip
        results.time(f"rockit + {solver}, cosine bump: transcription and solve", build.cpu + run.cpu, build.wall + run.wall,
                     objective_rel=(cost - ref_cost) / ref_cost, violations=measured)  # fmt: skip
        results.value(
            f"rockit + {solver} / structured compiled OCP, CPU", (build.cpu + run.cpu) / compiled_cpu, "x", ">= 50x" if solver == "ipopt" else None
        )


def nmpc_run(results: Results, ocp_cost: float, ocp_acc: float) -> None:
    scenario = Scenario()
    with Clock() as build:
        controller = NMPC(ControlCase.build(PAPER, scenario, STRUCTURE, ControlLimits(), WEIGHTS, SETTINGS))
    with Clock() as run:
        result = simulate(PAPER, scenario, structure=STRUCTURE, actuator=controller)
    s = controller.stats
    cost = control_cost(result, WEIGHTS)
    print(f"\nNMPC, N = {STRUCTURE.N}, {s['method']} ({s['iterations_per_sample']} iteration per sample), horizon {SETTINGS.nmpc_horizon} s, "
          f"{s['steps']} samples, compiled {s['compiled']}; build {build.wall:.1f} s, 5 s run {run.cpu:.1f} s CPU ({run.wall:.1f} wall)")  # fmt: skip
    for clock, figures in (("CPU", s["timings"]), ("wall", s["wall"])):
        print(f"  {clock:<4} " + "; ".join(f"{phase} median {1e3 * f['median']:5.2f} ms, p95 {1e3 * f['p95']:5.2f}, max {1e3 * f['max']:5.2f}"
                                         for phase, f in figures.items()))  # fmt: skip
    print(f"  cost {cost:.3f} ({100 * (cost / ocp_cost - 1):+.1f} % vs the OCP), acc RMS {result.acc_rms:.3f} "
          f"({100 * (result.acc_rms / ocp_acc - 1):+.1f} %), travel {100 * result.travel_max:.1f} cm, T_LC {1e3 * result.t_lc:.1f} ms, "
          f"soft violations {s['soft_violation_samples']} (max {s['soft_violation_max']:.1e}), QP failures {s['qp_failures']}")  # fmt: skip
    results.time(f"NMPC, N = {STRUCTURE.N}, 5 s closed loop", run.cpu, run.wall, build_s=build.wall, method=s["method"], samples=s["steps"])
    goals = {"step": "median <= 5 ms, max <= 15 ms", "feedback": "median <= 4 ms"}
    for phase, wall in s["wall"].items():
        cpu = s["timings"][phase]
        results.add(f"NMPC {phase} per sample", {**wall, "cpu": cpu["median"], "cpu_p95": cpu["p95"], "cpu_max": cpu["max"]}, goals.get(phase))
    results.value("NMPC closed-loop cost against the OCP", cost / ocp_cost - 1, "relative", "within 10 %")
    results.value("NMPC acc RMS against the OCP", result.acc_rms / ocp_acc - 1, "relative", "within 15 %")
    results.value("NMPC travel max", result.travel_max, "m")


def main() -> None:
    print(machine())
    results = Results("bench_realtime")
    ocp, _, _, X0 = the_problem()
    full_preview(results, "paper's bump", ocp, X0)
    if "--no-rockit" not in sys.argv:
        smooth = Scenario(road=CosineBump(0.8, 0.15, start=Scenario().profile.start))
        print("\nThe same on a cosine bump (0.8 m, 0.15 m), and rockit on it:")
        ocp_s, _, _, X0_s = the_problem(smooth)
        ref_s, times_s, compiled_s = full_preview(results, "cosine bump", ocp_s, X0_s, first_build=False)
        rockit_runs(results, ocp_s, X0_s, ref_s, compiled_s, times_s["ipopt"], times_s["GN-SQP + HPIPM, structured, compiled"])
    with Clock() as c:
        _, r = run_controller("ocp", ControlCase.build(PAPER, Scenario(), STRUCTURE, ControlLimits(), WEIGHTS, SETTINGS))
    print(f"\nsolve_full_preview (paper's case, N = 5, default method, replay included): {c.cpu:.2f} s CPU ({c.wall:.2f} wall)")
    results.time("solve_full_preview, paper's case, N = 5, default method, replay included", c.cpu, c.wall)
    nmpc_run(results, r["cost"], r["acc_rms"])
    results.write()


if __name__ == "__main__":
    main()
