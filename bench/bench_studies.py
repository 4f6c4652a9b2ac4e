"""Benchmarks of the studies at scale (issue: compiled path, sweeps, lift-off maps).

Targets: the compiled path >= 3x faster than the plain one on the paper's case; 1000 runs of the
paper's case on 2 local workers <= 60 s; a Dask LocalCluster with 2 workers within 1.3x of the
local pool.

Run: ``python bench/bench_studies.py [--runs 1000]``; the figures go to ``bench/results/bench_studies.json`` (the
targets hold for 1000 runs).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from common import Results, cpu_time, machine, report, timeit

from wheelhop.analysis.studies.parallel import RunSetup
from wheelhop.analysis.studies.sweep import Axis, plan_sweep, sweep
from wheelhop.model import IDAS, CompiledRK4, Parameters, simulate


def timed_sweep(results: Results, runs: int, compiled: bool, scheduler: str | None = None) -> float:
    # 1000 runs of the paper's case: the speed varied by a hair around 15 km/h, so that each run is
    # a distinct row of the sweep.
    axis = Axis("speed", tuple(15.0 + 1e-6 * k for k in range(runs)))
    with tempfile.TemporaryDirectory() as tmp:
        started, cpu = time.perf_counter(), cpu_time()
        setup = RunSetup(solver=CompiledRK4()) if compiled else RunSetup()  # the default path
        plan = plan_sweep(setup, [axis], Path(tmp) / "s.csv", workers=2, scheduler=scheduler)
        rows = list(sweep(plan, show_progress=False))
        elapsed, cpu = time.perf_counter() - started, cpu_time() - cpu
    failed = sum(r["status"] != "ok" for r in rows)
    label = f"{runs} runs, 2 workers, {'compiled' if compiled else 'plain'}{', Dask' if scheduler else ''}"
    print(f"{label}: {elapsed:.1f} s ({failed} failed)")
    results.time(label, cpu, elapsed, "<= 60 s" if runs == 1000 and not scheduler else None, failed=failed)
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1000, help="runs per sweep (the targets are for 1000)")
    runs = parser.parse_args().runs
    print(machine())
    results = Results("bench_studies")
    paper = Parameters()
    simulate(paper, solver=CompiledRK4())  # compile (or load) once
    idas = timeit(lambda: simulate(paper, solver=IDAS()), repeat=11)
    plain = timeit(lambda: simulate(paper), repeat=11)
    fast = timeit(lambda: simulate(paper, solver=CompiledRK4()), repeat=11)
    report("paper case, IDAS", idas, results=results)
    report("paper case, default path (Auto)", plain, results=results)
    report("paper case, compiled path", fast, results=results)
    print(
        f"{'':<55} ratio against IDAS {idas['median'] / fast['median']:.2f}x, against the default path "
        f"{plain['median'] / fast['median']:.2f}x (target >= 3x)"
    )
    results.value("speed-up of the compiled path against the default path", plain["median"] / fast["median"], "x", target=">= 3x")
    results.value("speed-up of the compiled path against IDAS", idas["median"] / fast["median"], "x")
    local_plain = timed_sweep(results, runs, compiled=False)
    local_fast = timed_sweep(results, runs, compiled=True)
    print(f"target: 1000 runs <= 60 s: plain {'OK' if local_plain <= 60 else 'MISSED'}, compiled {'OK' if local_fast <= 60 else 'MISSED'}")
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None) as cluster:
        dask_fast = timed_sweep(results, runs, compiled=True, scheduler=cluster.scheduler_address)
    print(f"Dask / local pool = {dask_fast / local_fast:.2f} (target <= 1.3)")
    results.value("Dask / local pool, wall", dask_fast / local_fast, "x", target="<= 1.3")
    results.write()


if __name__ == "__main__":
    main()
