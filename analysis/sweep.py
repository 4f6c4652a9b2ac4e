"""Parameter sweeps: a grid or a seeded random design, run in parallel, written as they finish,
resumable.

Every finished run (successful or failed) is appended to the CSV at once, one complete line per
write, flushed to disk. Running the same sweep again skips the runs already in the file: a
finished run is never redone and never lost. The sweep's description is kept beside the CSV
(``FILE.sweep.json``, written atomically); resuming with a different description is refused. A
line cut short by a kill is dropped on resume and its run redone.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from wheelhop.analysis.parallel import run_many
from wheelhop.analysis.progress import progress
from wheelhop.model.atomic import write_text_atomic
from wheelhop.model.errors import ParameterError
from wheelhop.model.parameters import Parameters

RESULT_COLUMNS = ("acc_rms", "Q_rms", "t_lc", "lift_offs", "first_lift_off", "status", "error", "seconds")
#: Names that can be varied besides the parameters: the speed in km/h.
ALIASES = ("speed",)


@dataclass(frozen=True)
class Axis:
    """One varied quantity: a name and its values (grid) or its range (random design)."""

    name: str
    values: tuple[float, ...]


def parse_axis(text: str, random: bool) -> Axis:
    """``NAME=START:STOP:STEP`` (grid, STOP included), ``NAME=a,b,c`` (list) or, for a random
    design, ``NAME=LOW:HIGH``."""
    name, sep, spec = text.partition("=")
    name = name.strip()
    if not sep or not name or not spec:
        raise ParameterError("--vary", text, "must have the form NAME=START:STOP:STEP, NAME=a,b,c or NAME=LOW:HIGH")
    if name not in ALIASES:
        Parameters()._group_of(name)  # unknown names are rejected with the list of valid ones
    try:
        numbers = [float(v) for v in (spec.split(",") if "," in spec else spec.split(":"))]
    except ValueError:
        raise ParameterError("--vary", text, "values must be numbers") from None
    if not all(math.isfinite(v) for v in numbers):
        raise ParameterError("--vary", text, "values must be finite")
    if random:
        if len(numbers) != 2 or not numbers[0] < numbers[1]:
            raise ParameterError("--vary", text, "a random design needs NAME=LOW:HIGH with LOW < HIGH")
        return Axis(name, (numbers[0], numbers[1]))
    if "," in spec:
        return Axis(name, tuple(numbers))
    if len(numbers) != 3:
        raise ParameterError("--vary", text, "a grid needs NAME=START:STOP:STEP")
    start, stop, step = numbers
    if not step > 0 or stop < start:
        raise ParameterError("--vary", text, "needs STEP > 0 and STOP >= START")
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    return Axis(name, tuple(float(v) for v in np.round(start + step * np.arange(count), 12)))


def design(axes: Sequence[Axis], samples: int | None = None, seed: int = 0) -> list[dict[str, float]]:
    """The runs: the grid over all axes, or ``samples`` uniform random points in their ranges."""
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise ParameterError("--vary", names, "each name may be varied once")
    if samples is None:
        return [dict(zip(names, combo)) for combo in itertools.product(*(a.values for a in axes))]
    if samples < 1:
        raise ParameterError("--samples", samples, "must be >= 1")
    rng = np.random.default_rng(seed)
    lows = np.array([a.values[0] for a in axes])
    highs = np.array([a.values[1] for a in axes])
    points = lows + (highs - lows) * rng.random((samples, len(axes)))
    return [dict(zip(names, (float(v) for v in row))) for row in points]


class SweepFile:
    """The CSV of a sweep and its description, with resume."""

    def __init__(self, path: str | os.PathLike[str], spec: dict[str, Any], names: Sequence[str]) -> None:
        self.path = Path(path)
        self.spec_path = self.path.with_name(self.path.name + ".sweep.json")
        self.columns = ["id", *names, *RESULT_COLUMNS]
        text = json.dumps(spec, sort_keys=True, indent=1)
        if self.path.exists():
            if not self.spec_path.exists() or self.spec_path.read_text() != text:
                raise ParameterError("--out", str(self.path), "holds a different sweep (or no sweep description); choose another file")
            self._drop_partial_line()
        else:
            write_text_atomic(self.spec_path, text)
            write_text_atomic(self.path, ",".join(self.columns) + "\n")

    def _drop_partial_line(self) -> None:
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            with open(self.path, "r+b") as fh:
                fh.truncate(data.rfind(b"\n") + 1)

    def done(self) -> set[str]:
        """Ids of the runs already in the file."""
        with open(self.path, newline="", encoding="utf-8") as fh:
            return {row["id"] for row in csv.DictReader(fh) if row.get("status")}

    def rows(self) -> list[dict[str, str]]:
        with open(self.path, newline="", encoding="utf-8") as fh:
            return list(csv.DictReader(fh))

    def append(self, row: dict[str, Any]) -> None:
        """Write one complete line in a single write and push it to disk."""
        buffer = io.StringIO()
        csv.writer(buffer, lineterminator="\n").writerow(["" if row.get(c) is None else row.get(c) for c in self.columns])
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
        try:
            os.write(fd, buffer.getvalue().encode("utf-8"))
            os.fsync(fd)
        finally:
            os.close(fd)


def sweep(
    base: Parameters,
    axes: Sequence[Axis],
    out: str | os.PathLike[str],
    samples: int | None = None,
    seed: int = 0,
    run: dict[str, Any] | None = None,
    workers: int = 2,
    scheduler: str | None = None,
    show_progress: bool = True,
) -> Iterator[dict[str, Any]]:
    """Run (or resume) a sweep, yielding each new row as it is written.

    Parameters
    ----------
    base : Parameters
        Everything not varied.
    axes : sequence of Axis
        The varied quantities (parameter names, or ``speed`` in km/h).
    out : path-like
        The CSV.
    samples, seed : optional
        A seeded random design of ``samples`` points instead of the grid.
    run : dict, optional
        Simulation settings: ``contact``, ``method``, ``events``, ``compiled``, ``road`` (see
        :func:`wheelhop.analysis.parallel.run_task`).
    workers, scheduler :
        Local processes, or a Dask scheduler address.
    """
    run = dict(run or {})
    points = design(axes, samples, seed)
    spec = {
        "axes": [[a.name, list(a.values)] for a in axes],
        "samples": samples,
        "seed": seed,
        "run": run,
        "parameters": base.to_toml(),
    }
    file = SweepFile(out, spec, [a.name for a in axes])
    done = file.done()
    tasks = [{"id": f"{i:06d}", "values": values, "parameters": spec["parameters"], **run} for i, values in enumerate(points)]
    todo = [t for t in tasks if t["id"] not in done]
    for row in progress(run_many(todo, workers, scheduler), "sweep", show_progress, total=len(todo)):
        file.append(row)
        yield row
