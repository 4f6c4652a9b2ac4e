"""Parameter sweeps: a grid or a seeded random design, run in parallel, written as they finish,
resumable.

Every finished run (successful or failed) is appended to the CSV at once, one complete line per
write, flushed to disk. Running the same sweep again skips the runs already in the file: a
finished run is never redone and never lost; ``retry_failed`` runs the failed ones again. The
sweep's description is kept beside the CSV (``FILE.sweep.json``, written atomically); resuming
with a different description is refused. A line cut short by a kill is dropped on resume and its
run redone. Everything that can be checked before the first run is: the axes (each value against
its field's rule), the road, the solver, the workers or the scheduler, the output path.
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

from wheelhop.analysis.studies.axle_sweep import vehicle_field_metadata
from wheelhop.analysis.studies.config import Config
from wheelhop.analysis.studies.parallel import ALIASES, RESULT_COLUMNS, RunSetup, check_workers, connect, run_many
from wheelhop.analysis.studies.progress import progress
from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import check_value, parse_text
from wheelhop.model.files import check_writable, write_text_atomic


@dataclass(frozen=True)
class Axis:
    """One varied quantity: a name and its values (grid) or its range (random design)."""

    name: str
    values: tuple[Any, ...]


@checked()
def field_metadata(name: str) -> dict[str, Any]:
    """The metadata (kind, unit, doc, rule) of a field that can be varied (``speed`` included; a
    vehicle with axles' values too, :func:`~wheelhop.analysis.studies.axle_sweep.vehicle_field_metadata`)."""
    try:
        meta = Config.metadata(ALIASES.get(name, name))
    except ParameterError:
        vehicle = vehicle_field_metadata(name)
        if vehicle is None:
            raise
        return vehicle
    return {**meta, "unit": "km/h"} if name == "speed" else meta


@checked()
def parse_axis(text: str, random: bool, option: str = "vary") -> Axis:
    """``NAME=START:STOP:STEP`` (grid, STOP included), ``NAME=a,b,c`` (list) or, for a random
    design, ``NAME=LOW:HIGH``. Integer fields (N) take integers, choices (pressure_law) take names
    in a list; every value is checked against its field's rule. Errors name ``option``, the
    option the text came from."""
    name, sep, spec = text.partition("=")
    name = name.strip()
    if not sep or not name or not spec:
        raise ParameterError(option, text, "must have the form NAME=START:STOP:STEP, NAME=a,b,c or NAME=LOW:HIGH")
    meta = field_metadata(name)
    if meta["kind"] == "choice":
        if random or ":" in spec:
            raise ParameterError(option, text, f"{name} takes a list of names, e.g. {name}={','.join(meta['choices'][:2])}")
        values = tuple(v.strip() for v in spec.split(","))
    else:
        parts = spec.split(",") if "," in spec else spec.split(":")
        kind = dict(meta, kind="float") if (meta["kind"] == "int" and random) else meta
        numbers = [parse_text(name, v, kind) for v in parts]
        if not all(math.isfinite(v) for v in numbers):
            raise ParameterError(option, text, "values must be finite")
        if random:
            if meta["kind"] == "int":
                raise ParameterError(option, text, f"{name} is an integer: give it a list or a grid, not a random range")
            if len(numbers) != 2 or not numbers[0] < numbers[1]:
                raise ParameterError(option, text, "a random design needs NAME=LOW:HIGH with LOW < HIGH")
            values = (numbers[0], numbers[1])
        elif "," in spec:
            values = tuple(numbers)
        else:
            if len(numbers) != 3:
                raise ParameterError(option, text, "a grid needs NAME=START:STOP:STEP")
            start, stop, step = numbers
            if not step > 0 or stop < start:
                raise ParameterError(option, text, "needs STEP > 0 and STOP >= START")
            count = int(math.floor((stop - start) / step + 1e-9)) + 1
            grid = start + step * np.arange(count)
            values = tuple(int(round(v)) for v in grid) if meta["kind"] == "int" else tuple(float(v) for v in np.round(grid, 12))
    axis = Axis(name, values)
    check_axis(axis)
    return axis


@checked()
def parse_range(name: str, spec: str, option: str) -> Axis:
    """The values of an option that names its field itself (``--speeds START:STOP:STEP`` or
    ``a,b,c``): :func:`parse_axis` of ``name=spec``, its errors naming ``option`` and the text as
    typed (``spec``), with the syntax of the option, not ``--vary``'s."""
    try:
        return parse_axis(f"{name}={spec}", random=False, option=option)
    except ParameterError as exc:
        if exc.field not in (option, name):
            raise
        value = spec if exc.value == f"{name}={spec}" else exc.value
        rule = exc.rule.replace("NAME=START:STOP:STEP, NAME=a,b,c or NAME=LOW:HIGH", "START:STOP:STEP or a,b,c")
        rule = rule.replace("NAME=START:STOP:STEP", "START:STOP:STEP or a,b,c").replace(f"{name}=", "")
        raise ParameterError(option, value, rule if exc.field == option else f"{name} {rule}") from None


@checked()
def check_axis(axis: Axis) -> None:
    """Check every value of an axis against its field's own rule. Rules that tie several fields
    together (the static tyre deflection below r0) are checked run by run: a run that breaks one
    is recorded as failed."""
    meta = field_metadata(axis.name)
    for value in axis.values:
        check_value(axis.name, value, meta)


@checked()
def design(axes: Sequence[Axis], samples: int | None = None, seed: int = 0) -> Iterator[dict[str, Any]]:
    """The runs, lazily: the grid over all axes, or ``samples`` uniform random points."""
    names = [a.name for a in axes]
    fields = [ALIASES.get(n, n) for n in names]
    if len(set(fields)) != len(fields):
        raise ParameterError("vary", names, "each field may be varied once (speed is V in km/h)")
    if samples is None:
        for combo in itertools.product(*(a.values for a in axes)):
            yield dict(zip(names, combo))
        return
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise ParameterError("samples", samples, "must be an integer >= 1")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ParameterError("design_seed", seed, "must be an integer >= 0")
    rng = np.random.default_rng(seed)
    lows = np.array([a.values[0] for a in axes])
    highs = np.array([a.values[1] for a in axes])
    left = samples
    while left:
        block = min(left, 4096)
        for row in lows + (highs - lows) * rng.random((block, len(axes))):
            yield dict(zip(names, (float(v) for v in row)))
        left -= block


@checked()
def design_size(axes: Sequence[Axis], samples: int | None) -> int:
    """The number of runs of a design."""
    return samples if samples is not None else math.prod(len(a.values) for a in axes)


class SweepFile:
    """The CSV of a sweep and its description, with resume."""

    def __init__(self, path: str | os.PathLike[str], spec: dict[str, Any], names: Sequence[str], results: Sequence[str] = RESULT_COLUMNS) -> None:
        self.path = Path(path)
        self.spec_path = self.path.with_name(self.path.name + ".sweep.json")
        self.columns = ["id", *names, *results]
        self.text = json.dumps(spec, sort_keys=True, indent=1)
        check_writable(self.path)

    def open(self) -> None:
        """Create the file, or check that the one there holds this sweep (and drop a cut line)."""
        if self.path.exists():
            if not self.spec_path.exists() or self.spec_path.read_text() != self.text:
                raise ParameterError("out", str(self.path), "holds a different sweep (or no sweep description); choose another file")
            self._drop_partial_line()
        else:
            write_text_atomic(self.spec_path, self.text)
            write_text_atomic(self.path, ",".join(self.columns) + "\n")

    def _drop_partial_line(self) -> None:
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            with open(self.path, "r+b") as fh:
                fh.truncate(data.rfind(b"\n") + 1)

    def rows(self) -> list[dict[str, str]]:
        with open(self.path, newline="", encoding="utf-8") as fh:
            return list(csv.DictReader(fh))

    def done(self) -> set[str]:
        """Ids of the runs already in the file."""
        return {row["id"] for row in self.rows() if row.get("status")}

    def drop_failed(self) -> int:
        """Remove the failed runs' lines (atomically), so that they run again; their number."""
        rows = self.rows()
        keep = [r for r in rows if r.get("status") != "failed"]
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=self.columns, lineterminator="\n")
        writer.writeheader()
        writer.writerows(keep)
        write_text_atomic(self.path, buffer.getvalue())
        return len(rows) - len(keep)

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


