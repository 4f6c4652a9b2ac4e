"""Benchmarks of the hybrid simulation (issue: simulation and Table 1).

Targets:
- the paper's case (N = 5, 15 km/h, 5 s, 1 ms output, unilateral law): <= 0.15 s median, in-process;
- Table 1 (12 runs: six speeds, with and without loss of contact): <= 2 s;
- N = 50: <= 3 s;
- the plain scipy solve_ivp implementation (baseline_solve_ivp.py) at least 20x slower, same run;
- a 60 s ISO 8608 run at 1 ms output: peak memory <= 300 MB.

Run: ``python bench/bench_simulate.py``; the figures go to ``bench/results/bench_simulate.json``.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time

from common import Results, cpu_time, machine, report, timeit
from reference_solve_ivp import simulate_baseline

from wheelhop.model import CompiledRK4, Parameters, Scenario, Structure, from_kmh, simulate

MEMORY_PROBE = """
import resource, json
from wheelhop.model import Scenario, from_kmh, simulate
from wheelhop.model.physics.iso8608 import ISO8608Profile
V = from_kmh(60)
r = simulate(None, Scenario(V=V, tmax=60.0, road=ISO8608Profile("C", V * 60.0 + 1.0, seed=1)), contact="unilateral")
print(json.dumps({"points": int(r.t.size), "lift_offs": r.lift_offs,
                  "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def main() -> None:
    print(machine())
    paper = Parameters()
    results = Results("bench_simulate")
    t, c = time.perf_counter(), cpu_time()
    simulate(paper)
    wall, cpu = time.perf_counter() - t, cpu_time() - c
    print(f"{'paper case, first call (builds the integrators)':<55} {wall:9.4f} s")
    results.time("paper case, first call (builds the integrators)", cpu, wall)
    case = timeit(lambda: simulate(paper), repeat=11)
    report("paper case, unilateral (warm)", case, 0.15, results)
    compiled = CompiledRK4()
    simulate(paper, solver=compiled)  # compile or load the library
    fast = timeit(lambda: simulate(paper, solver=compiled), repeat=11)
    report("paper case, unilateral, compiled path", fast, results=results)
    report("paper case, bonded (warm)", timeit(lambda: simulate(paper, contact="bonded"), repeat=11), results=results)

    def table1_runs() -> None:
        for kmh in (5, 10, 15, 20, 25, 30):
            scenario = Scenario(V=from_kmh(kmh))
            simulate(paper, scenario, contact="bonded")
            simulate(paper, scenario, contact="unilateral")

    report("Table 1, 12 runs", timeit(table1_runs, repeat=3), 2.0, results)
    big = Structure(N=50)
    report("N = 50, unilateral", timeit(lambda: simulate(paper, structure=big), repeat=3), 3.0, results)

    for method, label in (("RK45", "solve_ivp RK45"), ("DOP853", "solve_ivp DOP853"), ("LSODA", "solve_ivp LSODA")):
        base = timeit(
            lambda method=method: simulate_baseline(paper, Scenario(), 5, "unilateral", rtol=1e-8, atol=1e-10, method=method), repeat=3, warmup=0
        )
        report(f"baseline {label}, same tolerances", base, results=results)
        print(f"{'':<55} ratio baseline / wheelhop = {base['median'] / case['median']:.1f}x default path, "
              f"{base['median'] / fast['median']:.1f}x compiled  (target >= 20x)")  # fmt: skip
        results.value(f"ratio {label} / wheelhop, default path", base["median"] / case["median"], "x", target=">= 20x")
        results.value(f"ratio {label} / wheelhop, compiled path", base["median"] / fast["median"], "x", target=">= 20x")

    probe = subprocess.run([sys.executable, "-c", MEMORY_PROBE], capture_output=True, text=True, check=True)
    mem = json.loads(probe.stdout.strip().splitlines()[-1])
    verdict = "OK" if mem["peak_mb"] <= 300 else "MISSED"
    print(
        f"{'60 s ISO 8608 class C at 60 km/h, 1 ms output':<55} peak {mem['peak_mb']:.0f} MB over {mem['points']} points  target <= 300 MB  {verdict}"
    )
    results.value("60 s ISO 8608 class C at 60 km/h, 1 ms output: peak memory", round(mem["peak_mb"]), "MB", target="<= 300 MB")
    results.write()


if __name__ == "__main__":
    main()
