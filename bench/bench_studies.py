"""Benchmarks of the studies at scale (issue: compiled path, sweeps, lift-off maps).

Targets: the compiled path >= 3x faster than the plain one on the paper's case; 1000 runs of the
paper's case on 2 local workers <= 60 s; a Dask LocalCluster with 2 workers within 1.3x of the
local pool.

Run: ``python bench/bench_studies.py``
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from common import machine, report, timeit

from wheelhop.analysis.studies.parallel import RunSetup
from wheelhop.analysis.studies.sweep import Axis, plan_sweep, sweep
from wheelhop.model import IDAS, CompiledRK4, Parameters, simulate


def timed_sweep(runs: int, compiled: bool, scheduler: str | None = None) -> float:
    # 1000 runs of the paper's case: the speed varied by a hair around 15 km/h, so that each run is
    # a distinct row of the sweep.
    axis = Axis("speed", tuple(15.0 + 1e-6 * k for k in range(runs)))
    with tempfile.TemporaryDirectory() as tmp:
        started = time.perf_counter()
        setup = RunSetup(solver=CompiledRK4()) if compiled else RunSetup()  # the default path
        plan = plan_sweep(setup, [axis], Path(tmp) / "s.csv", workers=2, scheduler=scheduler)
        rows = list(sweep(plan, show_progress=False))
        elapsed = time.perf_counter() - started
    failed = sum(r["status"] != "ok" for r in rows)
    print(f"{runs} runs, 2 workers, {'compiled' if compiled else 'plain'}{', Dask' if scheduler else ''}: {elapsed:.1f} s ({failed} failed)")
    return elapsed


def main() -> None:
    print(machine())
    paper = Parameters()
    simulate(paper, solver=CompiledRK4())  # compile (or load) once
    idas = timeit(lambda: simulate(paper, solver=IDAS()), repeat=11)
    plain = timeit(lambda: simulate(paper), repeat=11)
    fast = timeit(lambda: simulate(paper, solver=CompiledRK4()), repeat=11)
    report("paper case, IDAS", idas)
    report("paper case, default path (Auto)", plain)
    report("paper case, compiled path", fast)
    print(
        f"{'':<55} ratio against IDAS {idas['median'] / fast['median']:.2f}x, against the default path "
        f"{plain['median'] / fast['median']:.2f}x (target >= 3x)"
    )
    local_plain = timed_sweep(1000, compiled=False)
    local_fast = timed_sweep(1000, compiled=True)
    print(f"target: 1000 runs <= 60 s: plain {'OK' if local_plain <= 60 else 'MISSED'}, compiled {'OK' if local_fast <= 60 else 'MISSED'}")
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None) as cluster:
        dask_fast = timed_sweep(1000, compiled=True, scheduler=cluster.scheduler_address)
    print(f"Dask / local pool = {dask_fast / local_fast:.2f} (target <= 1.3)")


if __name__ == "__main__":
    main()
