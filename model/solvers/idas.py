"""IDAS (SUNDIALS' variable-order BDF) with switch location, and CVODES (Adams or BDF) in its place.

Each chunk of output steps is one call of a CasADi IDAS integrator whose parameters carry
everything that may vary from run to run (physical parameters, road parameters, speed, actuator
force, contact state), so the integrators are built once per problem and settings and reused.
Switches are found in one of three ways (:attr:`IDAS.events`):

``"chunked"``
    After each chunk the guard is checked on the output grid; at its first sign change the switch
    time is located by regula falsi on the length of a one-step integrator.
``"casadi"``
    CasADi's own event detection on every chunk: ``zero`` is the guard and the ``transition``
    Function logs the first crossing time in an extra state, which the root finder polishes. A
    failure of CasADi's events is an error.
``"auto"`` (default)
    CasADi's event detection wherever a switch is possible (the guard comes within ``screen`` of
    the static load in the chunk), the chunked root finding wherever CasADi's events fail (an IDAS
    error, or a switch CasADi missed). Measured on Table 1's 18 runs: CasADi's events double the
    cost of a chunk and fail on 4 of them (IDAS "tout too far back", and switches ignored because
    the guard is already negative at the start of a call, i.e. at a kink).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.fields import choice, integer, quantity
from wheelhop.model.native import interruptible, native_stderr_silenced
from wheelhop.model.solvers.base import Capability, LoopSettings, Run, Stepper
from wheelhop.model.solvers.buffered import Blocks, Buffered, signal_blocks
from wheelhop.model.solvers.hybrid import HybridSolver
from wheelhop.model.solvers.problem import HybridProblem

EVENT_MODES = ("auto", "casadi", "chunked")


@dataclass(frozen=True)
class SundialsSettings(LoopSettings):
    """The settings of SUNDIALS' integrators (IDAS, CVODES), shared by what chooses among them
    (:class:`~wheelhop.model.solvers.choose.Auto`).

    Parameters
    ----------
    rtol, atol : float
        Relative and absolute tolerances (states in m and m/s).
    events : {"auto", "casadi", "chunked"}
        How switches are detected.
    max_num_steps : int
        IDAS step budget per call.
    screen : float
        With ``events="auto"``, a chunk whose guard comes below this fraction of the static tyre
        load is handed to CasADi's event detection; elsewhere no switch is possible and the
        output-grid check suffices.
    """

    rtol: float = quantity(1e-8, "-", "relative tolerance", upper=1e-2)
    atol: float = quantity(1e-10, "m", "absolute tolerance")
    events: str = choice("auto", "how switches are detected", EVENT_MODES)
    max_num_steps: int = integer(100_000, "IDAS step budget per call", minimum=1)
    screen: float = quantity(0.25, "-", "guard level, as a fraction of the static load, that calls CasADi's events")

    @property
    def event_detection(self) -> str:
        return self.events


@dataclass(frozen=True)
class IDAS(HybridSolver, SundialsSettings):
    """IDAS with switch location (see the module docstring; settings: :class:`SundialsSettings`)."""

    name: ClassVar[str] = "idas"
    capabilities: ClassVar[frozenset[Capability]] = frozenset(
        {Capability.EVENTS, Capability.STATIC_CORRECTION, Capability.ACTUATOR, Capability.CROSSINGS}
    )
    #: CasADi's integrator plugin.
    plugin: ClassVar[str] = "idas"

    @property
    def plugin_options(self) -> dict[str, Any]:
        """Options of the plugin beyond the shared ones."""
        return {}

    @checked()
    def stepper(self, run: Run) -> Stepper:
        dt = run.dt
        key = ("idas", *run.problem.key, dt, self)
        return run.cache.get(key, lambda: IDASStepper(run.problem, dt, self))


@dataclass(frozen=True)
class CVODES(IDAS):
    """SUNDIALS' CVODES in place of IDAS, same switch location; Adams (non-stiff, orders up to 12)
    or BDF, with Newton or functional iteration (see ``IDAS`` for the shared settings)."""

    name: ClassVar[str] = "cvodes"
    plugin: ClassVar[str] = "cvodes"

    multistep: str = choice("adams", "linear multistep method", ("adams", "bdf"))
    iteration: str = choice("newton", "nonlinear iteration", ("newton", "functional"))

    @property
    def plugin_options(self) -> dict[str, Any]:
        return {"linear_multistep_method": self.multistep, "nonlinear_solver_iteration": self.iteration}


class IDASStepper(Stepper):
    """IDAS integrators for one driven problem, output step and settings."""

    has_event_detection = True

    def __init__(self, problem: HybridProblem, dt: float, solver: IDAS) -> None:
        super().__init__(problem, dt)
        self.solver = solver
        nx = self.nx
        P, xdot, guard, quad = self.interval
        x, t, t0 = problem.x, problem.t, self.t0
        guard_fn = ca.Function("guard", [t, x, P], [guard])
        self._guard = Blocks(Buffered(guard_fn.map("guard_block", "serial", solver.chunk, [2], [])), Buffered(guard_fn), solver.chunk, shared=(2,))

        sub = lambda e, at: ca.substitute(e, t, at)  # noqa: E731
        # Grid integrator: time tau in [0, n dt], absolute time t0 + tau.
        tau = ca.SX.sym("tau")
        self._grid_dae = {"x": x, "p": P, "t": tau, "ode": sub(xdot, t0 + tau), "quad": sub(quad, t0 + tau)}
        # The same with CasADi's zero-crossing detection; the transition only logs the first
        # crossing time in an extra state (the rest of the call is discarded after a switch).
        first = ca.SX.sym("first")
        self._event_dae = {
            "x": ca.vertcat(x, first),
            "p": P,
            "t": tau,
            "ode": ca.vertcat(sub(xdot, t0 + tau), 0.0),
            "quad": sub(quad, t0 + tau),
            "zero": sub(guard, t0 + tau),
        }
        ev_t = ca.SX.sym("ev_t")
        ev_x = ca.SX.sym("ev_x", nx + 1)
        ev_p = ca.SX.sym("ev_p", P.numel())
        logged = ca.if_else(ev_x[nx] < 0.0, ev_p[P.numel() - 2] + ev_t, ev_x[nx])
        self._transition = ca.Function(
            "transition",
            [ca.SX.sym("index"), ev_t, ev_x, ca.SX.sym("z", 0), ev_p, ca.SX.sym("u", 0)],
            [ca.vertcat(ev_x[:nx], logged), ca.SX(0, 1)],
            ca.event_in(),
            ca.event_out(),
        )
        # Step integrator of variable length h: time sigma in [0, 1], absolute time t0 + h sigma.
        sigma = ca.SX.sym("sigma")
        h = ca.SX.sym("h")
        at = t0 + h * sigma
        step_dae = {"x": x, "p": ca.vertcat(P, h), "t": sigma, "ode": h * sub(xdot, at), "quad": h * sub(quad, at)}
        self._step = Buffered(interruptible(ca.integrator, "step", self.solver.plugin, step_dae, 0.0, 1.0, self._options(None)))
        self._grid: dict[int, Buffered] = {}
        self._events: dict[int, Buffered] = {}
        self._signals = signal_blocks(problem.signal_function)

    def _options(self, max_step: float | None) -> dict[str, Any]:
        opts: dict[str, Any] = {
            "reltol": self.solver.rtol,
            "abstol": self.solver.atol,
            "max_num_steps": self.solver.max_num_steps,
            "disable_internal_warnings": True,
            # LAPACK's dense LU: 1.7x faster than the default QR at N = 50, the same at N = 5.
            "linear_solver": "lapacklu",
        }
        if max_step is not None:
            opts["max_step_size"] = max_step
        opts.update(self.solver.plugin_options)
        return opts

    def grid(self, n: int) -> Buffered:
        """Integrator over n output steps, without event detection (one per n, kept)."""
        if n not in self._grid:
            times = self.dt * np.arange(1, n + 1)
            self._grid[n] = Buffered(interruptible(ca.integrator, f"grid{n}", self.solver.plugin, self._grid_dae, 0.0, times, self._options(self.dt)))
        return self._grid[n]

    def events(self, n: int) -> Buffered:
        """Integrator over n output steps with CasADi's event detection (one per n, kept)."""
        if n not in self._events:
            times = self.dt * np.arange(1, n + 1)
            opts = self._options(self.dt)
            opts.update(transition=self._transition, max_events=1000, event_tol=self.solver.event_tol)
            with native_stderr_silenced():  # "Event support is experimental"
                self._events[n] = Buffered(interruptible(ca.integrator, f"events{n}", self.solver.plugin, self._event_dae, 0.0, times, opts))
        return self._events[n]
