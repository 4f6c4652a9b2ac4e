"""The crossing problem: the crossing model as the hybrid driver loop and its steppers take it.

:class:`CrossingProblem` gives the crossing model (:mod:`wheelhop.model.physics.crossing`) the
interface of :class:`~wheelhop.model.solvers.problem.HybridProblem`, so the event-locating
solvers (IDAS, CVODES, the exponential integrator) and the driver loop serve it unchanged: one contact state per contact point, the
guard the least of the contact points' guards (positive while every state holds), and at its zero
the contact point whose guard vanished switches. A mass riding the deck lands in a perfectly
plastic impact (:meth:`CrossingProblem.reset`). Nothing here depends on a vehicle's kind: each
kind brings its values, states, static state and contact points
(:mod:`wheelhop.model.physics.vehicle_kind`). Integration restarts where a vehicle enters or leaves the span and
at the road's kinks under each vehicle.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache, resolve_cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.native import interruptible
from wheelhop.model.physics.contact import ContactState
from wheelhop.model.physics.crossing import (
    CROSSING_INTEGRANDS,
    CROSSING_SIGNALS,
    KINEMATICS,
    SPAN_SIGNALS,
    SPAN_VALUES,
    VEHICLE_SIGNALS,
    CrossingModel,
    CrossingStructure,
    build_crossing_model,
)  # fmt: skip
from wheelhop.model.physics.span import Span
from wheelhop.model.physics.vehicle_kind import StaticDeck
from wheelhop.model.physics.vehicles import Passage
from wheelhop.model.solvers.base import Actuator, Capability, Need, Progress, Run, SchemeFacts, Solver
from wheelhop.model.solvers.buffered import SIGNAL_BLOCK, Blocks, Buffered
from wheelhop.model.solvers.choose import Auto
from wheelhop.model.solvers.crossing_result import CrossingResult, assemble_crossing
from wheelhop.model.solvers.events import Event, EventKind
from wheelhop.model.solvers.peaks import Reintegration
from wheelhop.model.solvers.problem import ROAD_INSET
from wheelhop.model.traffic import Traffic

#: A passing within this relative distance of the run's end is at its end (the two sums round apart).
END_ROUNDING = 1e-12
#: Right-hand sides and signal Functions (one per set of clipped patches) a problem keeps, and the
#: runs' patch windows: past this many keys the general forms serve (the same values).
VARIANTS_KEPT = 32
#: The margin [m] around a patch's reach of a span end within which its clipped form is kept.
WINDOW_MARGIN = 1e-6


class CrossingProblem:
    """A crossing model in the interface of the hybrid driver loop (see the module docstring).

    ``params`` of a run is a ``(span, g)`` pair and its scenario a :class:`Traffic`.
    """

    def __init__(self, model: CrossingModel) -> None:
        self.model = model
        self.structure = model.structure
        self.x, self.t = model.x, model.t
        self.nv = model.nv
        self.switching = any(model.structure.switching)
        self.initial_contact = (ContactState.CONTACT,) * model.nc
        self.n_integrands = len(CROSSING_INTEGRANDS)
        self.key = ("crossing", model.structure, model.road_key, model.n_theta)
        #: What it asks of a solver (only those with Capability.CROSSINGS run it).
        self.needs = (Need(Capability.CROSSINGS, "solver"),)
        self._switching = [i for i, on in enumerate(model.structure.switching) if on]
        # Per base, the patches' windows (_windows); per set of clipped patches, the signals' blocks.
        self._window_store: dict[bytes, list[tuple[int, float, float]]] = {}
        self._signal_store: dict[tuple[tuple[int, ...], int], Blocks] = {}
        self.guard = self._least(model.guards)
        self._u = model.u
        #: The actuator forces a run's actuator gives, one per contact point (the loop's u).
        self.n_inputs = model.nc
        self.P = ca.vertcat(model.base, self._u, model.s, ca.SX.sym("t0"), ca.SX.sym("t1"))
        n = self.P.numel()
        inside = ca.fmin(ca.fmax(model.t, self.P[n - 2] + ROAD_INSET), self.P[n - 1] - ROAD_INSET)
        # Each contact point's guard and the deck's kinematics as the steppers see them: at the time held
        # inside the call's interval (at a stop, its right limit).
        self._guards = ca.Function("guards", [model.t, model.x, self.P], [ca.substitute(model.guards, model.t, inside)])
        self._kinematics = ca.Function(
            "kinematics", [model.t, model.x, self.P], ca.substitute(list(model.kinematics.call([model.t, model.x, model.base])), [model.t], [inside])
        )

    # -- the symbolic problem ------------------------------------------------------------------------

    def _least(self, guards: ca.SX) -> ca.SX:
        """The least of the switching contact points' guards (+1 if none switches)."""
        return ca.mmin(guards[self._switching]) if self._switching else ca.SX(1.0)

    def interval_dynamics(self, clipped: tuple[int, ...] | None = None) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
        """P = [base, u, s, t0, t1] (u one force per contact point) and (xdot, guard, integrands), with time held strictly inside
        [t0, t1] (:data:`~wheelhop.model.solvers.problem.ROAD_INSET`) so that no step sees the far
        side of a stop; with ``clipped`` (a key of :meth:`segments`), the right-hand side of a
        segment where only those contact points' patches may straddle a span end."""
        m, P = self.model, self.P
        n = P.numel()
        t0, t1 = P[n - 2], P[n - 1]
        inside = ca.fmin(ca.fmax(m.t, t0 + ROAD_INSET), t1 - ROAD_INSET)
        if clipped is None:
            xdot, guard, integrands = m.xdot, self.guard, m.integrands
        else:
            e = m.expressions(clipped)
            xdot, guard, integrands = e["xdot"], self._least(e["guards"]), e["integrands"]
        exprs = ca.substitute([xdot, guard, integrands], [m.t], [inside])
        return P, exprs[0], exprs[1], exprs[2]

    @functools.cached_property
    def signal_function(self) -> ca.Function:
        """``signals(t, x, s, u, base)``: :data:`CROSSING_SIGNALS` at an output point."""
        return self._signal_function(self.model.patched)

    def _signal_function(self, clipped: tuple[int, ...]) -> ca.Function:
        m = self.model
        e = m.expressions(clipped)
        N = m.N
        xdot = e["xdot"]
        Tdd = xdot[N : 2 * N]
        # The modal accelerations' time derivative along the flow, so that maxima between output points
        # can be found from a cubic through two points and their slopes (crossing_result.hermite_peak).
        Tddd = interruptible(lambda: ca.jtimes(Tdd, m.x, xdot) + ca.jacobian(Tdd, m.t))
        exprs = [e[name] for name in VEHICLE_SIGNALS + SPAN_SIGNALS] + [Tdd, Tddd]
        return interruptible(
            ca.Function, "crossing_signals", [m.t, m.x, m.s, self._u, m.base], exprs, ["t", "x", "s", "u", "base"], list(CROSSING_SIGNALS)
        )

    # -- segments: the patches' clipped form only where a patch may straddle a span end --------------

    def _windows(self, base: np.ndarray) -> list[tuple[int, float, float]]:
        """(bit, from, to): the times [s] during which the patch of contact point
        ``model.patched[bit]`` may straddle a span end (its centre within its reach,
        :meth:`~wheelhop.model.physics.vehicle_kind.CrossingVehicle.patch_reach`, of it), per base
        (kept, at most :data:`VARIANTS_KEPT`)."""
        key = np.ascontiguousarray(base).tobytes()
        store = self._window_store
        if key in store:
            return store[key]
        x0, v, reach, L = (np.array(a, dtype=float).ravel() for a in self.model.patch_window(base))
        rows = []
        for bit, c in enumerate(self.model.patched):
            for end in (0.0, float(L[0])):
                lo, hi = end - reach[c] - WINDOW_MARGIN, end + reach[c] + WINDOW_MARGIN
                if not math.isfinite(reach[c]) or (v[c] == 0.0 and lo <= x0[c] <= hi):
                    rows.append((bit, -math.inf, math.inf))
                elif v[c] != 0.0:
                    a, b = sorted(((lo - x0[c]) / v[c], (hi - x0[c]) / v[c]))
                    rows.append((bit, a, b))
        if len(store) >= VARIANTS_KEPT:
            store.pop(next(iter(store)))
        store[key] = rows
        return rows

    def _key(self, code: int) -> tuple[int, ...]:
        return tuple(c for bit, c in enumerate(self.model.patched) if code >> bit & 1)

    def segments(self, P: np.ndarray, t0: float, h: float, n: int) -> list[tuple[int, tuple[int, ...]]]:
        """The n steps of length h from t0 as runs ``(count, clipped)``: ``clipped`` the contact
        points whose patch may straddle a span end during a step (the key of
        :meth:`interval_dynamics`; the others' patches are wholly on the span or off it, and their
        closed form is exact)."""
        windows = self._windows(np.asarray(P[: self.model.base.numel()], dtype=float))
        if not any(a <= t0 + n * h and b >= t0 for _, a, b in windows):
            return [(n, ())]  # no patch near a span end during these steps
        starts = t0 + h * np.arange(n)
        code = np.zeros(n, dtype=np.int64)
        for bit, a, b in windows:
            code |= ((starts <= b) & (starts + h >= a)).astype(np.int64) << bit
        cuts = [0, *(np.flatnonzero(np.diff(code)) + 1).tolist(), n]
        return [(cuts[i + 1] - cuts[i], self._key(int(code[cuts[i]]))) for i in range(len(cuts) - 1)]

    def signals_at(self, t: np.ndarray, X: np.ndarray, s: np.ndarray, u: np.ndarray, base: np.ndarray) -> list[np.ndarray]:
        """:data:`CROSSING_SIGNALS` at output points (times t (1, n), states X (nx, n), contact
        states s (nc, n), actuator forces u (nc, n)), each point by the signal Function of its patches' forms."""
        times = np.asarray(t, dtype=float).ravel()
        code = np.zeros(times.size, dtype=np.int64)
        for bit, a, b in self._windows(np.asarray(base, dtype=float)):
            code |= ((times >= a) & (times <= b)).astype(np.int64) << bit
        u = np.asarray(u)
        out: list[np.ndarray] = []
        for value in np.unique(code):
            key = self._key(int(value))
            every = np.flatnonzero(code == value)
            # Whole blocks, then the rest in the least block of a power of two that holds it.
            full = every.size - every.size % SIGNAL_BLOCK
            rest = every.size - full
            for idx, width in ((every[:full], SIGNAL_BLOCK), (every[full:], max(16, 1 << max(rest - 1, 0).bit_length()))):
                if not idx.size:
                    continue
                at: Any = slice(idx[0], idx[-1] + 1) if idx[-1] - idx[0] + 1 == idx.size else idx  # a run of points: views
                part = self._signal_blocks(key, width)(times[None, at], X[:, at], s[:, at], u[:, at], base)
                if not out:
                    out = [np.empty((np.asarray(v).shape[0], times.size)) for v in part]
                for whole, piece in zip(out, part):
                    whole[:, at] = np.asarray(piece).reshape(whole.shape[0], idx.size)
        return out

    def _signal_blocks(self, key: tuple[int, ...], width: int) -> Blocks:
        """The signal Function of a set of clipped patches over blocks of ``width`` points (kept:
        at most :data:`VARIANTS_KEPT` sets, past which the general one serves)."""
        store = self._signal_store
        if (key, width) not in store:
            if len({k for k, _ in store}) >= VARIANTS_KEPT:
                key = self.model.patched
            fn = self.signal_function if key == self.model.patched else self._signal_function(key)
            store[key, width] = Blocks(Buffered(fn.map("signals_block", "serial", width, [4], [])), None, width, shared=(4,))
        return store[key, width]

    # -- the linear part (for the exponential integrator) --------------------------------------------

    def linear_key(self, P: np.ndarray) -> Any:
        """What :meth:`linear_part` depends on: base (the span's and the vehicles' values) and s."""
        nb = self.model.base.numel()
        nc = self.model.nc
        return np.ascontiguousarray(np.concatenate([P[:nb], P[nb + nc : nb + 2 * nc]])).tobytes()  # not the actuator forces u

    def linear_part(self, P: np.ndarray) -> np.ndarray:
        """The Jacobian of the right-hand side with every vehicle off the span: the span's modes as
        free damped oscillators and each vehicle's own dynamics on a rigid road (in its contact
        state); what couples them, as the vehicles move, is left to the remainder."""
        m = self.model
        nb = m.base.numel()
        base = np.array(P[:nb], dtype=float)
        for o in m.kinematics_offsets:
            base[o + KINEMATICS.index("x0")] = -1e9
        return np.array(self._jacobian(0.0, np.zeros(m.nx), P[nb + m.nc : nb + 2 * m.nc], base))

    @functools.cached_property
    def _jacobian(self) -> ca.Function:
        m = self.model
        return interruptible(lambda: ca.Function("crossing_jacobian", [m.t, m.x, m.s, m.base], [ca.jacobian(m.xdot, m.x)]))

    def frequencies(self, params: tuple[Span, float], traffic: Traffic) -> np.ndarray:
        """The coupled system's natural frequencies [Hz], ascending: the imaginary parts of the
        eigenvalues of the right-hand side's Jacobian at the static state at t = 0, every contact
        point in contact (for fixed vehicles, the frequencies of the span carrying them)."""
        base = self.base_vector(params, traffic)
        x = self.initial_state(params, traffic, base)
        J = np.array(self._jacobian(0.0, x, np.ones(self.model.nc), base))
        f = np.imag(np.linalg.eigvals(J)) / (2.0 * math.pi)
        return np.sort(f[f > 0.0])

    def scheme_facts(self, params: tuple[Span, float], dt: float) -> SchemeFacts:
        """For the solver choice: the span's modes and each vehicle's own dynamics are exact in
        the exponential integrator whatever their frequency (they count as fast), their coupling
        a remainder - but for a moving mass in contact, which changes the modes' inertia (measured
        with a mass of half the span's: DAF +1.2 % off, a lift-off 1.7 ms late). With no span
        modes (N = 0, the rigid road) the vehicles run alone and count as oscillatory, not fast
        (Adams, as the quarter car's default; their eigenvalues are not computed here: the
        facts are per parameter set, the vehicles' values per traffic)."""
        split = "a moving mass couples the modes' inertia" if self.structure.riding else None
        if self.model.N == 0:
            # Measured, the half car over the paper's bump, 5 s: Adams 0.065 s, the exponential 0.08 s (CPU).
            return SchemeFacts(0.0, 0.0, "no span modes, the vehicles alone on the rigid road", split)
        return SchemeFacts(0.0, math.inf, "the span's modes exact", split)

    # -- numbers of a run ------------------------------------------------------------------------------

    def check(self, span: Span, traffic: Traffic) -> None:
        """The rules the run adds to its parts' own."""
        kinds = tuple(p.kind for p in traffic.passages)
        if kinds != self.structure.kinds:
            raise ParameterError(
                "vehicles", ", ".join(kinds), f"do not match the structure this problem was built for ({', '.join(self.structure.kinds)})"
            )
        shapes = tuple(p.shape for p in traffic.passages)
        if shapes != (self.structure.shapes or ((),) * len(kinds)):
            raise ParameterError("vehicles", shapes, f"do not have the shapes this problem was built for ({self.structure.shapes})")
        road = traffic.profile
        if road.key != self.model.road_key or road.theta.size != self.model.n_theta:
            raise ParameterError("road", road.name, f"does not have the shape this problem was built for ({self.model.road_key})")
        for (j, _), (_, _, xi0, w) in zip(self.model.contacts, traffic.contact_kinematics(span.L)):
            ends = (xi0, xi0 + w * traffic.tmax(span.L))
            if min(ends) < -1e-9 and math.isfinite(road.extent):  # a formula profile is defined everywhere
                raise ParameterError(
                    "approach", traffic.approach, f"must be >= {-min(ends) + traffic.approach:g} m: vehicle {j} reads the road before xi = 0"
                )
            road.check_covers(max(ends))

    def base_vector(self, params: tuple[Span, float], traffic: Traffic) -> np.ndarray:
        """Numeric ``base`` of a run: span values, g, the modes' damping ratios, the road's
        parameters, each vehicle's values and kinematics (x0, v, xi0, w)."""
        span, g = params
        self.check(span, traffic)
        values = [getattr(span, name) for name in SPAN_VALUES] + [g] + list(span.damping_ratios(self.model.N)) + list(traffic.profile.theta)
        for p in traffic.passages:
            x0, v = p.kinematics(span.L)
            xi0, w = traffic.road_kinematics(p, span.L)
            values += [getattr(p.vehicle, name) for name in p.vehicle.crossing_values] + [x0, v, xi0, w]
        return np.array(values, dtype=float)

    def load_scale(self, params: tuple[Span, float], traffic: Traffic) -> float:
        """The scale of the guards [N]: the least static load of a contact point that can switch,
        as the quarter car's static tyre load is its (a solver's ``screen`` is a fraction of it:
        the heaviest vehicle's weight had screened a half car's axles at twice the quarter car's
        level, calling CasADi's events on most chunks); the heaviest vehicle's weight where no
        contact point switches."""
        g = params[1]
        loads = [W for p in traffic.passages for W, _ in p.vehicle.static_loads(g)]
        switching = [W for W, on in zip(loads, self.structure.switching) if on and W > 0.0]
        return min(switching) if switching else max(p.vehicle.weight(g) for p in traffic.passages)

    def window(self, params: tuple[Span, float], traffic: Traffic) -> tuple[float, float]:
        """(dt, tmax) of a run [s]."""
        return traffic.dt, traffic.tmax(params[0].L)

    def stops(self, traffic: Traffic, params: tuple[Span, float]) -> list[tuple[float, str]]:
        """Where a contact point enters or leaves the span, and the road's kinks under each, inside
        the run (a point that leaves the span at the run's last instant, ``after = 0``, is not a
        stop: :meth:`assemble` names that event)."""
        tmax = traffic.tmax(params[0].L)
        return [(t, name) for t, name in self._passings(traffic, params) if t < tmax * (1.0 - END_ROUNDING)]

    def _passings(self, traffic: Traffic, params: tuple[Span, float]) -> list[tuple[float, str]]:
        """Where a contact point enters or leaves the span and the road's kinks, in (0, tmax]."""
        span, _ = params
        tmax = traffic.tmax(span.L)
        stops: dict[float, str] = {}
        offsets = [d for p in traffic.passages for d in p.vehicle.offsets()]
        for (j, point), (_, _, xi0, w), d in zip(self.model.contacts, traffic.contact_kinematics(span.L), offsets):
            p = traffic.passages[j]
            times = p.span_times(span.L)
            who = f"vehicle {j}" + (f" ({point.name})" if len(p.vehicle.contact_points) > 1 else "")
            if times is not None:
                for t, what in zip(times, ("enters", "leaves")):
                    t += d / p.V  # a point d behind the reference point, as much later
                    if 0.0 < t <= tmax * (1.0 + END_ROUNDING):
                        stops.setdefault(round(t, 15), f"{who} {what} the span")
            for k in traffic.profile.kinks:
                t = (k - xi0) / w if w else -1.0
                if 0.0 < t < tmax:
                    stops.setdefault(round(t, 15), "road kink")
        return sorted(stops.items())

    # -- the static state ----------------------------------------------------------------------------

    def static_modes(self, span: Span, g: float, passages: tuple[Passage, ...], positions: np.ndarray) -> np.ndarray:
        """Static modal amplitudes (N, n) [m] with each contact point's static load at ``positions``
        (nc, n) [m]: K_k T_k = load_factor sum_i psi_ki W_i, with a tyre's patch at its static
        length (the same shapes as the dynamic model)."""
        N = self.model.N
        kappa = span.wavenumbers(N)[:, None]
        positions = np.atleast_2d(positions)
        load = np.zeros((N, positions.shape[1]))
        loads = [item for p in passages for item in p.vehicle.static_loads(g)]
        for xj, (W, dC2) in zip(positions, loads):
            if dC2 is None:
                psi = np.where((xj >= 0.0) & (xj <= span.L), np.sin(kappa * xj), 0.0)
            else:
                # Wholly off the span (beyond half the patch of an end) a patch loads no mode: 0 exactly.
                near = np.flatnonzero((xj >= -0.5 * math.sqrt(dC2)) & (xj <= span.L + 0.5 * math.sqrt(dC2)))
                psi = np.zeros((N, xj.size))
                if near.size:  # each position once (a vehicle fixed at mid-span has one)
                    at, where = np.unique(xj[near], return_inverse=True)
                    psi[:, near] = np.array(self.model.loaded_shape.map(at.size)(at[None, :], dC2, span.L))[:, where.ravel()]
            load += span.load_factor * psi * W
        return load / (span.modal_mass * span.frequencies(N)[:, None] ** 2)

    def positions(self, span: Span, traffic: Traffic, t: np.ndarray) -> np.ndarray:
        """Each contact point's position (nc, n) [m] at times t [s]."""
        t = np.asarray(t, dtype=float)
        return np.array([x0 + v * t for x0, v, _, _ in traffic.contact_kinematics(span.L)])

    def initial_state(self, params: tuple[Span, float], traffic: Traffic, base: np.ndarray) -> np.ndarray:
        """At rest at t = 0: the span deflected statically by every vehicle's weight, each vehicle
        in equilibrium on the deck and the road there. A vehicle that starts on the edge of a span
        another one deflects (entry 0) sees the deck's slope at once: start it on the approach
        (entry > 0) for a settled start."""
        span, g = params
        m = self.model
        T = self.static_modes(span, g, traffic.passages, self.positions(span, traffic, np.zeros(1)))[:, 0]
        x = np.zeros(m.nx)
        x[: m.N] = T
        phi, _, wx = (np.array(a) for a in m.kinematics(0.0, x, base))
        wx = wx.ravel()
        kin = traffic.contact_kinematics(span.L)
        c = 0
        for j, p in enumerate(traffic.passages):
            deck = [StaticDeck(float(phi[:, i] @ T), -float(traffic.profile.height_at(kin[i][2])), kin[i][1] * wx[i])
                    for i in range(c, c + len(p.vehicle.contact_points))]  # fmt: skip
            c += len(deck)
            o = m.state_offsets[j]
            x[o : o + len(p.vehicle.crossing_states)] = p.vehicle.static_state(g, deck)
        return x

    # -- switches -------------------------------------------------------------------------------------

    def switching_contact(self, t: float, x: np.ndarray, P: np.ndarray) -> int:
        """The contact point that switches at (t, x): the one whose guard is least, as the
        steppers see it (held inside the interval P starts at)."""
        guards = np.array(self._guards(t, x, P)).ravel()
        allowed = np.array(self.structure.switching)
        return int(np.argmin(np.where(allowed, guards, np.inf)))

    def vehicle_of(self, contact: int) -> int:
        """The vehicle a contact point belongs to."""
        return self.model.contacts[contact][0]

    def named(self, event: Event) -> Event:
        """A switch of contact point ``event.vehicle`` (the loop's index) naming its vehicle, and
        the point where the vehicle has several."""
        if event.vehicle is None:
            return event
        j, point = self.model.contacts[event.vehicle]
        several = len(self.structure.classes[j].contact_points) > 1
        return dataclasses.replace(event, vehicle=j, contact=point.name if several else None)

    def reset(self, which: int, before: tuple[ContactState, ...], after: list[ContactState], t: float, x: np.ndarray, base: np.ndarray) -> np.ndarray:
        """The state after a switch of contact point ``which`` (riding masses only; a tyre takes
        up any velocity).

        A lift-off starts the flight from the deck's position and velocity. A touch-down is a
        perfectly plastic impact of the riding masses in contact then: impulses J with
        (diag(1/m) + load_factor / (mu L/2) Phi^T Phi) J = their approach velocities (zero for
        those already in contact, which move with the deck), after which each moves with the
        deck; the landing mass is put on the deck's surface."""
        if self.model.contacts[which][1].riding is None:
            return x
        P = self._P(base, after, t)
        if after[which] is ContactState.FLIGHT:
            return self._on_deck(x, [which], P, t)
        m = self.model
        active = [i for i in self._riding if after[i] is ContactState.CONTACT]
        phi, wt, wx = (np.array(a) for a in self._kinematics(t, x, P))
        masses = np.array([base[self._riding_index(i, 2)] for i in active])
        c = self._load_factor(base) / (0.5 * base[m.base_names.index("mu")] * base[m.base_names.index("L")])
        Phi = phi[:, active]
        approach = np.zeros(len(active))
        k = active.index(which)
        approach[k] = x[self._riding_index(which, 1)] - (wt.ravel()[which] + self._speed(base, which) * wx.ravel()[which])
        J = np.linalg.solve(np.diag(1.0 / masses) + c * Phi.T @ Phi, approach)
        x = x.copy()
        x[m.N : 2 * m.N] += c * Phi @ J
        return self._on_deck(x, active, P, t)

    def at_stop(self, t: float, x: np.ndarray, states: tuple[ContactState, ...], base: np.ndarray) -> np.ndarray:
        """The state just after a stop: a riding mass in contact takes the deck's position and
        velocity there (crossing an edge of a deflected span changes its slope)."""
        riding = [i for i in self._riding if states[i] is ContactState.CONTACT]
        return self._on_deck(x, riding, self._P(base, states, t), t) if riding else x

    @functools.cached_property
    def _riding(self) -> list[int]:
        """The contact points whose mass rides the deck."""
        return [i for i, (_, point) in enumerate(self.model.contacts) if point.riding is not None]

    def _riding_index(self, contact: int, which: int) -> int:
        """Where a riding point's position (0) or velocity (1) state is in x, or its mass (2) in base."""
        m = self.model
        j, point = m.contacts[contact]
        cls = self.structure.classes[j]
        name = point.riding[which]  # type: ignore[index]
        if which == 2:
            return m.vehicle_offsets[j] + cls.crossing_values.index(name)
        return m.state_offsets[j] + cls.crossing_states.index(name)

    def _on_deck(self, x: np.ndarray, contacts: list[int], P: np.ndarray, t: float) -> np.ndarray:
        """x with the riding masses at ``contacts`` at the deck's position and velocity under them."""
        m = self.model
        phi, wt, wx = (np.array(a) for a in self._kinematics(t, x, P))
        x = x.copy()
        base = P[: m.base.numel()]
        for i in contacts:
            x[self._riding_index(i, 0)], x[self._riding_index(i, 1)] = phi[:, i] @ x[: m.N], wt.ravel()[i] + self._speed(base, i) * wx.ravel()[i]
        return x

    def _P(self, base: np.ndarray, states: Any, t: float) -> np.ndarray:
        return np.concatenate([base, np.zeros(self.model.nc), [float(s) for s in states], [t, math.inf]])

    def _speed(self, base: np.ndarray, contact: int) -> float:
        return float(base[self.model.kinematics_offsets[self.vehicle_of(contact)] + KINEMATICS.index("v")])

    def _load_factor(self, base: np.ndarray) -> float:
        return float(base[self.model.base_names.index("load_factor")])

    def assemble(self, signals: Any, **parts: Any) -> CrossingResult:
        """The :class:`~wheelhop.model.solvers.crossing_result.CrossingResult` of a run, with the
        passings at its last instant (not stops of the loop) among its events; its signals by
        :meth:`signals_at` (the same Function as the solver's ``signals``, each point in its
        patches' forms)."""
        traffic, params = parts["scenario"], parts["params"]
        tmax = traffic.tmax(params[0].L)
        last = [Event(min(t, tmax), EventKind.DISCONTINUITY, name) for t, name in self._passings(traffic, params)
                if t >= tmax * (1.0 - END_ROUNDING) and name != "road kink"]  # fmt: skip
        # Maxima between output points by re-integration, where no actuator acted (its forces are
        # held between samples the result does not keep: an actuated run reads them at the points).
        acted = np.any(np.asarray(parts["u"], dtype=float) != 0.0)
        again = None if acted else Reintegration(self, parts["solver"], params, traffic, parts["base"], self.signals_at)
        return assemble_crossing(self, self.signals_at, **{**parts, "events": [*parts["events"], *last]}, reintegration=again)


