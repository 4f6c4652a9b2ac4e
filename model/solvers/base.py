"""The solver protocol: what every solver of the hybrid problem declares, takes and offers.

A solver is a frozen dataclass of settings (so it is hashable, comparable by value and
picklable) registered by name in :data:`SOLVERS` (the names the CLI uses). It declares what it can
do as :attr:`Solver.capabilities` (a set of :class:`Capability`); a run states what it needs
(:meth:`Run.needs`: the static correction, an actuator, a crossing), and :func:`check_supported`
refuses a run whose needs a solver lacks, naming the solvers that have them. :meth:`Solver.solve`
takes one :class:`Run`, the problem bound to its parameters, scenario, cache, actuator and
progress callback.

The event-locating solvers share one driver loop (:mod:`wheelhop.model.solvers.loop`) and differ
only in their :class:`Stepper`, the object that advances the state over output steps and single
steps of any length. To add a solver: subclass
:class:`~wheelhop.model.solvers.hybrid.HybridSolver` and return a :class:`Stepper` from its
``stepper(run)`` (as :class:`~wheelhop.model.solvers.idas.IDAS` and
:class:`~wheelhop.model.solvers.rk4.CompiledRK4` do), or subclass :class:`Solver` and give
:meth:`Solver.integrate` for a procedure of its own (as :class:`~wheelhop.model.solvers.paper.PaperRK4`
does); register it with ``@SOLVERS.register("name")`` and pass an instance to ``simulate``.
"""

from __future__ import annotations

import dataclasses
import enum
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol

import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import Checked, integer, quantity
from wheelhop.model.physics.contact import ContactState
from wheelhop.model.registry import Registry
from wheelhop.model.solvers.threads import blas_threads_for_small_matrices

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


class Capability(enum.Enum):
    """What a solver can do (its :attr:`Solver.capabilities`), and what a run may need."""

    #: Switches are located to ``event_tol`` (not merely detected at the next step).
    EVENTS = "locates switches"
    #: The static correction's residual state (``truncation = 'static'``).
    STATIC_CORRECTION = "the static correction"
    #: It integrates around the problem's linear part (``linear_part`` of the problem).
    LINEAR_PART = "needs a linear part"
    #: A bridge crossing (:func:`~wheelhop.model.solvers.crossing.simulate_crossing`).
    CROSSINGS = "crossings"
    #: An actuator force may be given.
    ACTUATOR = "an actuator"
    #: The integration runs as generated, compiled C.
    COMPILED = "compiled"


@dataclass(frozen=True)
class Need:
    """A capability a run needs, with the field and value that make it needed (for the message
    of a refusal) and another way out than another solver (``otherwise``, may be empty).
    ``value`` None stands for the solver's own name."""

    capability: Capability
    field: str
    value: Any = None
    otherwise: str = ""


@dataclass(frozen=True)
class SchemeFacts:
    """What the selection policy (:func:`~wheelhop.model.solvers.choose.select`) reads of a problem
    at a parameter set.

    Attributes
    ----------
    decay : float
        Fastest real part of its linear part's eigenvalues, -min Re(lambda) [1/s].
    frequency : float
        Fastest frequency, max |Im(lambda)| [rad/s]; ``inf`` where the modes count as fast by
        construction (a crossing's, integrated exactly by the exponential integrator).
    described : str
        How the facts read in ``stats["scheme"]``.
    split : str or None
        Why the exponential integrator's split (linear part exact, the rest a remainder) does not
        serve this problem, or None where it does.
    """

    decay: float
    frequency: float
    described: str
    split: str | None = None


