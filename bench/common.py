"""Helpers shared by the benchmarks: timing by repetition, and a description of the machine."""

from __future__ import annotations

import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

# The independent solve_ivp implementation lives with the tests (tests/reference_solve_ivp.py); the
# benchmarks use it as their speed baseline.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))


def machine() -> str:
    """CPU model, core count and Python version, for the README's performance table."""
    model = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as fh:
            for line in fh:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}"


def timeit(fn: Callable[[], object], repeat: int = 5, warmup: int = 1) -> dict[str, float]:
    """Wall-clock times of ``fn()`` over ``repeat`` calls after ``warmup`` calls: median, min, max [s]."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return {"median": statistics.median(times), "min": min(times), "max": max(times)}


def report(name: str, stats: dict[str, float], target: float | None = None) -> None:
    """Print one benchmark line: median (min-max) against a target, all in seconds."""
    verdict = "" if target is None else ("  OK" if stats["median"] <= target else "  MISSED")
    goal = "" if target is None else f"  target <= {target:g} s"
    print(f"{name:<55} {stats['median']:9.4f} s  ({stats['min']:.4f}-{stats['max']:.4f}){goal}{verdict}")
