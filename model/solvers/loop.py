"""The driver loop of the event-locating solvers: chunks of output steps, switches, stops.

The contact state is held during each stepper call (an input of the call) and flipped at switch
events. Time advances in chunks of output steps; after each chunk the guard is checked on the
output grid and, at its first sign change, the switch time is located by regula falsi (Illinois)
on the length of a one-step call, the state is flipped and integration restarts there. Where the
stepper has CasADi's own event detection, it can be asked to look at every internal step
(``event_detection`` of the solver, see :class:`~wheelhop.model.solvers.idas.IDAS`); the time it
logs is polished by the same root finder.

Integration also stops at every discontinuity: the road profile's kinks and the actuator's sample
instants. Within a call the road is evaluated strictly inside the call's interval, so an implicit
step never sees the far side of a kink.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from wheelhop.model.errors import ChatteringError, SolverError
from wheelhop.model.native import native_stderr_silenced
from wheelhop.model.physics.contact import ContactState
from wheelhop.model.solvers.base import LoopSettings, Run, Stepper
from wheelhop.model.solvers.events import Event, EventKind
from wheelhop.model.solvers.problem import ROAD_INSET, HybridProblem


class HybridRun:
    """State and output buffers of one simulation with an event-locating solver."""

    def __init__(self, stepper: Stepper, run: Run, solver: LoopSettings) -> None:
        self.stepper = stepper
        self.progress = run.progress
        problem: HybridProblem = run.problem
        self.problem = problem
        self.solver = solver
        self.params = params = run.params
        self.scenario = scenario = run.scenario
        self.actuator = run.actuator
        self.switching = problem.switching
        self.dt, self.tmax = problem.window(params, scenario)
        self.base = problem.base_vector(params, scenario)
        self.events_mode = solver.event_detection if stepper.has_event_detection else "chunked"
        # Guard level [N] below which a chunk is handed to CasADi's event detection ("auto").
        self.screen = getattr(solver, "screen", 0.0) * problem.load_scale(params, scenario)
        self.stats: dict[str, Any] = {"integrator_calls": 0, "fallback_chunks": 0, "event_method": self.events_mode}
        self.switch_times: list[float] = []
        self.events: list[Event] = []
        self.t = 0.0
        self.x = problem.initial_state(params, scenario, self.base)
        #: The contact states, one per contact (one for the quarter car, one per vehicle of a crossing).
        self.states: tuple[ContactState, ...] = problem.initial_contact
        #: The actuator's force: a number, or one per input where the problem has several (``n_inputs``).
        self.n_inputs: int | None = getattr(problem, "n_inputs", None)
        self.u: float | np.ndarray = 0.0 if self.n_inputs is None else np.zeros(self.n_inputs)
        self.qacc = np.zeros(problem.n_integrands)
        # Output points, in blocks: times, road-evaluation times, states (n, nx), contact states,
        # actuator forces and integrals (n, nq).
        self.blocks: list[tuple[np.ndarray, np.ndarray, np.ndarray, tuple[float, ...], float, np.ndarray]] = []

    # -- bookkeeping -----------------------------------------------------------------------------

    @property
    def state(self) -> ContactState:
        """The first contact state (the quarter car's only one)."""
        return self.states[0]

    @property
    def label(self) -> str:
        """The contact states as reported in errors: ``"contact"``, or ``"contact, flight"``."""
        return ", ".join(s.label for s in self.states)

    def P(self, t0: float, t1: float) -> np.ndarray:
        return np.concatenate([self.base, np.atleast_1d(self.u), [float(s) for s in self.states], [t0, t1]])

    def record(self, t: float, x: np.ndarray, q: np.ndarray, t_eval: float | None = None) -> None:
        """One output point."""
        self.record_block(np.array([t]), np.asarray(x)[:, None], np.asarray(q)[:, None], np.array([t if t_eval is None else t_eval]))

    def record_block(self, t: np.ndarray, X: np.ndarray, Q: np.ndarray, t_eval: np.ndarray | None = None) -> None:
        """Output points at times t with states X (nx, n) and integrals Q (nq, n)."""
        self.blocks.append((t, t if t_eval is None else t_eval, X.T, tuple(float(s) for s in self.states), self.u, Q.T))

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
            raise self.failure(exc) from None

    def guard(self, t: float, x: np.ndarray, P: np.ndarray) -> float:
        return float(self.stepper.guard(t, x, P))

    def step(self, t0: float, x: np.ndarray, h: float, t1: float) -> tuple[np.ndarray, np.ndarray]:
        """State and integral increments after one step of length h from t0 (road inside [t0, t1])."""
        self.stats["integrator_calls"] += 1
        try:
            return self.stepper.step(x, self.P(t0, t1), h)
        except RuntimeError as exc:
            raise self.failure(exc) from None

    def failure(self, exc: RuntimeError) -> BaseException:
        """The exception a native failure stands for: an interrupt (CasADi reports a signal that
        arrived during a native call as a failure naming KeyboardInterrupt), or a SolverError."""
        if "KeyboardInterrupt" in str(exc):
            return KeyboardInterrupt()
        message = str(exc).strip().splitlines()[-1]
        return SolverError(f"{self.solver.name} failed: {message}", self.t, self.label)

    def switch(self, t: float, x: np.ndarray, q: np.ndarray, at_stop: bool = False) -> None:
        """Flip the contact state at t; x and q are the state and integrals there. ``at_stop``: the
        switch is at a discontinuity, whose two limits the run records itself."""
        which = self.problem.switching_contact(t, x, self.P(t, self.tmax))
        name = self.states[which].ending
        self.t, self.x, self.qacc = t, x, q
        if not at_stop:
            self.record(t, x, q)
        states = list(self.states)
        states[which] = states[which].flipped
        self.x = self.problem.reset(which, self.states, states, t, x, self.base)
        self.states = tuple(states)
        self.events.append(Event(t, EventKind.SWITCH, name, vehicle=which if len(states) > 1 else None))
        self.switch_times.append(t)
        if states[which] is ContactState.CONTACT and self._fails_at_once(t, which):
            # A contact that does not hold at its own right limit (a plastic landing after which the deck
            # pulls away faster than g: the force to stay on it is negative) ends at once: lift-off.
            states[which] = ContactState.FLIGHT
            self.x = self.problem.reset(which, self.states, states, t, self.x, self.base)
            self.states = tuple(states)
            self.events.append(Event(t, EventKind.SWITCH, ContactState.CONTACT.ending, vehicle=which if len(states) > 1 else None))
            self.switch_times.append(t)
        if not at_stop:
            self.record(t, self.x, q)
        solver = self.solver
        if len(self.switch_times) > solver.max_events:
            raise ChatteringError(f"more than max_events = {solver.max_events} switches", t, self.label)
        recent = sum(1 for e in self.switch_times if e > t - solver.chatter_window)
        if recent > solver.chatter_events:
            raise ChatteringError(f"{recent} switches within {solver.chatter_window} s: the contact chatters (Zeno behaviour)", t, self.label)

    def _fails_at_once(self, t: float, which: int) -> bool:
        """Whether the contact point ``which`` (just switched) has its guard below zero at once, by more
        than the event location's rounding (1e-6 of the load scale)."""
        P = self.P(t, self.tmax)
        level = -1e-6 * self.problem.load_scale(self.params, self.scenario)
        return self.guard(t, self.x, P) < level and self.problem.switching_contact(t, self.x, P) == which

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
        while b - a > self.solver.event_tol:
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
        return self.switching and self.guard(t, x, P) <= 0.0

    # -- advancing ---------------------------------------------------------------------------------

    def on_grid(self, t: float) -> bool:
        return abs(t - round(t / self.dt) * self.dt) <= 1e-9 * self.dt

    def advance(self, stop: float) -> None:
        """Integrate from self.t to ``stop`` (a discontinuity or the end)."""
        while stop - self.t > 1e-12:
            if self.progress is not None:
                self.progress(self.t)
            if self.on_grid(self.t):
                n = min(self.solver.chunk, int(math.floor((stop - self.t) / self.dt + 1e-9)))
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
        nx = self.stepper.nx
        events = self.events_mode
        logged = -1.0  # CasADi's first crossing time, if it ran and saw one
        if events == "casadi" and self.switching:
            res = self.call(self.stepper.events(n), quiet=True, x0=np.append(x0, -1.0), p=P)
            logged = float(res["xf"][nx, -1])
        else:
            res = self.call(self.stepper.grid(n), x0=x0, p=P)
        X = np.array(res["xf"])[:nx]
        Qc = q0[:, None] + np.array(res["qf"])
        times = self.dt * (round(t0 / self.dt) + np.arange(1, n + 1))
        j = n  # index of the first output point where the guard is not positive
        if self.switching:
            g = np.asarray(self.stepper.guard(times[None, :], X, P)).ravel()
            below = np.nonzero(g <= 0.0)[0]
            j = int(below[0]) if below.size else n
            if events == "auto" and min(g.min(), self.guard(t0, x0, P)) < self.screen:
                # A switch is possible in this chunk: let CasADi's events look at every step.
                try:
                    res_events = self.call(self.stepper.events(n), quiet=True, x0=np.append(x0, -1.0), p=P)
                    logged = float(res_events["xf"][nx, -1])
                except SolverError:
                    self.stats["fallback_chunks"] += 1
            if logged >= 0.0:
                k = int(np.searchsorted(times, logged))  # output points before CasADi's switch
                if k > j:
                    if events == "casadi":
                        raise SolverError("CasADi's event detection missed a switch", times[j], self.label)
                    self.stats["fallback_chunks"] += 1
                j = min(j, k)
            elif j < n and events != "chunked":
                if events == "casadi":
                    raise SolverError("CasADi's event detection missed a switch", times[j], self.label)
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
            H_logged = min(logged - t0 + 1e3 * self.solver.event_tol, H)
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
        stops = dict(self.problem.stops(self.scenario, self.params))
        if self.actuator is not None:
            for ts in self.actuator.sample_times(self.tmax):
                if 0.0 < ts < self.tmax:
                    stops.setdefault(float(ts), "actuator sample")
        return sorted(stops.items())

    def force(self, t: float) -> float | np.ndarray:
        """The actuator's force at t: a number, or ``n_inputs`` of them (a number given there acts
        at every input)."""
        u = self.actuator.force(t, self.x, self.state)
        if self.n_inputs is None:
            return float(u)
        return np.broadcast_to(np.asarray(u, dtype=float), (self.n_inputs,)).copy()

    def run(self) -> Any:
        started = time.perf_counter()
        if self.actuator is not None:
            self.u = self.force(0.0)
        self.record(0.0, self.x, self.qacc)
        for stop, name in [*self.stops(), (self.tmax, "end")]:
            self.advance(stop)
            self.t = stop
            if name == "end":
                self.snap_last(stop, stop)  # the rounding of k * dt
                break
            # The point just recorded is the left limit; add the right one.
            self.snap_last(stop, stop - ROAD_INSET)
            if name != "actuator sample":
                self.events.append(Event(stop, EventKind.DISCONTINUITY, name))
            self.x = self.problem.at_stop(stop, self.x, self.states, self.base)
            if self.switching and self.guard(stop, self.x, self.P(stop, self.tmax)) < 0.0:
                # The guard jumps through zero at the discontinuity itself (a pothole's edge under
                # the tyre damper): the switch is at the stop, and its right limit is in the new mode.
                self.switch(stop, self.x, self.qacc, at_stop=True)
            if self.actuator is not None:
                self.u = self.force(stop)
            self.record(stop, self.x, self.qacc, t_eval=stop + ROAD_INSET)
        self.stats["wall_time"] = time.perf_counter() - started
        sizes = [b[0].size for b in self.blocks]
        return self.problem.assemble(
            self.stepper.signals,
            t=np.concatenate([b[0] for b in self.blocks]),
            t_road=np.concatenate([b[1] for b in self.blocks]),
            X=np.concatenate([b[2] for b in self.blocks]),
            s=np.repeat(np.array([b[3] for b in self.blocks]), sizes, axis=0),
            u=np.repeat(np.array([b[4] for b in self.blocks]), sizes, axis=0),
            cumulative=np.concatenate([b[5] for b in self.blocks]),
            base=self.base,
            events=self.events,
            params=self.params,
            scenario=self.scenario,
            solver=self.solver,
            stats=self.stats,
        )
