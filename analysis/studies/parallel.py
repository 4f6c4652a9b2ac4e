"""Running many simulations: typed tasks, a local process pool or a Dask cluster, rows as they finish.

A study describes what all its runs share in a :class:`RunSetup` (the configuration, the road,
the contact law, the solver) and each run by a task holding the values it changes. Tasks are
frozen dataclasses, so they pickle to worker processes and Dask workers as they are. A failing
run never stops a study: :func:`run_task` catches the package's errors (and records a bug in one
run as an internal error) in the run's row.

Worker processes die with their parent: each asks the kernel to kill it when its parent dies
(Linux ``PR_SET_PDEATHSIG``) and, everywhere, watches its parent's process id.
"""

from __future__ import annotations

import itertools
import multiprocessing
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from typing import Any

from wheelhop.analysis.studies.config import Config
from wheelhop.analysis.studies.roads import RoadSpec
from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError, WheelhopError
from wheelhop.model.physics.contact import contact_law
from wheelhop.model.physics.parameters import from_kmh
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.base import Solver
from wheelhop.model.solvers.choose import Auto
from wheelhop.model.solvers.result import SimulationResult
from wheelhop.model.solvers.simulate import simulate

#: Names a study can vary besides the configuration's fields: the speed in km/h.
ALIASES = {"speed": "V"}

#: The figures each run's row carries.
RESULT_COLUMNS = ("acc_rms", "Q_rms", "t_lc", "lift_offs", "first_lift_off", "status", "error", "seconds")


@checked()
def apply_values(config: Config, values: dict[str, float]) -> Config:
    """``config`` with the named values set; ``speed`` is the speed in km/h."""
    if "speed" in values and "V" in values:
        raise ParameterError("vary", "speed and V", "name the same field (V in m/s, speed in km/h): vary one of them")
    changes = {("V" if k == "speed" else k): (from_kmh(v) if k == "speed" else v) for k, v in values.items()}
    return config.with_values(**changes)


@dataclass(frozen=True)
class RunSetup:
    """What every run of a study shares.

    Parameters
    ----------
    config : Config
        Parameters, structure, scenario and the rest; each run changes some of its fields.
    road : RoadSpec
        The road, built for each run's scenario.
    contact : str
        Contact law.
    solver : Solver
        The solver of every run.
    """

    config: Config = field(default_factory=Config)
    road: RoadSpec = field(default_factory=RoadSpec)
    contact: str = "unilateral"
    solver: Solver = field(default_factory=Auto)

    def __post_init__(self) -> None:
        for name, value, cls in (("config", self.config, Config), ("road", self.road, RoadSpec), ("solver", self.solver, Solver)):
            if not isinstance(value, cls):
                raise ParameterError(name, type(value).__name__, f"must be a {cls.__name__}")
        contact_law(self.contact)

    @checked()
    def scenario(self, config: Config) -> Scenario:
        """The scenario of a run with configuration ``config``."""
        return self.road.scenario(config.scenario, config.iso8608)

    def validate(self) -> None:
        """Build the base run's road and check that it covers the run, before any run starts."""
        self.scenario(self.config).check_road()

    @checked()
    def simulate(self, values: dict[str, float]) -> SimulationResult:
        """The run with ``values`` set."""
        config = apply_values(self.config, values)
        return simulate(config.params, self.scenario(config), structure=config.structure, contact=self.contact, solver=self.solver)

    def describe(self) -> dict[str, Any]:
        """A JSON-ready description (for a sweep's resume check)."""
        return {"config": self.config.to_toml(), "road": self.road.describe(), "contact": self.contact, "solver": self.solver.describe()}

    def columns(self) -> tuple[str, ...]:
        """The figures each run's row carries."""
        return RESULT_COLUMNS

    @checked()
    def task(self, id: str, values: tuple[tuple[str, float], ...] = ()) -> RunTask:
        """The task of one run (its id, the values it sets)."""
        return RunTask(id, self, values)


@dataclass(frozen=True)
class RunTask:
    """One run: its id and the values it sets (``speed`` in km/h)."""

    id: str
    setup: RunSetup
    values: tuple[tuple[str, float], ...] = ()

    def run(self) -> dict[str, Any]:
        values = dict(self.values)
        row: dict[str, Any] = {"id": self.id, **values}
        result = self.setup.simulate(values)
        row.update(
            acc_rms=result.acc_rms,
            Q_rms=result.Q_rms,
            t_lc=result.t_lc,
            lift_offs=result.lift_offs,
            first_lift_off=result.first_lift_off,
        )
        return row


