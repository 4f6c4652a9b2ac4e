"""The bridge (issue: vehicles crossing a span): one crossing of the classic 25 m span at 100 km/h
with the quarter car, N = 20, events on (the default solver, the exponential integrator, against
CVODES-Adams and IDAS), and an
amplification curve of 60 speeds on 2 workers, the worker start-up included; and one crossing of a
moving mass (its default atol, tightened for the contact force).

Run: ``python bench/bench_bridge.py``; the figures go to ``bench/results/bench_bridge.json``.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

from common import Results, cpu_time, machine, report, timeit

from wheelhop.analysis.studies.bridge import speed_sweep
from wheelhop.analysis.studies.bridge_case import BridgeCase
from wheelhop.model import IDAS
from wheelhop.model.physics.crossing import CrossingStructure
from wheelhop.model.physics.vehicles import MovingMass, Passage
from wheelhop.model.solvers.idas import CVODES

CASE = Path(__file__).resolve().parents[1] / "examples" / "bridge" / "classic-25m-quarter-car.toml"


def main() -> None:
    print(machine())
    results = Results("bench_bridge")
    case = BridgeCase.load(CASE)
    result = case.run()
    print(f"crossing: {result.t.size} output points, DAF {result.amplification:.4f}, {len(result.switches())} switches, "
          f"{result.stats['integrator_calls']} integrator calls")  # fmt: skip
    runs = {
        f"one crossing, N = 20, quarter car (default: {result.stats['scheme'].split(',')[0]})": (case.run, 5, 1.0),
        "one crossing, N = 20, quarter car (CVODES-Adams)": (lambda: case.run(solver=CVODES(iteration="functional")), 3, None),
        "one crossing, N = 20, quarter car (IDAS)": (lambda: case.run(solver=IDAS()), 3, None),
    }
    mass = dataclasses.replace(case, passages=(Passage(MovingMass()),), structure=CrossingStructure(N=20, kinds=("mass",)))
    runs["one crossing, N = 20, moving mass (default)"] = (mass.run, 3, None)
    for label, (fn, repeat, target) in runs.items():
        stats = timeit(fn, repeat=repeat)
        report(label, stats, target=target, results=results)
    speeds = [10.0 + 5.0 * i for i in range(60)]  # 10:305:5 km/h
    started, cpu = time.perf_counter(), cpu_time()
    rows = speed_sweep(case, speeds, workers=2, show_progress=False)
    elapsed, cpu = time.perf_counter() - started, cpu_time() - cpu
    failed = sum(1 for r in rows if r["status"] != "ok")
    stats = {"median": elapsed, "min": elapsed, "max": elapsed, "cpu": cpu}
    report(f"amplification curve, 60 speeds, 2 workers ({failed} failed)", stats, target=60.0)
    results.add("amplification curve, 60 speeds, 2 workers", {**stats, "failed": failed}, target="<= 60 s")
    results.write()


if __name__ == "__main__":
    main()