@checked()
def crossing_problem(structure: CrossingStructure, road: Any, cache: Cache | None = None) -> CrossingProblem:
    """The crossing problem of a structure on a road shape, built once per pair (kept in ``cache``)."""
    model = build_crossing_model(structure, road, cache)
    key = ("crossing-problem", structure, road.key, road.theta.size)
    return resolve_cache(cache).get(key, lambda: CrossingProblem(model))


@checked()
def simulate_crossing(
    span: Span | None = None,
    traffic: Traffic | None = None,
    *,
    structure: CrossingStructure | None = None,
    g: float = 9.81,
    solver: Solver | None = None,
    cache: Cache | None = None,
    progress: Progress | None = None,
    actuator: Actuator | None = None,
) -> Any:
    """Simulate vehicles crossing a span, with loss of contact, from rest.

    Parameters
    ----------
    span : Span, optional
        The bridge; default the classic 25 m span (:class:`Span`'s defaults).
    traffic : Traffic, optional
        The vehicles and the window; default one quarter car at 100 km/h.
    structure : CrossingStructure, optional
        Modes N (default 20), pressure law and contact law; its vehicle kinds (and shapes, if
        given) must match the traffic's (default: taken from it; shapes not given: the traffic's).
    g : float
        Gravitational acceleration [m/s^2].
    solver : Solver, optional
        One with :attr:`~wheelhop.model.solvers.base.Capability.CROSSINGS`:
        :class:`~wheelhop.model.solvers.idas.IDAS`, :class:`~wheelhop.model.solvers.idas.CVODES`
        or :class:`~wheelhop.model.solvers.exponential.Exponential`; default
        :class:`~wheelhop.model.solvers.choose.Auto` (the exponential integrator, or Adams with a
        moving mass, above 1 ms or with no span modes: :func:`~wheelhop.model.solvers.choose.select`), named in
        ``result.stats["scheme"]``; with a riding mass its ``atol`` is tightened to
        ``rtol g / omega_N^2`` so that the contact force is as accurate as the displacements
        (a solver given here keeps its own tolerances).
    cache, progress
        As for :func:`~wheelhop.model.solvers.simulate.simulate`.
    actuator : Actuator, optional
        Actuator forces, sampled and held: ``force(t, x, state)`` gives one force per contact point
        [N] (the model's ``u``: at an axle, between the body and the axle, positive pushing them
        apart; ignored by the kinds without actuators).

    Returns
    -------
    CrossingResult
    """
    span = Span() if span is None else span
    traffic = Traffic() if traffic is None else traffic
    default = solver is None
    solver = Auto() if solver is None else solver
    for name, value, cls in (("span", span, Span), ("traffic", traffic, Traffic), ("solver", solver, Solver)):
        if not isinstance(value, cls):
            raise ParameterError(name, type(value).__name__, f"must be a {cls.__name__}")
    if not (isinstance(g, (int, float)) and math.isfinite(g) and g > 0.0):
        raise ParameterError("g", g, "must be > 0")
    kinds = tuple(p.kind for p in traffic.passages)
    structure = CrossingStructure(kinds=kinds) if structure is None else structure
    if not isinstance(structure, CrossingStructure):
        raise ParameterError("structure", type(structure).__name__, "must be a CrossingStructure")
    if not structure.shapes and structure.kinds == kinds:
        structure = structure.fitted(traffic.passages)  # the vehicles' shapes
    cache = resolve_cache(cache)
    problem = crossing_problem(structure, traffic.profile, cache)
    note = ""
    if default and structure.riding:
        solver, note = _force_tolerance(solver, span, structure.N, float(g))
    if actuator is not None and not (hasattr(actuator, "force") and hasattr(actuator, "sample_times")):
        raise ParameterError("actuator", type(actuator).__name__, "must have force(t, x, state) and sample_times(tmax)")
    result = solver.solve(Run(problem, (span, float(g)), traffic, cache, actuator, progress))
    result.stats.setdefault("scheme", f"{solver.name}, as given")
    result.stats["scheme"] += note
    return result


def _force_tolerance(solver: Auto, span: Span, N: int, g: float) -> tuple[Auto, str]:
    """The default solver with its absolute tolerance tightened for a riding mass's contact force.

    A riding mass's force R = m (g - a_deck) reads the deck's acceleration, to which mode k's
    amplitude error contributes omega_k^2 times itself: with atol on the modes, R is off by up to
    about m omega_N^2 atol (measured at N = 20 on the 25 m span, atol 1e-10: 2.6e-3 m g, while the
    displacements were within 2e-7 of a tight reference). atol <= rtol g / omega_N^2 makes R as
    accurate, relatively, as the displacements (there: 1.3e-7 m g, 2.7x the CPU time)."""
    omega = float(span.frequencies(N)[-1])
    atol = min(solver.atol, solver.rtol * g / omega**2)
    if atol >= solver.atol:
        return solver, ""
    return dataclasses.replace(solver, atol=atol), f"; atol {atol:.2g} for the riding mass's contact force (rtol g / omega_N^2)"