@dataclass(frozen=True)
class Run:
    """One run: a problem bound to its parameters and scenario, where built objects are kept, the
    actuator and the progress callback.

    Attributes
    ----------
    problem : HybridProblem
        The quarter car's :class:`~wheelhop.model.solvers.problem.DrivenProblem`, or a crossing's
        :class:`~wheelhop.model.solvers.crossing.CrossingProblem`.
    params
        Its parameters: :class:`~wheelhop.model.physics.parameters.Parameters`, or a crossing's
        ``(span, g)``.
    scenario
        What is driven: a :class:`~wheelhop.model.scenario.Scenario`, or a crossing's
        :class:`~wheelhop.model.traffic.Traffic`.
    cache : Cache
        Where the run's steppers are kept (resolved by the entry point, never None).
    actuator : Actuator, optional
    progress : callable, optional
        ``progress(t)`` with the simulated time reached [s].
    """

    problem: Any
    params: Any
    scenario: Any
    cache: Cache
    actuator: Actuator | None = None
    progress: Progress | None = None

    @property
    def dt(self) -> float:
        """The output step [s]."""
        return float(self.problem.window(self.params, self.scenario)[0])

    def needs(self) -> tuple[Need, ...]:
        """What the run asks of a solver: its problem's needs, and the actuator's."""
        needs = tuple(self.problem.needs)
        if self.actuator is not None:
            needs += (Need(Capability.ACTUATOR, "actuator", type(self.actuator).__name__),)
        return needs


@dataclass(frozen=True)
class Solver(Checked, ABC):
    """Base of the solvers: settings as fields, capabilities as a class attribute."""

    #: Name reported in results (``result.method``), the name it is registered under.
    name: ClassVar[str] = "solver"
    #: What it can do.
    capabilities: ClassVar[frozenset[Capability]] = frozenset({Capability.EVENTS, Capability.ACTUATOR})
    #: Why it lacks a capability, where that helps (added to the refusal's message).
    lacks: ClassVar[Mapping[Capability, str]] = {}

    @checked()
    def solve(self, run: Run) -> Any:
        """Integrate ``run`` from its initial state over its window (refused, with
        :class:`ParameterError`, if the run needs what this solver lacks); ``run.progress(t)`` is
        called as the run reaches each time t [s] (at least at every chunk and stop). The small
        dense matrices of the run's kernels are worked on by one BLAS thread."""
        check_supported(self, run)
        with blas_threads_for_small_matrices():
            return self.integrate(run)

    @abstractmethod
    @checked()
    def integrate(self, run: Run) -> Any:
        """The integration itself (after the checks of :meth:`solve`)."""

    def describe(self) -> dict[str, Any]:
        """The solver's name, capabilities and settings, for reports."""
        settings = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        settings = {k: v.describe() if isinstance(v, Solver) else v for k, v in settings.items()}  # a solver inside (Compiled's)
        flags = {"compiled": Capability.COMPILED in self.capabilities, "locates_switches": Capability.EVENTS in self.capabilities}
        return {"name": self.name, **flags, **settings}


#: The solvers by the name the CLI uses (``--method``); a class registered from a user's module
#: works as a built-in one does.
SOLVERS: Registry[type[Solver]] = Registry("solver", "method")


@checked()
def check_supported(solver: Solver, run: Run, leave: frozenset[Capability] = frozenset()) -> None:
    """Refuse, with a :class:`ParameterError` naming the solver and the registered solvers that
    can, a run that needs a capability ``solver`` lacks (but those in ``leave``)."""
    for need in run.needs():
        if need.capability in solver.capabilities or need.capability in leave:
            continue
        cls = type(solver)
        why = solver.lacks.get(need.capability)
        able = [c.__name__ for _, c in SOLVERS.items() if need.capability in c.capabilities]
        ways = [" or ".join(", ".join(able).rsplit(", ", 1))] if able else []
        ways += [need.otherwise] if need.otherwise else []
        instead = f": use {', or '.join(ways)}" if ways else ""
        value = solver.name if need.value is None else need.value
        raise ParameterError(need.field, value, f"is not supported by {cls.__name__}{f' ({why})' if why else ''}{instead}")


@dataclass(frozen=True)
class LoopSettings(Solver):
    """Settings of the common driver loop (:mod:`wheelhop.model.solvers.loop`).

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


@checked()
def shared_settings(solver: Solver, cls: type) -> dict[str, Any]:
    """The settings of ``solver`` that ``cls`` also has."""
    names = {f.name for f in dataclasses.fields(cls)}
    return {f.name: getattr(solver, f.name) for f in dataclasses.fields(solver) if f.name in names}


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

    def __init__(self, problem: Any, dt: float) -> None:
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
        """The output signals of :data:`~wheelhop.model.solvers.outputs.SIGNALS` at output points."""
        return self._signals(t, X, s, u, base)
