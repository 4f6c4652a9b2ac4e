"""Running many simulations: a local process pool or a Dask cluster, results as they finish.

A task is a plain dict (picklable); :func:`run_task` turns it into a run of the simulator and a
row of results, catching the package's own errors so that one failing run never stops a study.
"""

from __future__ import annotations

import multiprocessing
import time
import traceback
from collections.abc import Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any

from wheelhop.model.errors import ParameterError, WheelhopError


def run_task(task: dict[str, Any]) -> dict[str, Any]:
    """Simulate one run described by ``task`` and return its row.

    Task keys: ``id``, ``parameters`` (TOML text of the base parameters), ``values`` (name ->
    value overrides; ``speed`` is km/h), ``road`` (an argparse-like dict for
    :func:`~wheelhop.analysis.road_options.road_from_args`, or None for the bump), ``contact``,
    ``method``, ``events``, ``compiled``. A task with ``kind = "onset"`` is a lift-off onset
    bisection (:func:`wheelhop.analysis.liftoff_map.onset_task`).
    """
    import argparse

    from wheelhop.analysis.road_options import road_from_args
    from wheelhop.model.hybrid import SolverOptions
    from wheelhop.model.parameters import Parameters, from_kmh
    from wheelhop.model.simulate import simulate

    if task.get("kind") == "onset":
        from wheelhop.analysis.liftoff_map import onset_task

        return onset_task(task)
    started = time.perf_counter()
    row: dict[str, Any] = {"id": task["id"], **task["values"]}
    try:
        values = dict(task["values"])
        if "speed" in values:
            values["V"] = from_kmh(values.pop("speed"))
        params = Parameters.from_toml(task["parameters"]).with_values(**values)
        road_args = argparse.Namespace(**task["road"]) if task.get("road") else argparse.Namespace(
            road="bump", height=None, length=None, start=None, amplitude=None, wavelength=None,
            road_class="C", seed=0, profile=None,
        )  # fmt: skip
        road = road_from_args(road_args, params)
        options = SolverOptions(events=task.get("events", "auto"), compiled=bool(task.get("compiled", False)))
        result = simulate(params, road, contact=task.get("contact", "unilateral"), method=task.get("method", "idas"), options=options)
        row.update(
            acc_rms=result.acc_rms,
            Q_rms=result.Q_rms,
            t_lc=result.t_lc,
            lift_offs=result.lift_offs,
            first_lift_off=result.first_lift_off,
            status="ok",
            error="",
        )
    except WheelhopError as exc:
        row.update(acc_rms=None, Q_rms=None, t_lc=None, lift_offs=None, first_lift_off=None, status="failed", error=str(exc))
    except Exception as exc:  # noqa: BLE001 - a bug in one run is recorded, not fatal to the study
        last = traceback.format_exception_only(type(exc), exc)[-1].strip()
        row.update(acc_rms=None, Q_rms=None, t_lc=None, lift_offs=None, first_lift_off=None, status="failed", error=f"internal error: {last}")
    row["seconds"] = time.perf_counter() - started
    return row


#: Runs per Dask task.
DASK_BATCH = 4


def run_batch(tasks: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """:func:`run_task` over a few tasks (one Dask task)."""
    return [run_task(task) for task in tasks]


def _warm_up() -> None:
    """Import the heavy modules once per worker process."""
    import wheelhop.model.simulate  # noqa: F401


def run_many(tasks: Iterable[dict[str, Any]], workers: int = 2, scheduler: str | None = None) -> Iterator[dict[str, Any]]:
    """Yield the row of each task as soon as it finishes (in completion order).

    Parameters
    ----------
    tasks : iterable of dict
        See :func:`run_task`.
    workers : int
        Local worker processes (ignored with a scheduler); 1 runs in this process.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:port``); needs ``dask.distributed``.
    """
    tasks = list(tasks)
    if scheduler is not None:
        yield from _run_dask(tasks, scheduler)
        return
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError("--workers", workers, "must be an integer >= 1")
    if workers == 1 or len(tasks) <= 1:
        for task in tasks:
            yield run_task(task)
        return
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_warm_up) as pool:
        futures = [pool.submit(run_task, task) for task in tasks]
        try:
            for future in as_completed(futures):
                yield future.result()
        finally:
            for future in futures:
                future.cancel()


def _run_dask(tasks: list[dict[str, Any]], scheduler: str) -> Iterator[dict[str, Any]]:
    try:
        from dask.distributed import Client, as_completed as dask_completed
    except ImportError:
        raise ParameterError("--scheduler", scheduler, "needs dask.distributed: pip install 'wheelhop[dask]'") from None
    try:
        client = Client(scheduler, timeout=10)
    except (OSError, TimeoutError) as exc:
        raise ParameterError("--scheduler", scheduler, f"cannot be reached: {exc}") from None
    try:
        # A few runs per Dask task: its per-task overhead (scheduling, transfer) is comparable to a
        # compiled run. Rows still arrive within a fraction of a second of their run.
        batches = [tasks[i : i + DASK_BATCH] for i in range(0, len(tasks), DASK_BATCH)]
        futures = client.map(run_batch, batches, pure=False)
        for future in dask_completed(futures):
            yield from future.result()
    finally:
        client.close()
