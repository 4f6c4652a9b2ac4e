"""Benchmarks of the linear analyses (issue: linearisation, modes, frequency, random roads, IRI).

Targets:
- linearisation, modes and a 1000-point frequency response for N = 5: <= 0.5 s;
- a Lyapunov RMS: <= 50 ms;
- IRI of 1 km of profile at 0.25 m spacing: <= 0.2 s.

Run: ``python bench/bench_linear.py``; the figures go to ``bench/results/bench_linear.json``.
"""

from __future__ import annotations

import numpy as np
from common import Results, machine, report, timeit

from wheelhop.analysis.studies.frequency import frequency_response
from wheelhop.analysis.studies.iri import iri
from wheelhop.analysis.studies.modes import modes
from wheelhop.analysis.studies.random_road import RoadSpectrum, rms_lyapunov
from wheelhop.model import Parameters, from_kmh
from wheelhop.model.linearise import linearise


def main() -> None:
    print(machine())
    results = Results("bench_linear")
    params = Parameters()
    f = np.geomspace(0.1, 100.0, 1000)

    def linear_chain() -> None:
        sys = linearise(params)
        modes(sys, params)
        frequency_response(sys, f)

    report("linearise + modes + 1000-point response, N = 5", timeit(linear_chain, repeat=7), 0.5, results)
    sys = linearise(params)
    road = RoadSpectrum("C", from_kmh(60))
    report("Lyapunov RMS (class C, 60 km/h, N = 5)", timeit(lambda: rms_lyapunov(sys, road), repeat=21), 0.05, results)
    x = np.arange(0.0, 1000.0 + 0.125, 0.25)
    z = np.cumsum(np.random.default_rng(0).normal(0.0, 1e-3, x.size))
    report("IRI of 1 km at 0.25 m", timeit(lambda: iri(x, z), repeat=11), 0.2, results)
    results.write()


if __name__ == "__main__":
    main()
