"""The BLAS's threads and a busy core (issue 18): the default path at N = 20 and N = 50 with the
BLAS libraries' default threads and with the one thread the solvers hold them to during a run
(:mod:`wheelhop.model.solvers.threads`), on a quiet machine and with another core busy (a
busy-loop process started for the measurement), in one run. CPU time (every thread of this
process) and wall time of one 5-s run of the paper's case, after a first run that builds the
model and the solver.

Run: ``python bench/bench_threads.py [--repeat 3] [--idas]``; the figures go to ``bench/results/bench_threads.json``.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

from common import Results, machine
from threadpoolctl import threadpool_info

from wheelhop.model import IDAS, Structure, simulate
from wheelhop.model.solvers import threads


def measure(N: int, kernel_threads: int | None, repeat: int, solver: object | None) -> tuple[float, float, str]:
    """Median CPU and wall time [s] of a run, with the kernels' BLAS threads ``kernel_threads``
    (None: the BLAS's default), and the method that ran."""
    threads.KERNEL_THREADS = kernel_threads
    try:
        simulate(structure=Structure(N=N), solver=solver)  # builds
        cpu, wall = [], []
        for _ in range(repeat):
            c, w = time.process_time(), time.perf_counter()
            r = simulate(structure=Structure(N=N), solver=solver)
            cpu.append(time.process_time() - c)
            wall.append(time.perf_counter() - w)
    finally:
        threads.KERNEL_THREADS = 1
    return statistics.median(cpu), statistics.median(wall), r.method


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--idas", action="store_true", help="also IDAS at N = 20")
    args = parser.parse_args()
    blas = ", ".join(f"{i['internal_api']} {i['version']} ({i['num_threads']} threads)" for i in threadpool_info() if i["user_api"] == "blas")
    print(f"{machine()}; BLAS: {blas or 'none loaded yet'}")
    results = Results("bench_threads")
    cases = [(20, None), (50, None)] + ([(20, IDAS())] if args.idas else [])
    rows = []
    for busy in (False, True):
        spinner = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if busy else None
        try:
            time.sleep(0.2 if busy else 0.0)
            for N, solver in cases:
                for kernel_threads in (None, 1):
                    cpu, wall, method = measure(N, kernel_threads, args.repeat, solver)
                    rows.append((busy, N, method, kernel_threads, cpu, wall))
                    label = "default" if kernel_threads is None else str(kernel_threads)
                    results.time(f"{'busy' if busy else 'quiet'} core, N = {N}, {method}, BLAS threads {label}", cpu, wall, repeat=args.repeat)
                    print(
                        f"{'busy' if busy else 'quiet'} core  N = {N:<3} {method:<12} BLAS threads {label:<8} CPU {cpu:7.3f} s  wall {wall:7.3f} s",
                        flush=True,
                    )
        finally:
            if spinner is not None:
                spinner.kill()
                spinner.wait()
    print("ratio default / 1 thread, CPU and wall:")
    keys = sorted({(b, n, m) for b, n, m, *_ in rows}, key=lambda key: (key[0], key[2] == "idas", key[1]))
    for busy, N, method in keys:
        pair = {k: (c, w) for b, n, m, k, c, w in rows if (b, n, m) == (busy, N, method)}
        cpu, wall = pair[None][0] / pair[1][0], pair[None][1] / pair[1][1]
        print(f"  {'busy' if busy else 'quiet'} core N = {N:<3} {method:<12} CPU {cpu:.2f}  wall {wall:.2f}")
        results.value(f"ratio default / 1 BLAS thread, {'busy' if busy else 'quiet'} core, N = {N}, {method}", {"cpu": cpu, "wall": wall}, "x")
    results.write()


if __name__ == "__main__":
    main()
