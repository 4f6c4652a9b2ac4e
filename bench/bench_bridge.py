"""The bridge (issue: vehicles crossing a span): one crossing of the classic 25 m span at 100 km/h
with the quarter car, N = 20, events on (the default solver, the exponential integrator, against
CVODES-Adams and IDAS), and an
amplification curve of 60 speeds on 2 workers, the worker start-up included.

Run: ``python bench/bench_bridge.py``
"""

from __future__ import annotations

import time
from pathlib import Path

from common import machine, report, timeit

from wheelhop.analysis.studies.bridge import speed_sweep
from wheelhop.analysis.studies.bridge_case import BridgeCase
from wheelhop.model import IDAS
from wheelhop.model.solvers.idas import CVODES

CASE = Path(__file__).resolve().parents[1] / "examples" / "bridge" / "classic-25m-quarter-car.toml"


def main() -> None:
    print(machine())
    case = BridgeCase.load(CASE)
    result = case.run()
    print(f"crossing: {result.t.size} output points, DAF {result.amplification:.4f}, {len(result.switches())} switches, "
          f"{result.stats['integrator_calls']} integrator calls")  # fmt: skip
    report(f"one crossing, N = 20, quarter car (default: {result.stats['scheme'].split(',')[0]})", timeit(case.run, repeat=5), target=1.0)
    report("one crossing, N = 20, quarter car (CVODES-Adams)", timeit(lambda: case.run(solver=CVODES(iteration="functional")), repeat=3))
    report("one crossing, N = 20, quarter car (IDAS)", timeit(lambda: case.run(solver=IDAS()), repeat=3))
    speeds = [10.0 + 5.0 * i for i in range(60)]  # 10:305:5 km/h
    started = time.perf_counter()
    rows = speed_sweep(case, speeds, workers=2, show_progress=False)
    elapsed = time.perf_counter() - started
    failed = sum(1 for r in rows if r["status"] != "ok")
    report(f"amplification curve, 60 speeds, 2 workers ({failed} failed)", {"median": elapsed, "min": elapsed, "max": elapsed}, target=60.0)


if __name__ == "__main__":
    main()