@dataclass(frozen=True)
class SweepPlan:
    """A sweep checked and ready to run: its setup, design, file and where it runs."""

    setup: RunSetup
    axes: tuple[Axis, ...]
    samples: int | None
    seed: int
    file: SweepFile
    workers: int
    scheduler: str | None

    @property
    def size(self) -> int:
        return design_size(self.axes, self.samples)


@checked()
def plan_sweep(
    setup: RunSetup,
    axes: Sequence[Axis],
    out: str | os.PathLike[str],
    samples: int | None = None,
    seed: int = 0,
    workers: int = 2,
    scheduler: str | None = None,
) -> SweepPlan:
    """Check everything a sweep can check before it runs (nothing is written yet)."""
    axes = tuple(axes)
    if not axes:
        raise ParameterError("vary", None, "needs at least one axis")
    for axis in axes:
        check_axis(axis)
    next(design(axes, samples, seed))  # checks names, samples, seed
    setup.validate()
    if scheduler is None:
        check_workers(workers)
    spec = {
        "axes": [[a.name, list(a.values)] for a in axes],
        "samples": samples,
        "seed": seed,
        "setup": setup.describe(),
    }
    return SweepPlan(setup, axes, samples, seed, SweepFile(out, spec, [a.name for a in axes], setup.columns()), workers, scheduler)


@checked()
def sweep(plan: SweepPlan, retry_failed: bool = False, show_progress: bool = True) -> Iterator[dict[str, Any]]:
    """Run (or resume) a planned sweep, yielding each new row as it is written."""
    client = connect(plan.scheduler) if plan.scheduler is not None else None
    try:
        plan.file.open()
        if retry_failed:
            plan.file.drop_failed()
        done = plan.file.done()
        tasks = (
            plan.setup.task(f"{i:06d}", tuple(values.items()))
            for i, values in enumerate(design(plan.axes, plan.samples, plan.seed))
            if f"{i:06d}" not in done
        )
        total = plan.size - len(done)
        for row in progress(run_many(tasks, plan.workers, client), "sweep", show_progress, total=total):
            plan.file.append(row)
            yield row
    finally:
        if client is not None:
            client.close()


@checked()
def format_summary(rows: list[dict[str, Any]], out: str, failed_in_file: int = 0, total: int = 0) -> str:
    """How many runs were written and failed, with the first failures, and how many failed runs
    the file holds (from this and earlier invocations)."""
    failed = [r for r in rows if r["status"] != "ok"]
    earlier = max(total - len(rows), 0)
    lines = [f"{len(rows)} new runs written to {out} ({len(failed)} failed); it holds {total} runs, {earlier} of them from earlier invocations"]
    lines += [f"  run {r['id']} failed: {r['error']}" for r in failed[:5]]
    if failed_in_file:
        lines.append(f"  {out} holds {failed_in_file} failed runs of {total}: rerun with --retry-failed to run them again")
    return "\n".join(lines)
