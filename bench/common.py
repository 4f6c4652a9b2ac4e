"""Helpers shared by the benchmarks: timing by repetition, and a description of the machine."""

from __future__ import annotations

import datetime
import json
import os
import platform
import resource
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


def cpu_time() -> float:
    """CPU time of this process and of its finished children (workers) [s]."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def timeit(fn: Callable[[], object], repeat: int = 5, warmup: int = 1) -> dict[str, float]:
    """Wall-clock times of ``fn()`` over ``repeat`` calls after ``warmup`` calls: median, min, max [s],
    and the median CPU time ``cpu`` [s]."""
    for _ in range(warmup):
        fn()
    times, cpu = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), cpu_time()
        fn()
        times.append(time.perf_counter() - t)
        cpu.append(cpu_time() - c)
    return {"median": statistics.median(times), "min": min(times), "max": max(times), "cpu": statistics.median(cpu)}


class Results:
    """One benchmark run's figures, written to ``bench/results/<name>.json`` with the machine
    (``lscpu``'s model name, cores, the load average at the start and at the end of the run, the
    script's arguments), the date and each figure, so that the README and the docs' Benchmarks page
    quote one recorded run.

    A timed figure is ``{"median", "min", "max": wall [s], "cpu": CPU [s]}``; any other figure is
    ``{"value": ..., "unit": ...}``; either carries ``"target"`` (text, e.g. ``"<= 0.5 s"``) where
    the script knows one. Writing replaces the file: one run, one file."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.figures: dict[str, object] = {}
        self.load_start = os.getloadavg()

    def add(self, label: str, value: object, target: str | None = None) -> None:
        if target is not None:
            value = {**value, "target": target} if isinstance(value, dict) else {"value": value, "target": target}
        self.figures[label] = value

    def time(self, label: str, cpu: float, wall: float, target: str | None = None, **extra: object) -> None:
        """One timed run (CPU and wall [s]), as a figure of one repeat."""
        self.add(label, {"median": wall, "min": wall, "max": wall, "cpu": cpu, **extra}, target)

    def value(self, label: str, value: object, unit: str = "", target: str | None = None) -> None:
        """A figure that is not a time (a ratio, a memory peak, an error)."""
        self.add(label, {"value": value, "unit": unit}, target)

    def write(self) -> Path:
        out = Path(__file__).resolve().parent / "results" / f"{self.name}.json"
        out.parent.mkdir(exist_ok=True)
        load = {"start": list(self.load_start), "end": list(os.getloadavg())}
        data = {"benchmark": self.name, "machine": machine(), "model_name": _lscpu_model(), "cores": os.cpu_count(), "load_average": load,
                "arguments": sys.argv[1:], "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"), "figures": self.figures}  # fmt: skip
        out.write_text(json.dumps(data, indent=2, default=float) + "\n", encoding="utf-8")
        print(f"written: {out}")
        return out


def _lscpu_model() -> str:
    import subprocess

    try:
        text = subprocess.run(["lscpu"], capture_output=True, text=True, check=False, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return next((line.split(":", 1)[1].strip() for line in text.splitlines() if line.startswith("Model name")), "unknown")


def report(name: str, stats: dict[str, float], target: float | None = None, results: Results | None = None) -> None:
    """Print one benchmark line: median (min-max) against a target, all in seconds; and record it in
    ``results`` when given."""
    verdict = "" if target is None else ("  OK" if stats["median"] <= target else "  MISSED")
    goal = "" if target is None else f"  target <= {target:g} s"
    cpu = f", CPU {stats['cpu']:.4f} s" if "cpu" in stats else ""
    print(f"{name:<55} {stats['median']:9.4f} s  ({stats['min']:.4f}-{stats['max']:.4f}{cpu}){goal}{verdict}")
    if results is not None:
        results.add(name, stats, None if target is None else f"<= {target:g} s")
