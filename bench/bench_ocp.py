"""Benchmarks and targets of the optimal preview control (issue: OCP, MPC and baselines).

Speed targets: full-horizon OCP (1.5 s at 5 ms) <= 0.5 s; MPC step <= 10 ms median; a 5 s
closed-loop MPC run <= 15 s. Study targets at 15 km/h with the default limits: the OCP keeps the
wheel on the road, cuts the body-acceleration RMS by >= 50 % against passive, and the MPC's cost is
within 20 % of the OCP's; at all six of Table 1's speeds either contact is kept or the hybrid OCP
is reported with its replay check.

Run: ``python bench/bench_ocp.py``
"""

from __future__ import annotations

import time

import numpy as np
from common import machine

from wheelhop.analysis.studies.preview import control_cost, run_controller
from wheelhop.model import Parameters, Scenario, Structure, from_kmh, simulate
from wheelhop.model.errors import InfeasibleError
from wheelhop.ocp.controllers.mpc import MPC
from wheelhop.ocp.optimal.preview import solve_full_preview
from wheelhop.ocp.settings import ControlLimits, ControllerSettings, ControlWeights


def timed_ocp(params: Parameters, structure: Structure, limits: ControlLimits) -> None:
    best = None
    for _ in range(3):
        r = solve_full_preview(params, structure=structure, limits=limits, hybrid="never")
        t = r.solves[0]["solve_time_s"]
        best = t if best is None else min(best, t)
    print(f"OCP 1.5 s at 5 ms, N = {structure.N}, u_max {limits.u_max:g} N: solve {best:.3f} s, "
          f"{r.solves[0]['iterations']} iterations  (target <= 0.5 s)")  # fmt: skip


def main() -> None:
    print(machine())
    paper = Parameters()
    weights, settings = ControlWeights(), ControllerSettings()
    for N in (0, 5):
        timed_ocp(paper, Structure(N=N), ControlLimits(u_max=15e3))

    road, structure = Scenario(), Structure()
    mpc = MPC(paper, road)
    t = time.perf_counter()
    simulate(paper, road, actuator=mpc)
    wall = time.perf_counter() - t
    print(f"MPC step median {1e3 * np.median(mpc.stats.solve_times):.2f} ms (target <= 10 ms); "
          f"5 s closed loop {wall:.2f} s (target <= 15 s)")  # fmt: skip

    passive = simulate(paper, road)
    print(f"\n15 km/h, passive: acc RMS {passive.acc_rms:.3f} m/s^2, T_LC {passive.t_lc:.4f} s, cost {control_cost(passive, weights):.2f}")
    for limits in (ControlLimits(), ControlLimits(u_max=15e3)):
        label = f"u_max {limits.u_max:g} N, travel {limits.travel_max:g} m"
        _, ocp = run_controller("ocp", paper, road, structure, limits, weights, settings)
        _, m = run_controller("mpc", paper, road, structure, limits, weights, settings)
        if ocp.get("status") == "infeasible":
            print(f"{label}: OCP infeasible ({ocp['reason'][:120]}); MPC acc RMS {m['acc_rms']:.3f}, cost {m['cost']:.2f}")
            continue
        kind = "hybrid OCP" if ocp["hybrid"] else "OCP keeping contact"
        print(f"{label}: {kind}: acc RMS {ocp['acc_rms']:.3f} ({100 * (1 - ocp['acc_rms'] / passive.acc_rms):.0f} % below passive), "
              f"T_LC {ocp['t_lc']:.4f} s, cost {ocp['cost']:.2f}; replay {ocp['replay_check']}")  # fmt: skip
        print(f"{'':<4}MPC: acc RMS {m['acc_rms']:.3f}, T_LC {m['t_lc']:.4f} s, cost {m['cost']:.2f} = {m['cost'] / ocp['cost']:.2f} x the OCP's")

    print("\nsix speeds, default limits:")
    for kmh in (5, 10, 15, 20, 25, 30):
        t = time.perf_counter()
        try:
            r = solve_full_preview(paper, Scenario(V=from_kmh(kmh)))
            c = r.check
            err = "-" if not np.isfinite(c.event_time_error) else f"{1e3 * c.event_time_error:.2f} ms"
            print(f"{kmh:3d} km/h: {'hybrid OCP' if r.hybrid else 'contact kept'}; T_LC {r.replay.t_lc:.4f} s; acc RMS {r.replay.acc_rms:.3f}; "
                  f"replay switch times {err}, displacements {1e3 * c.displacement_error:.3f} mm, passed {c.passed} ({time.perf_counter() - t:.0f} s)")  # fmt: skip
        except InfeasibleError as exc:
            print(f"{kmh:3d} km/h: infeasible in both forms: {str(exc)[:160]} ({time.perf_counter() - t:.0f} s)")


if __name__ == "__main__":
    main()
