"""The hybrid simulator: IDAS integration of Eq. (29) with the contact state as a mode.

The contact state s is a mode: it is held during each integrator call (an input of the call) and
flipped at switch events (see :mod:`wheelhop.model.events`). Time is advanced in chunks of output
steps; each chunk is one call of a CasADi IDAS integrator whose parameters carry everything that
may vary from run to run (physical parameters, road parameters, speed, actuator force, s), so the
integrators are built once per model structure and reused. The compiled fast path
(:mod:`wheelhop.model.fastpath`) offers the same calls.

Switches are found in one of two ways (``SolverOptions.events``):

``"casadi"``
    CasADi's own event detection on every chunk: ``zero`` is the guard and the ``transition``
    Function logs the first crossing time in an extra state. The logged time is then polished by
    the root finder below. A failure of CasADi's events is an error.
``"chunked"``
    After each chunk the guard is checked on the output grid; at its first sign change the switch
    time is located by regula falsi (Illinois) on the length of a one-step integrator, the mode
    is flipped and integration restarts there.
``"auto"`` (default)
    CasADi's event detection wherever a switch is possible (the guard comes within
    ``SolverOptions.screen`` of zero in the chunk); the chunked root finding wherever CasADi's
    events fail (an IDAS error, or a switch CasADi missed). Measured on Table 1's cases, CasADi's
    events double the cost of a chunk and fail on about a third of the runs.

Integration also stops at every discontinuity: the road profile's kinks and the actuator's sample
instants. Within a call the road is evaluated strictly inside the call's interval, so an implicit
step never sees the far side of a kink.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Protocol

import casadi as ca
import numpy as np

from wheelhop.model.buffered import Blocks, Buffered
from wheelhop.model.equations import QuarterCarModel
from wheelhop.model.errors import ChatteringError, ParameterError, SolverError
from wheelhop.model.events import SWITCH_NAMES, Event, EventKind, contact_law
from wheelhop.model.fastpath import SIGNAL_BLOCK, CompiledSteppers, rk4_substeps
from wheelhop.model.parameters import Parameters
from wheelhop.model.problem import ROAD_INSET as _ROAD_INSET
from wheelhop.model.problem import Problem, base_vector, problem_for
from wheelhop.model.quiet import native_stderr_silenced
from wheelhop.model.result import QUADRATURES, SimulationResult
from wheelhop.model.roads import ParabolicBump, RoadProfile
from wheelhop.model.statics import static_state

EVENT_MODES = ("auto", "casadi", "chunked")


@dataclass(frozen=True)
class SolverOptions:
    """Settings of the hybrid IDAS simulation.

    Attributes
    ----------
    rtol, atol : float
        IDAS relative and absolute tolerances (states in m and m/s).
    events : {"auto", "casadi", "chunked"}
        How switches are detected (see the module docstring).
    chunk : int
        Output steps per integrator call.
    event_tol : float
        Width of the final bracket around a switch time [s].
    max_events : int
        Largest number of switches in a run.
    chatter_events : int, chatter_window : float
        More than ``chatter_events`` switches within ``chatter_window`` [s] is Zeno behaviour.
    max_num_steps : int
        IDAS step budget per call.
    screen : float
        With ``events="auto"``, a chunk whose guard comes below this fraction of the static tyre
        load is handed to CasADi's event detection; elsewhere no switch is possible and the
        output-grid check suffices. CasADi's detection doubles the cost of a chunk.
    compiled : bool
        The compiled fast path: fixed-step RK4 (``substeps`` per output step, chosen from the
        model's fastest eigenvalue when None) generated as C, compiled and cached on disk
        (:mod:`wheelhop.model.compiled`), with the chunked switch detection. For stiff models
        (many beam modes) the explicit steps become many and IDAS is the better choice.
    substeps : int or None
        RK4 steps per output step on the compiled path.
    """

    rtol: float = 1e-8
    atol: float = 1e-10
    events: str = "auto"
    chunk: int = 100
    event_tol: float = 1e-10
    max_events: int = 10_000
    chatter_events: int = 20
    chatter_window: float = 1e-3
    max_num_steps: int = 100_000
    screen: float = 0.25
    compiled: bool = False
    substeps: int | None = None

    def __post_init__(self) -> None:
        for name in ("rtol", "atol", "event_tol", "chatter_window", "screen"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ParameterError(name, value, "must be a finite number > 0")
        for name in ("chunk", "max_events", "chatter_events", "max_num_steps"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ParameterError(name, value, "must be an integer >= 1")
        if self.events not in EVENT_MODES:
            raise ParameterError("events", self.events, f"must be one of {', '.join(EVENT_MODES)}")
        if self.compiled and self.events == "casadi":
            raise ParameterError("events", self.events, "the compiled path locates switches itself: use 'auto' or 'chunked'")
        if self.substeps is not None and (isinstance(self.substeps, bool) or not isinstance(self.substeps, int) or self.substeps < 1):
            raise ParameterError("substeps", self.substeps, "must be an integer >= 1")


class Actuator(Protocol):
    """A force between body and wheel, sampled and held (zero-order hold).

    ``sample_times(tmax)`` lists the instants where the force may change; ``force(t, x, s)`` gives
    the force [N] to hold from ``t`` until the next sample, from the state at ``t``.
    """

    def sample_times(self, tmax: float) -> np.ndarray: ...

    def force(self, t: float, x: np.ndarray, s: float) -> float: ...


class _Integrators:
    """IDAS integrators for one problem (model structure, road shape, contact law) and settings.

    Every call takes the parameter vector P = [base, u, s, t0, t1] (see :class:`Problem`), where
    s is the contact state held during the call and [t0, t1] the call's interval in absolute time.
    """

    def __init__(self, problem: Problem, dt: float, options: SolverOptions) -> None:
        self.problem = problem
        self.model = problem.model
        self.dt = dt
        self.options = options
        nx = problem.x.numel()
        self.nx = nx
        P, xdot, guard, quad = problem.interval_dynamics()
        x, t = problem.x, problem.t
        t0 = P[P.numel() - 2]
        guard_fn = ca.Function("guard", [t, x, P], [guard])
        self.guard = Blocks(Buffered(guard_fn.map("guard_block", "serial", options.chunk, [2], [])), Buffered(guard_fn), options.chunk, shared=(2,))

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
        self.step = Buffered(ca.integrator("step", "idas", step_dae, 0.0, 1.0, self._idas_options(None)))
        self._grid: dict[int, Buffered] = {}
        self._events: dict[int, Buffered] = {}
        signals = problem.signal_function
        self.signals = Blocks(Buffered(signals.map("signals_block", "serial", SIGNAL_BLOCK, [4], [])), None, SIGNAL_BLOCK, shared=(4,))

    supports_events = True

    def _idas_options(self, max_step: float | None) -> dict[str, Any]:
        opts: dict[str, Any] = {
            "reltol": self.options.rtol,
            "abstol": self.options.atol,
            "max_num_steps": self.options.max_num_steps,
            "disable_internal_warnings": True,
            # LAPACK's dense LU: 1.7x faster than the default QR at N = 50, the same at N = 5.
            "linear_solver": "lapacklu",
        }
        if max_step is not None:
            opts["max_step_size"] = max_step
        return opts

    def grid(self, n: int) -> Buffered:
        """Integrator over n output steps, without event detection."""
        if n not in self._grid:
            times = self.dt * np.arange(1, n + 1)
            self._grid[n] = Buffered(ca.integrator(f"grid{n}", "idas", self._grid_dae, 0.0, times, self._idas_options(self.dt)))
        return self._grid[n]

    def events(self, n: int) -> Buffered:
        """Integrator over n output steps with CasADi's event detection."""
        if n not in self._events:
            times = self.dt * np.arange(1, n + 1)
            opts = self._idas_options(self.dt)
            opts.update(transition=self._transition, max_events=1000, event_tol=self.options.event_tol)
            with native_stderr_silenced():
                self._events[n] = Buffered(ca.integrator(f"events{n}", "idas", self._event_dae, 0.0, times, opts))
        return self._events[n]


_CACHE: dict[tuple[Any, ...], _Integrators | CompiledSteppers] = {}
_CACHE_SIZE = 16


def integrators_for(params: Parameters, road: RoadProfile, contact: str, options: SolverOptions) -> _Integrators | CompiledSteppers:
    """The integrator set for a run, built once per problem and settings.

    Parameter values (physical, road, speed) are inputs of the integrators, so runs that differ
    only in them share one set.
    """
    problem = problem_for(params, road, contact)
    substeps = (options.substeps or rk4_substeps(params, params.run.dt)) if options.compiled else 0
    key = (id(problem), params.run.dt, options, substeps)
    if key not in _CACHE:
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        if options.compiled:
            _CACHE[key] = CompiledSteppers(problem, params.run.dt, substeps, options.chunk)
        else:
            _CACHE[key] = _Integrators(problem, params.run.dt, options)
    return _CACHE[key]


class _Run:
    """State and output buffers of one simulation."""

    def __init__(
        self,
        params: Parameters,
        road: RoadProfile,
        contact: str,
        options: SolverOptions,
        actuator: Actuator | None,
    ) -> None:
        self.params = params
        self.road = road
        self.law = contact_law(contact)
        self.options = options
        self.actuator = actuator
        self.ig = integrators_for(params, road, contact, options)
        self.model: QuarterCarModel = self.ig.model
        self.dt = params.run.dt
        self.tmax = params.run.tmax
        V = params.run.V
        road.check_covers(V * self.tmax)
        self.base = base_vector(params, road, self.model)
        # Guard level [N] below which a chunk is handed to CasADi's event detection ("auto").
        self.screen = options.screen * (params.vehicle.m1 + params.vehicle.m2) * params.g
        self.stats: dict[str, Any] = {"integrator_calls": 0, "fallback_chunks": 0, "event_method": options.events}
        self.switch_times: list[float] = []
        self.events: list[Event] = []
        self.t = 0.0
        self.x = static_state(params, self.model).x0
        self.s = 1.0
        self.u = 0.0
        self.qacc = np.zeros(len(QUADRATURES))
        # Output points: time, road-evaluation time, state, mode, actuator force, integrals.
        # Output points, in blocks: times, road-evaluation times, states (n, nx), modes, actuator
        # forces and integrals (n, nq).
        self.blocks: list[tuple[np.ndarray, np.ndarray, np.ndarray, float, float, np.ndarray]] = []

    # -- bookkeeping -----------------------------------------------------------------------------

    def mode_name(self) -> str:
        return "contact" if self.s > 0.5 else "flight"

    def P(self, t0: float, t1: float) -> np.ndarray:
        return np.concatenate([self.base, [self.u, self.s, t0, t1]])

    def record(self, t: float, x: np.ndarray, q: np.ndarray, t_eval: float | None = None) -> None:
        """One output point."""
        self.record_block(np.array([t]), np.asarray(x)[:, None], np.asarray(q)[:, None], np.array([t if t_eval is None else t_eval]))

    def record_block(self, t: np.ndarray, X: np.ndarray, Q: np.ndarray, t_eval: np.ndarray | None = None) -> None:
        """Output points at times t with states X (nx, n) and integrals Q (nq, n)."""
        self.blocks.append((t, t if t_eval is None else t_eval, X.T, self.s, self.u, Q.T))

    def snap_last(self, t: float, t_eval: float) -> None:
        """Set the time of the last output point (the rounding of k dt at a stop) and its road time."""
        times, evals, *rest = self.blocks[-1]
        times, evals = times.copy(), evals.copy()
        times[-1], evals[-1] = t, t_eval
        self.blocks[-1] = (times, evals, *rest)

    def call(self, fn: Any, quiet: bool = False, **kwargs: Any) -> dict[str, np.ndarray]:
        self.stats["integrator_calls"] += 1
        try:
            if quiet:
                with native_stderr_silenced():
                    return fn(**kwargs)
            return fn(**kwargs)
        except RuntimeError as exc:
            message = str(exc).strip().splitlines()[-1]
            raise SolverError(f"IDAS failed: {message}", self.t, self.mode_name()) from None

    def guard(self, t: float, x: np.ndarray, P: np.ndarray) -> float:
        return float(self.ig.guard(t, x, P))

    def step(self, t0: float, x: np.ndarray, h: float, t1: float) -> tuple[np.ndarray, np.ndarray]:
        """State and quadrature increments after one step of length h from t0 (road inside [t0, t1])."""
        res = self.call(self.ig.step, x0=x, p=np.append(self.P(t0, t1), h))
        return np.array(res["xf"]).ravel(), np.array(res["qf"]).ravel()

    def switch(self, t: float, x: np.ndarray, q: np.ndarray) -> None:
        """Flip the mode at t; x and q are the state and integrals there."""
        name = SWITCH_NAMES[1 if self.s > 0.5 else 0]
        self.t, self.x, self.qacc = t, x, q
        self.record(t, x, q)
        self.s = 1.0 - self.s
        self.record(t, x, q)
        self.events.append(Event(t, EventKind.SWITCH, name))
        self.switch_times.append(t)
        if len(self.switch_times) > self.options.max_events:
            raise ChatteringError(f"more than max_events = {self.options.max_events} switches", t, self.mode_name())
        recent = sum(1 for e in self.switch_times if e > t - self.options.chatter_window)
        if recent > self.options.chatter_events:
            raise ChatteringError(
                f"{recent} switches within {self.options.chatter_window} s: the contact chatters (Zeno behaviour)",
                t,
                self.mode_name(),
            )

    # -- root finding ------------------------------------------------------------------------------

    def locate(self, t0: float, x0: np.ndarray, q0: np.ndarray, H: float, t1: float) -> tuple[float, np.ndarray, np.ndarray]:
        """First switch in (t0, t0 + H], where the guard is known to be <= 0 at the end.

        Regula falsi with the Illinois modification on the step length; returns the right end of
        the final bracket (guard <= 0 there), its state and integrals. A guard that is not
        positive at t0 (a switch right after a switch or a kink) counts as zero there.
        """
        P = self.P(t0, t1)
        a, ga = 0.0, max(self.guard(t0, x0, P), 0.0)
        xb, dqb = self.step(t0, x0, H, t1)
        b, gb = H, self.guard(t0 + H, xb, P)
        side = 0
        while b - a > self.options.event_tol:
            c = (a * gb - b * ga) / (gb - ga) if gb != ga else 0.5 * (a + b)
            if not a < c < b:
                c = 0.5 * (a + b)
            xc, dqc = self.step(t0, x0, c, t1)
            gc = self.guard(t0 + c, xc, P)
            if gc > 0.0:
                a, ga = c, gc
                if side == -1:
                    gb *= 0.5
                side = -1
            else:
                b, gb, xb, dqb = c, gc, xc, dqc
                if side == 1:
                    ga *= 0.5
                side = 1
        return t0 + b, xb, q0 + dqb

    def crossed(self, t: float, x: np.ndarray, P: np.ndarray) -> bool:
        return self.law.switching and self.guard(t, x, P) <= 0.0

    # -- advancing ---------------------------------------------------------------------------------

    def on_grid(self, t: float) -> bool:
        return abs(t - round(t / self.dt) * self.dt) <= 1e-9 * self.dt

    def advance(self, stop: float) -> None:
        """Integrate from self.t to ``stop`` (a discontinuity or the end)."""
        while stop - self.t > 1e-12:
            if self.on_grid(self.t):
                n = min(self.options.chunk, int(math.floor((stop - self.t) / self.dt + 1e-9)))
                if n >= 1:
                    self.advance_grid(n)
                    continue
            k_next = math.floor(self.t / self.dt + 1e-9) + 1
            self.advance_step(min(k_next * self.dt, stop))

    def advance_step(self, target: float) -> None:
        """One variable step to ``target`` (off the output grid, or up to a stop)."""
        t0, x0, q0 = self.t, self.x, self.qacc
        xe, dq = self.step(t0, x0, target - t0, target)
        if self.crossed(target, xe, self.P(t0, target)):
            self.switch(*self.locate(t0, x0, q0, target - t0, target))
            return
        self.t, self.x, self.qacc = target, xe, q0 + dq
        self.record(target, xe, self.qacc)

    def advance_grid(self, n: int) -> None:
        """n output steps from an output point, ending early at the first switch."""
        t0, x0, q0 = self.t, self.x, self.qacc
        t1 = t0 + n * self.dt
        P = self.P(t0, t1)
        nx = self.ig.nx
        events = self.options.events if self.ig.supports_events else "chunked"
        logged = -1.0  # CasADi's first crossing time, if it ran and saw one
        res = None
        if events == "casadi" and self.law.switching:
            res = self.call(self.ig.events(n), quiet=True, x0=np.append(x0, -1.0), p=P)
            logged = float(res["xf"][nx, -1])
        else:
            res = self.call(self.ig.grid(n), x0=x0, p=P)
        X = np.array(res["xf"])[:nx]
        Qc = q0[:, None] + np.array(res["qf"])
        times = self.dt * (round(t0 / self.dt) + np.arange(1, n + 1))
        j = n  # index of the first output point where the guard is not positive
        if self.law.switching:
            g = np.array(self.ig.guard(times[None, :], X, P)).ravel()
            below = np.nonzero(g <= 0.0)[0]
            j = int(below[0]) if below.size else n
            if events == "auto" and min(g.min(), self.guard(t0, x0, P)) < self.screen:
                # A switch is possible in this chunk: let CasADi's events look at every step.
                try:
                    res_events = self.call(self.ig.events(n), quiet=True, x0=np.append(x0, -1.0), p=P)
                    logged = float(res_events["xf"][nx, -1])
                except SolverError:
                    self.stats["fallback_chunks"] += 1
            if logged >= 0.0:
                k = int(np.searchsorted(times, logged))  # output points before CasADi's switch
                if k > j:
                    if events == "casadi":
                        raise SolverError("CasADi's event detection missed a switch", times[j], self.mode_name())
                    self.stats["fallback_chunks"] += 1
                j = min(j, k)
            elif j < n and events != "chunked":
                if events == "casadi":
                    raise SolverError("CasADi's event detection missed a switch", times[j], self.mode_name())
                self.stats["fallback_chunks"] += 1
        if j:
            self.record_block(times[:j], X[:, :j], Qc[:, :j])
        if j == n:
            self.t, self.x, self.qacc = times[-1], X[:, -1], Qc[:, -1]
            return
        if j > 0:
            t0, x0, q0 = times[j - 1], X[:, j - 1], Qc[:, j - 1]
        H = times[j] - t0 if j < n else t1 - t0
        if 0.0 <= logged < t0 + H:
            # Bracket tightly after CasADi's time if the guard has crossed there: it may have
            # crossed back before the next output point.
            H_logged = min(logged - t0 + 1e3 * self.options.event_tol, H)
            x_logged, _ = self.step(t0, x0, H_logged, t1)
            if self.crossed(t0 + H_logged, x_logged, P):
                H = H_logged
            elif j >= n or not self.crossed(times[j], X[:, j], P):
                self.stats["fallback_chunks"] += 1  # an excursion too brief to bracket: ignored
                self.t, self.x, self.qacc = t0, x0, q0
                self.advance_step(t0 + H_logged)
                return
        self.switch(*self.locate(t0, x0, q0, H, t1))

    # -- the run -----------------------------------------------------------------------------------

    def stops(self) -> list[tuple[float, str]]:
        V = self.params.run.V
        stops = {round(k / V, 15): "road kink" for k in self.road.kinks if 0.0 < k / V < self.tmax}
        if self.actuator is not None:
            for ts in self.actuator.sample_times(self.tmax):
                if 0.0 < ts < self.tmax:
                    stops.setdefault(float(ts), "actuator sample")
        return sorted(stops.items())

    def run(self) -> SimulationResult:
        started = time.perf_counter()
        if self.actuator is not None:
            self.u = float(self.actuator.force(0.0, self.x, self.s))
        self.record(0.0, self.x, self.qacc)
        for stop, name in [*self.stops(), (self.tmax, "end")]:
            self.advance(stop)
            self.t = stop
            if name == "end":
                self.snap_last(stop, stop)  # the rounding of k * dt
                break
            # The point just recorded is the left limit; add the right one.
            self.snap_last(stop, stop - _ROAD_INSET)
            if name == "road kink":
                self.events.append(Event(stop, EventKind.DISCONTINUITY, name))
            if self.actuator is not None:
                self.u = float(self.actuator.force(stop, self.x, self.s))
            self.record(stop, self.x, self.qacc, t_eval=stop + _ROAD_INSET)
        self.stats["wall_time"] = time.perf_counter() - started
        return self.assemble()

    def assemble(self) -> SimulationResult:
        t = np.concatenate([b[0] for b in self.blocks])
        sizes = [b[0].size for b in self.blocks]
        return self.ig.problem.result(
            t,
            np.concatenate([b[2] for b in self.blocks]),
            np.repeat([b[3] for b in self.blocks], sizes),
            np.repeat([b[4] for b in self.blocks], sizes),
            np.concatenate([b[5] for b in self.blocks]),
            self.base,
            t_road=np.concatenate([b[1] for b in self.blocks]),
            signals=self.ig.signals,
            events=self.events,
            params=self.params,
            contact=self.law.name,
            method="idas",
            stats=self.stats,
            road=self.road.describe(),
        )


def simulate_hybrid(
    params: Parameters,
    road: RoadProfile | None = None,
    contact: str = "unilateral",
    options: SolverOptions | None = None,
    actuator: Actuator | None = None,
) -> SimulationResult:
    """Simulate a run with IDAS and event detection.

    Parameters
    ----------
    params : Parameters
        Parameters; ``params.run`` gives the speed V, the horizon tmax and the output step dt.
    road : RoadProfile, optional
        Road profile; default the paper's parabolic bump of ``params.bump``.
    contact : {"unilateral", "paper", "bonded"}
        Contact law (see :mod:`wheelhop.model.events`).
    options : SolverOptions, optional
        Solver settings.
    actuator : Actuator, optional
        Active suspension force; default none.

    Returns
    -------
    SimulationResult

    Raises
    ------
    SolverError
        If IDAS fails; the message carries the time and the contact mode.
    ChatteringError
        If the contact switches endlessly (Zeno behaviour).
    """
    road = road or ParabolicBump.from_parameters(params)
    return _Run(params, road, contact, options or SolverOptions(), actuator).run()
