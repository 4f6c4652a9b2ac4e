"""Lift-off maps: where, over speed and bump height (or another parameter), the wheel leaves the
road, how long it flies and how often.

For each speed the onset (the smallest bump height, or the value of the other parameter, at which
a lift-off occurs) is found by bisection to a tolerance; a grid of runs gives T_LC and the number
of lift-offs as images.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from wheelhop.analysis.parallel import run_many, run_task
from wheelhop.model.errors import ParameterError, WheelhopError
from wheelhop.model.parameters import Parameters


def _task(base: Parameters, speed: float, name: str, value: float, run: dict[str, Any], tag: str) -> dict[str, Any]:
    return {"id": tag, "values": {"speed": speed, name: value}, "parameters": base.to_toml(), **run}


def onset(
    base: Parameters, speed_kmh: float, name: str, low: float, high: float, tol: float, run: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Bisection for the value of ``name`` in [low, high] where lift-off starts, to ``tol``.

    The direction is found from the ends: the onset is where the lift-off count changes from
    zero. Returns ``{"speed_kmh", "onset", "evaluations", "note"}``; onset is None when both ends
    agree (no onset in the range).
    """
    run = dict(run or {})

    def lifts(value: float) -> bool:
        row = run_task(_task(base, speed_kmh, name, value, run, "onset"))
        if row["status"] != "ok":
            raise ParameterError(name, value, f"the run at {speed_kmh} km/h failed: {row['error']}")
        return row["lift_offs"] > 0

    at_low, at_high = lifts(low), lifts(high)
    evaluations = 2
    if at_low == at_high:
        note = "lift-off across the whole range" if at_low else "no lift-off in the range"
        return {"speed_kmh": speed_kmh, "onset": None, "evaluations": evaluations, "note": note}
    lo, hi = (low, high) if at_high else (high, low)  # lo: no lift-off, hi: lift-off
    while abs(hi - lo) > tol:
        mid = 0.5 * (lo + hi)
        evaluations += 1
        if lifts(mid):
            hi = mid
        else:
            lo = mid
    return {"speed_kmh": speed_kmh, "onset": 0.5 * (lo + hi), "evaluations": evaluations, "note": f"bracket [{min(lo, hi):.6g}, {max(lo, hi):.6g}]"}


def onset_task(task: dict[str, Any]) -> dict[str, Any]:
    """A picklable wrapper of :func:`onset` for the process pool and Dask; a failure is recorded."""
    base = Parameters.from_toml(task["parameters"])
    try:
        found = onset(base, task["speed"], task["name"], task["low"], task["high"], task["tol"], task["run"])
    except WheelhopError as exc:
        found = {"speed_kmh": task["speed"], "onset": None, "evaluations": None, "note": f"failed: {exc}"}
    return {"id": task["id"], **found}


def liftoff_map(
    base: Parameters,
    speeds_kmh: Sequence[float],
    name: str,
    values: Sequence[float],
    tol: float = 1e-3,
    run: dict[str, Any] | None = None,
    workers: int = 2,
    scheduler: str | None = None,
) -> dict[str, Any]:
    """T_LC and lift-off counts over (speed, ``name``), and the onset curve.

    Returns ``{"speeds_kmh", "name", "values", "t_lc" (nv, ns), "lift_offs" (nv, ns), "onset"}``.
    """
    if not tol > 0:
        raise ParameterError("--tol", tol, "must be > 0")
    if len(values) < 2:
        raise ParameterError("--range", values, "needs at least two values")
    base._group_of(name)
    run = dict(run or {})
    speeds = [float(v) for v in speeds_kmh]
    vals = [float(v) for v in values]
    if any(not v > 0 for v in speeds):
        raise ParameterError("--speeds", speeds, "must all be > 0 km/h")
    text = base.to_toml()
    tasks = [_task(base, s, name, v, run, f"{i}:{j}") for i, v in enumerate(vals) for j, s in enumerate(speeds)]
    tasks += [
        {"kind": "onset", "id": f"onset:{j}", "parameters": text, "speed": s, "name": name,
         "low": min(vals), "high": max(vals), "tol": tol, "run": run}
        for j, s in enumerate(speeds)
    ]  # fmt: skip
    t_lc = np.full((len(vals), len(speeds)), math.nan)
    lifts = np.full((len(vals), len(speeds)), -1)
    failures: list[dict[str, Any]] = []
    onsets: dict[int, dict[str, Any]] = {}
    for row in run_many(tasks, workers, scheduler):
        if row["id"].startswith("onset:"):
            onsets[int(row["id"].split(":")[1])] = {k: v for k, v in row.items() if k != "id"}
            continue
        i, j = (int(k) for k in row["id"].split(":"))
        if row["status"] == "ok":
            t_lc[i, j], lifts[i, j] = row["t_lc"], row["lift_offs"]
        else:
            failures.append({"speed_kmh": speeds[j], name: vals[i], "error": row["error"]})
    return {
        "speeds_kmh": speeds,
        "name": name,
        "values": vals,
        "t_lc": [[None if math.isnan(x) else float(x) for x in row] for row in t_lc],
        "lift_offs": [[None if x < 0 else int(x) for x in row] for row in lifts],
        "onset": [onsets[j] for j in range(len(speeds))],
        "tolerance": tol,
        "failures": failures,
    }
