"""The solver protocol: what every solver of the hybrid problem declares and offers.

A solver is a frozen dataclass of settings (so it is hashable, comparable by value and
picklable) with a :meth:`Solver.solve` method, as scipy's ``OdeSolver`` classes are. It declares
what it supports: whether it locates switches exactly, whether it accepts an actuator, whether it
runs compiled code. The event-locating solvers share one driver loop
(:mod:`wheelhop.model.solvers.loop`) and differ only in their :class:`Stepper`, the object that
advances the state over output steps and single steps of any length.

To add a solver: subclass :class:`HybridSolver` and return a :class:`Stepper` from
:meth:`HybridSolver.stepper` (as :class:`~wheelhop.model.solvers.idas.IDAS` and
:class:`~wheelhop.model.solvers.rk4.CompiledRK4` do), or subclass :class:`Solver` directly for a
procedure of its own (as :class:`~wheelhop.model.solvers.paper.PaperRK4` does).
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from dataclasses import dataclass
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, ClassVar, Protocol

import numpy as np

from wheelhop.model.cache import Cache
from wheelhop.model.fields import Checked, integer, quantity
from wheelhop.model.physics.contact import ContactState
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.scenario import Scenario

if TYPE_CHECKING:
    from wheelhop.model.solvers.problem import DrivenProblem
    from wheelhop.model.solvers.result import SimulationResult


#: A progress callback: called with the simulated time reached [s].
Progress = Callable[[float], None]


class Actuator(Protocol):
    """A force between body and wheel, sampled and held (zero-order hold).

    ``sample_times(tmax)`` lists the instants where the force may change; ``force(t, x, state)``
    gives the force [N] to hold from ``t`` until the next sample, from the state x and the contact
    state at ``t``.
    """

    def sample_times(self, tmax: float) -> np.ndarray: ...

    def force(self, t: float, x: np.ndarray, state: ContactState) -> float: ...


@dataclass(frozen=True)
class Solver(Checked, ABC):
    """Base of the solvers: settings as fields, capabilities as class attributes."""

    #: Name reported in results (``result.method``).
    name: ClassVar[str] = "solver"
    #: Switches are located to ``event_tol`` (not merely detected at the next step).
    locates_switches: ClassVar[bool] = True
    #: An actuator force may be given.
    supports_actuator: ClassVar[bool] = True
    #: The integration runs as generated, compiled C.
    compiled: ClassVar[bool] = False

    @abstractmethod
    def solve(
        self, problem: DrivenProblem, params: Parameters, scenario: Scenario, actuator: Actuator | None = None,
        cache: Cache | None = None, progress: Progress | None = None,
    ) -> SimulationResult:  # fmt: skip
        """Integrate ``problem`` from the static state over [0, scenario.tmax]; ``progress(t)``
        is called as the run reaches each time t [s] (at least at every chunk and stop)."""

    def describe(self) -> dict[str, Any]:
        """The solver's name, capabilities and settings, for reports."""
        settings = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        settings = {k: v.describe() if isinstance(v, Solver) else v for k, v in settings.items()}  # a solver inside (Compiled's)
        return {"name": self.name, "compiled": self.compiled, "locates_switches": self.locates_switches, **settings}


class Stepper(ABC):
    """Advances the state of a driven problem; built once per problem and settings.

    Every call takes the parameter vector P = [base, u, s, t0, t1] (see
    :meth:`DrivenProblem.interval_dynamics`), where s is the contact state held during the call
    and [t0, t1] the call's interval in absolute time. A subclass builds three callables, set as
    ``_step`` (one step of any length: ``(x0=, p=[P, h]) -> {"xf", "qf"}``), ``_guard`` and
    ``_signals`` (blocks of points), and gives :meth:`grid`.

    Attributes
    ----------
    nx : int
        Size of the state.
    has_event_detection : bool
        Whether :meth:`events` is available (CasADi's own zero-crossing detection).
    """

    nx: int
    has_event_detection: bool = False
    _step: Any
    _guard: Any
    _signals: Any

    def __init__(self, problem: DrivenProblem, dt: float) -> None:
        self.problem = problem
        self.dt = dt
        self.nx = problem.x.numel()
        #: (P, xdot, guard, integrands) of :meth:`DrivenProblem.interval_dynamics`.
        self.interval = problem.interval_dynamics()
        #: The interval's start time t0 inside P.
        self.t0 = self.interval[0][self.interval[0].numel() - 2]

    @abstractmethod
    def grid(self, n: int) -> Any:
        """A callable ``(x0=, p=) -> {"xf": (nx, n), "qf": (nq, n)}`` over n output steps."""

    def events(self, n: int) -> Any:
        """As :meth:`grid`, with CasADi's event detection logging the first crossing time in an
        extra state (input x0 and output xf carry one more entry)."""
        raise NotImplementedError

    def step(self, x0: np.ndarray, P: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
        """State and integral increments after one step of length ``h`` from P's t0."""
        res = self._step(x0=x0, p=np.append(P, h))
        return np.array(res["xf"]).ravel(), np.array(res["qf"]).ravel()

    def guard(self, t: Any, X: np.ndarray, P: np.ndarray) -> Any:
        """The guard at one time and state (a float) or at a row of times and columns of states."""
        return self._guard(t, X, P)

    def signals(self, t: np.ndarray, X: np.ndarray, s: np.ndarray, u: np.ndarray, base: np.ndarray) -> list[np.ndarray]:
        """The output signals of :data:`~wheelhop.model.solvers.problem.SIGNALS` at output points."""
        return self._signals(t, X, s, u, base)


@dataclass(frozen=True)
class HybridSolver(Solver):
    """Settings shared by the solvers that locate switches with the common driver loop.

    Parameters
    ----------
    chunk : int
        Output steps per integrator call.
    event_tol : float
        Width of the final bracket around a switch time [s].
    max_events : int
        Largest number of switches in a run.
    chatter_events : int
        More than this many switches within ``chatter_window`` is Zeno behaviour (an error).
    chatter_window : float
        [s]
    """

    chunk: int = integer(100, "output steps per integrator call", minimum=1)
    event_tol: float = quantity(1e-10, "s", "width of the final bracket around a switch time")
    max_events: int = integer(10_000, "largest number of switches in a run", minimum=1)
    chatter_events: int = integer(20, "switches within chatter_window that count as Zeno behaviour", minimum=1)
    chatter_window: float = quantity(1e-3, "s", "window of the Zeno check")

    @property
    def event_detection(self) -> str:
        """``"chunked"`` (the output-grid check and root finding), or a stepper's own detection."""
        return "chunked"

    @abstractmethod
    def stepper(self, problem: DrivenProblem, params: Parameters, dt: float, cache: Cache | None) -> Stepper:
        """The stepper of this solver for a problem and output step (built once, cached)."""

    def solve(
        self, problem: DrivenProblem, params: Parameters, scenario: Scenario, actuator: Actuator | None = None,
        cache: Cache | None = None, progress: Progress | None = None,
    ) -> SimulationResult:  # fmt: skip
        from wheelhop.model.solvers.loop import HybridRun

        stepper = self.stepper(problem, params, scenario.dt, cache)
        return HybridRun(stepper, problem, self, params, scenario, actuator, progress).run()