@checked()
def run_task(task: Any) -> dict[str, Any]:
    """Run one task and return its row, with ``status`` ``ok`` or ``failed`` and the seconds."""
    started = time.perf_counter()
    try:
        row = task.run()
        row.update(status="ok", error="")
    except WheelhopError as exc:
        row = {"id": task.id, **dict(getattr(task, "values", ())), "status": "failed", "error": str(exc)}
    except Exception as exc:  # noqa: BLE001 - a bug in one run is recorded, not fatal to the study
        last = traceback.format_exception_only(type(exc), exc)[-1].strip()
        row = {"id": task.id, **dict(getattr(task, "values", ())), "status": "failed", "error": f"internal error: {last}"}
    row["seconds"] = time.perf_counter() - started
    return row


#: Runs per Dask task.
DASK_BATCH = 4


@checked()
def run_batch(tasks: list[Any]) -> list[dict[str, Any]]:
    """:func:`run_task` over a few tasks (one Dask task)."""
    return [run_task(task) for task in tasks]


def _die_with_parent(parent: int) -> None:
    """Worker initialiser: end this process when its parent does; import the heavy modules."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass

    def watch() -> None:
        while True:
            if os.getppid() != parent:
                os._exit(1)
            time.sleep(0.5)

    if os.getppid() != parent:  # the parent died before the kernel was told
        os._exit(1)
    threading.Thread(target=watch, daemon=True).start()
    import wheelhop.model.solvers.simulate  # noqa: F401


@checked()
def check_workers(workers: Any) -> int:
    """``workers`` if it is an integer >= 1."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError("workers", workers, "must be an integer >= 1")
    return workers


@checked()
def connect(scheduler: str) -> Any:
    """A Dask client of the scheduler at ``scheduler`` (``tcp://host:port``), or a ParameterError."""
    try:
        from dask.distributed import Client
    except ImportError:
        raise ParameterError("scheduler", scheduler, "needs dask.distributed: pip install 'wheelhop[dask]'") from None
    try:
        return Client(scheduler, timeout=10)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise ParameterError("scheduler", scheduler, f"cannot be reached: {exc}") from None


@checked()
def run_many(tasks: Iterable[Any], workers: int = 2, client: Any = None) -> Iterator[dict[str, Any]]:
    """Yield the row of each task as soon as it finishes (in completion order).

    Tasks are taken from the iterable as workers free up (at most a few per worker in flight),
    so a design of a million runs never sits in memory.

    Parameters
    ----------
    tasks : iterable of tasks
        :class:`RunTask` or any object with ``id`` and ``run()``.
    workers : int
        Local worker processes (ignored with a client); 1 runs in this process.
    client : dask.distributed.Client, optional
        Run on that Dask cluster (see :func:`connect`).
    """
    if client is not None:
        yield from _run_dask(iter(tasks), client)
        return
    check_workers(workers)
    tasks = iter(tasks)
    if workers == 1:
        for task in tasks:
            yield run_task(task)
        return
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_die_with_parent, initargs=(os.getpid(),)) as pool:
        pending: set[Future] = set()
        try:
            for task in itertools.islice(tasks, 4 * workers):
                pending.add(pool.submit(run_task, task))
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    yield future.result()
                    nxt = next(tasks, None)
                    if nxt is not None:
                        pending.add(pool.submit(run_task, nxt))
        except BaseException:  # an interrupt, or the caller stopping early: the running runs are not waited for
            _end_workers(pool)
            raise


def _end_workers(pool: ProcessPoolExecutor) -> None:
    """Kill the pool's workers now, rather than let its shutdown wait for their running runs."""
    if hasattr(pool, "terminate_workers"):  # Python >= 3.14
        pool.terminate_workers()
        return
    for process in list((getattr(pool, "_processes", None) or {}).values()):  # older: the pool's own table
        process.kill()


def _run_dask(tasks: Iterator[Any], client: Any) -> Iterator[dict[str, Any]]:
    from dask.distributed import as_completed as dask_completed

    # A few runs per Dask task: its per-task overhead (scheduling, transfer) is comparable to a
    # compiled run. Rows still arrive within a fraction of a second of their run.
    batches = iter(lambda: list(itertools.islice(tasks, DASK_BATCH)), [])
    queue = dask_completed(client.map(run_batch, list(itertools.islice(batches, 8)), pure=False))
    for future in queue:
        yield from future.result()
        nxt = next(batches, None)
        if nxt is not None:
            queue.add(client.submit(run_batch, nxt, pure=False))
