"""Benchmark: building the symbolic model and all its Functions (issue: core package).

Targets: <= 0.5 s for N = 5 and <= 5 s for N = 50.

Run: ``python bench/bench_model.py``; the figures go to ``bench/results/bench_model.json``.
"""

from __future__ import annotations

from common import Results, machine, report, timeit

from wheelhop.model.export import model_functions
from wheelhop.model.physics.equations import QuarterCarModel, Structure


def build(N: int) -> None:
    model = QuarterCarModel(Structure(N=N))
    model_functions(model)


if __name__ == "__main__":
    print(machine())
    results = Results("bench_model")
    report("build model + Functions, N = 5", timeit(lambda: build(5), repeat=7), 0.5, results)
    report("build model + Functions, N = 50", timeit(lambda: build(50), repeat=3), 5.0, results)
    results.write()
