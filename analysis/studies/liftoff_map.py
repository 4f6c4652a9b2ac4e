"""Lift-off maps: where, over speed and bump height (or another parameter), the wheel leaves the
road, how long it flies and how often.

For each speed the onset (the smallest bump height, or the value of the other parameter, at which
a lift-off occurs) is found by bisection to a tolerance; a grid of runs gives T_LC and the number
of lift-offs as images.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from wheelhop.analysis.studies.parallel import RunSetup, run_many, run_task
from wheelhop.analysis.studies.progress import progress
from wheelhop.analysis.studies.sweep import Axis, check_axis, field_metadata
from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError


@checked()
def onset(setup: RunSetup, speed_kmh: float, name: str, low: float, high: float, tol: float, integer: bool = False) -> dict[str, Any]:
    """Bisection for the value of ``name`` in [low, high] where lift-off starts, to ``tol``.

    The direction is found from the ends: the onset is where the lift-off count changes from
    zero. An integer field (N) is bisected over the integers, and its onset is the first integer
    with lift-off. Returns ``{"speed_kmh", "onset", "evaluations", "note"}``; onset is None when
    both ends agree (no onset in the range).
    """

    def lifts(value: float) -> bool:
        row = run_task(setup.task("onset", (("speed", speed_kmh), (name, value))))
        if row["status"] != "ok":
            raise ParameterError(name, value, f"the run at {speed_kmh} km/h failed: {row['error']}")
        return row["lift_offs"] > 0

    at_low, at_high = lifts(low), lifts(high)
    evaluations = 2
    if at_low == at_high:
        note = "lift-off across the whole range" if at_low else "no lift-off in the range"
        return {"speed_kmh": speed_kmh, "onset": None, "evaluations": evaluations, "note": note}
    lo, hi = (low, high) if at_high else (high, low)  # lo: no lift-off, hi: lift-off
    while abs(hi - lo) > (1 if integer else tol):
        mid = (lo + hi) // 2 if integer else 0.5 * (lo + hi)
        evaluations += 1
        if lifts(mid):
            hi = mid
        else:
            lo = mid
    found = hi if integer else 0.5 * (lo + hi)
    return {"speed_kmh": speed_kmh, "onset": found, "evaluations": evaluations, "note": f"bracket [{min(lo, hi):.6g}, {max(lo, hi):.6g}]"}


@dataclass(frozen=True)
class OnsetTask:
    """The onset bisection at one speed, as a task for the pool or Dask."""

    id: str
    setup: RunSetup
    speed_kmh: float
    name: str
    low: float
    high: float
    tol: float
    integer: bool = False

    def run(self) -> dict[str, Any]:
        return {"id": self.id, **onset(self.setup, self.speed_kmh, self.name, self.low, self.high, self.tol, self.integer)}


@checked()
def liftoff_map(
    setup: RunSetup,
    speeds_kmh: Sequence[float],
    name: str,
    values: Sequence[float],
    tol: float = 1e-3,
    workers: int = 2,
    client: Any = None,
    show_progress: bool = True,
) -> dict[str, Any]:
    """T_LC and lift-off counts over (speed, ``name``), and the onset curve.

    Returns ``{"speeds_kmh", "name", "values", "t_lc" (nv, ns), "lift_offs" (nv, ns), "onset",
    "failures"}``, and for a vehicle with axles (a setup whose rows carry it,
    :class:`~wheelhop.analysis.studies.axle_sweep.AxleRunSetup`) ``"first_lift_off_axle"`` (nv, ns):
    the axle that leaves the road first (1 = the front; None where none does).
    """
    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not tol > 0:
        raise ParameterError("tol", tol, "must be > 0")
    if len(values) < 2:
        raise ParameterError("range", list(values), "needs at least two values")
    speeds = [float(v) for v in speeds_kmh]
    vals = list(values)
    if any(not v > 0 for v in speeds):
        raise ParameterError("speeds", speeds, "must all be > 0 km/h")
    check_axis(Axis(name, tuple(vals)))  # each value against its field's rule, before any run
    setup.validate()
    integer = field_metadata(name)["kind"] == "int"
    tol = 1 if integer else tol
    tasks: list[Any] = [setup.task(f"{i}:{j}", (("speed", s), (name, v))) for i, v in enumerate(vals) for j, s in enumerate(speeds)]
    tasks += [OnsetTask(f"onset:{j}", setup, s, name, min(vals), max(vals), tol, integer) for j, s in enumerate(speeds)]
    t_lc = np.full((len(vals), len(speeds)), math.nan)
    lifts = np.full((len(vals), len(speeds)), -1)
    first_axle = np.zeros((len(vals), len(speeds)), dtype=int)  # a vehicle with axles' rows say which axle lifts off first
    axles = "first_lift_off_axle" in setup.columns()
    failures: list[dict[str, Any]] = []
    onsets: dict[int, dict[str, Any]] = {}
    for row in progress(run_many(tasks, workers, client), "lift-off map", show_progress, total=len(tasks)):
        if row["id"].startswith("onset:"):
            j = int(row["id"].split(":")[1])
            if row["status"] == "ok":
                onsets[j] = {k: row[k] for k in ("speed_kmh", "onset", "evaluations", "note")}
            else:
                onsets[j] = {"speed_kmh": speeds[j], "onset": None, "evaluations": None, "note": f"failed: {row['error']}"}
                failures.append({"speed_kmh": speeds[j], name: None, "error": row["error"]})
            continue
        i, j = (int(k) for k in row["id"].split(":"))
        if row["status"] == "ok":
            t_lc[i, j], lifts[i, j] = row["t_lc"], row["lift_offs"]
            first_axle[i, j] = row.get("first_lift_off_axle") or 0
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
        "unit": field_metadata(name).get("unit", "-"),
        "failures": failures,
        **({"first_lift_off_axle": [[int(x) if x > 0 else None for x in row] for row in first_axle]} if axles else {}),
    }


@checked()
def format_map(found: dict[str, Any], contact: str) -> str:
    """The onset at each speed, and the failures."""
    name = found["name"]
    how = "the first integer" if found["tolerance"] == 1 and isinstance(found["values"][0], int) else f"bisection to {found['tolerance']:g}"
    lines = [f"lift-off onset in {name} [{found['unit']}] ({how}), {contact} contact"]
    for o in found["onset"]:
        value = "-" if o["onset"] is None else f"{o['onset']:.4g}"
        lines.append(f"  {o['speed_kmh']:6.1f} km/h: onset {name} = {value}   ({o['note']})")
    if found["failures"]:
        lines.append(f"  {len(found['failures'])} runs failed; first: {found['failures'][0]['error']}")
    return "\n".join(lines)
