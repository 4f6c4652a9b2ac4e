"""The lift-off map's onsets that the guide quotes (docs/guide/scale.rst): ``wheelhop liftoff-map
--modes 0 --speeds 10:30:10`` (rigid road, the unilateral law, the paper's bump, bisection of hE to
1 mm), run as a user runs it, its onsets and brackets recorded, and its time.

Run: ``python bench/bench_liftoff.py``; the figures go to ``bench/results/bench_liftoff.json``.
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import time

from common import Results, machine

COMMAND = [sys.executable, "-m", "wheelhop.analysis.cli", "liftoff-map", "--modes", "0", "--speeds", "10:30:10", "--workers", "1", "--json"]


def main() -> None:
    print(machine())
    results = Results("bench_liftoff")
    started = time.perf_counter()
    done = subprocess.run(COMMAND, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - started
    found = json.loads(done.stdout)
    for row in found["onset"]:
        low, high = (float(v) for v in row["note"].removeprefix("bracket [").removesuffix("]").split(","))
        label = f"onset hE at {row['speed_kmh']:g} km/h"
        results.add(label, {"value": 1e3 * row["onset"], "unit": "mm", "bracket_mm": [1e3 * low, 1e3 * high], "evaluations": row["evaluations"]})
        print(f"{label}: {1e3 * row['onset']:.2f} mm, in [{1e3 * low:.2f}, {1e3 * high:.2f}] mm")
    child = resource.getrusage(resource.RUSAGE_CHILDREN)  # the command ran in a child: its CPU time
    results.time("liftoff-map --modes 0 --speeds 10:30:10, 1 worker", child.ru_utime + child.ru_stime, wall)
    print(f"{wall:.1f} s wall")
    results.write()


if __name__ == "__main__":
    main()
