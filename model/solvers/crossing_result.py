"""The result of a crossing run: the span's and the vehicles' responses, events and summaries."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.errors import SolverError
from wheelhop.model.physics.crossing import CROSSING_INTEGRANDS, CROSSING_SIGNALS, VEHICLE_SIGNALS
from wheelhop.model.physics.span import Span
from wheelhop.model.solvers.events import Event, EventKind
from wheelhop.model.solvers.peaks import FINE_TURN, refined_abs_peak
from wheelhop.model.traffic import Traffic

#: The most an output step may turn the fastest mode [rad] for maxima between output points: a
#: cubic Hermite's relative error on a sine is about turn^4 / 384 (measured at N = 20: dt = 0.1 ms,
#: 1.2 rad, 6e-4 low; 1 ms, 12 rad, 5 % high).
RESOLVED_TURN = 1.25


@dataclass
class CrossingResult:
    """Output points of a crossing run (deflections positive down, SI units).

    Attributes
    ----------
    t : (n,) times [s]; x : (n, nx) states ([T; T'; vehicle states]); s : (n, nc) contact states,
        one per contact point (:attr:`contacts`; one per vehicle for the built-in kinds).
    signals : dict
        Per contact point (n, nc): ``position`` [m], ``R`` contact force [N], ``R_if_contact`` [N],
        ``wC`` deck deflection under it [m], ``dz`` tyre deflection (quarter car), spring
        deflection (sprung mass) or z - w_C (mass) [m], ``rC`` road input [m]; per vehicle (n, nv):
        ``body_acc`` and ``axle_acc`` [m/s^2] (down positive); span signals (n,):
        ``w_mid`` mid-span deflection [m], ``acc_mid`` mid-span acceleration [m/s^2], ``energy``
        [J]; ``Tdd`` (n, N) modal accelerations [m/s^2].
    static_mid : (n,)
        The mid-span deflection [m] with the vehicles' weights resting at their positions (the
        same model's static response).
    static_peak : float
        The largest static mid-span deflection over the run [m] (also at the instants a vehicle is
        at mid-span, between output points).
    cumulative : (n, 4)
        Integrals of :data:`~wheelhop.model.physics.crossing.CROSSING_INTEGRANDS` [J].
    u : (n, nc), optional
        The actuator forces held at each output point, one per contact point [N] (zero without one).
    """

    t: np.ndarray
    x: np.ndarray
    s: np.ndarray
    signals: dict[str, np.ndarray]
    static_mid: np.ndarray
    static_peak: float
    cumulative: np.ndarray
    events: list[Event]
    span: Span
    g: float
    traffic: Traffic
    N: int
    kinds: tuple[str, ...]
    solver: dict[str, Any]
    stats: dict[str, Any] = field(default_factory=dict)
    u: np.ndarray | None = None
    #: The run's solver, to re-integrate between output points (:mod:`~wheelhop.model.solvers.peaks`).
    reintegration: Any = field(default=None, repr=False, compare=False)

    @property
    def T(self) -> np.ndarray:
        """Modal amplitudes (n, N) [m]."""
        return self.x[:, : self.N]

    @property
    def w_mid(self) -> np.ndarray:
        return self.signals["w_mid"]

    @checked()
    def deflection_field(self, x: np.ndarray | None = None, points: int = 101) -> tuple[np.ndarray, np.ndarray]:
        """(x, w) with w (len(x), n) the deflection along the span [m] at every output point."""
        x = np.linspace(0.0, self.span.L, points) if x is None else np.asarray(x, dtype=float)
        modes = np.sin(np.outer(x, self.span.wavenumbers(self.N)))
        return x, modes @ self.T.T

    @checked()
    def integral(self, name: str) -> float:
        """The integral of a quadrature over the run [J]."""
        return float(self.cumulative[-1, CROSSING_INTEGRANDS.index(name)])

    @checked()
    def switches(self, vehicle: int | None = None) -> list[Event]:
        return [e for e in self.events if e.kind is EventKind.SWITCH and (vehicle is None or e.vehicle in (vehicle, None))]

    @property
    def contacts(self) -> list[tuple[int, str]]:
        """Every contact point as (vehicle, name), in the order of ``s`` and of the per-contact
        signals."""
        return [(j, point.name) for j, p in enumerate(self.traffic.passages) for point in p.vehicle.contact_points]

    @checked()
    def contact_columns(self, vehicle: int) -> list[int]:
        """The columns of the vehicle's contact points in ``s`` and the per-contact signals."""
        return [i for i, (j, _) in enumerate(self.contacts) if j == vehicle]

    @checked()
    def on_span(self, vehicle: int) -> np.ndarray:
        """Mask of the output points with the vehicle's (first) contact point on the span (every
        point for a fixed vehicle)."""
        xj = self.signals["position"][:, self.contact_columns(vehicle)[0]]
        return (xj >= 0.0) & (xj <= self.span.L)

    # -- summaries ------------------------------------------------------------------------------------

    def _mid(self) -> np.ndarray:
        return np.sin(self.span.wavenumbers(self.N) * self.span.L / 2.0)

    @property
    def max_deflection(self) -> float:
        """Largest mid-span deflection [m] (downward), between output points too
        (:meth:`midspan_deflection_peak`)."""
        return self.midspan_deflection_peak()[0]

    def midspan_deflection_peak(self) -> tuple[float, float]:
        """The largest mid-span deflection [m] and when [s]: on each output step the cubic through
        the two points' deflections and velocities (both states: exact to O(h^4))."""
        value, when = hermite_peak(self.t, self.w_mid, self.x[:, self.N : 2 * self.N] @ self._mid())
        return float(value[0]), float(when[0])

    @checked()
    def deflection_peak(self, points: int = 101) -> tuple[float, float, float]:
        """The largest deflection anywhere on the span [m] (downward), where [m] and when [s]
        (over ``points`` positions; in time between output points as
        :meth:`midspan_deflection_peak`)."""
        x = np.linspace(0.0, self.span.L, points)
        modes = np.sin(np.outer(x, self.span.wavenumbers(self.N)))
        value, when = hermite_peak(self.t, modes @ self.T.T, modes @ self.x[:, self.N : 2 * self.N].T)
        i = int(np.argmax(value))
        return float(value[i]), float(x[i]), float(when[i])

    @property
    def static_deflection(self) -> float:
        """Largest static mid-span deflection under the same loads at the positions passed [m]."""
        return self.static_peak

    @property
    def amplification(self) -> float:
        """Dynamic amplification factor: max mid-span deflection / max static one [-]."""
        return self.max_deflection / self.static_deflection

    @property
    def acceleration_resolved(self) -> bool:
        """Whether the output step resolves the fastest mode (omega_N dt <= :data:`RESOLVED_TURN`):
        then the accelerations' maxima are found between output points; otherwise they are read at
        the output points only (a cubic through points a fast mode turns between would invent
        peaks: measured at N = 20, dt = 1 ms, +5 %), and :meth:`acceleration_note` says so."""
        return self.N == 0 or float(self.span.frequencies(self.N)[-1]) * self.traffic.dt <= RESOLVED_TURN

    def acceleration_note(self) -> str:
        """How the accelerations' maxima were read."""
        if self.N == 0:
            return "no span modes (the rigid road)"
        omega = float(self.span.frequencies(self.N)[-1])
        if self.acceleration_resolved:
            return "between output points (cubic through the accelerations and their derivatives)"
        if self.reintegration is not None:
            return (f"between output points: re-integrated around the largest with steps turning mode {self.N} ({omega / (2 * math.pi):.0f} Hz) "
                    f"at most {FINE_TURN} rad (the output step turns it {omega * self.traffic.dt:.1f} rad)")  # fmt: skip
        return (f"at the output points only: mode {self.N} ({omega / (2 * math.pi):.0f} Hz) turns {omega * self.traffic.dt:.1f} rad per output step; "
                f"dt <= {RESOLVED_TURN / omega:.2g} s finds the peaks between them")  # fmt: skip

    def _acc_slopes(self, modes: np.ndarray) -> np.ndarray:
        return modes @ self.signals["Tddd"].T if self.acceleration_resolved else np.zeros((modes.shape[0], self.t.size))

    def midspan_acceleration_peak(self) -> tuple[float, float]:
        """The largest |mid-span acceleration| [m/s^2] and when [s]: between output points from the
        cubic through the accelerations and their time derivatives where the output step resolves
        every mode (:attr:`acceleration_resolved`), at the output points otherwise."""
        mid = self._mid()[None, :]
        return self._acceleration_peak(mid)[1:]

    @checked()
    def deck_acceleration(self, points: int = 101) -> tuple[float, float, float]:
        """The largest |acceleration| of the deck anywhere on the span [m/s^2], where [m] and when
        [s] (over ``points`` positions; in time between output points as
        :meth:`midspan_acceleration_peak`)."""
        x = np.linspace(0.0, self.span.L, points)
        modes = np.sin(np.outer(x, self.span.wavenumbers(self.N)))
        i, value, when = self._acceleration_peak(modes)
        return value, float(x[i]), when

    def _acceleration_peak(self, modes: np.ndarray) -> tuple[int, float, float]:
        """The largest |modes @ Tdd| between output points: the row, the value, when."""
        y = modes @ self.signals["Tdd"].T
        if self.acceleration_resolved or self.reintegration is None:
            return _abs_peak(self.t, y, self._acc_slopes(modes))
        return refined_abs_peak(self.t, self.s, self.x, modes, self.signals["Tdd"], self.signals["Tddd"], self.span.frequencies(self.N),
                                self.reintegration, hermite_peak)  # fmt: skip

    @checked()
    def vehicle_summary(self, j: int) -> dict[str, Any]:
        """Over the time on the span, at the output points: the body acceleration's RMS about its
        mean (``body_acc_rms``), its peak |a| (``body_acc_peak``) and its largest deviation from the
        mean (``body_acc_peak_deviation``); the least contact force, the switches."""
        mask = self.on_span(j)
        raw = self.signals["body_acc"][mask, j]
        acc = raw - np.mean(raw) if raw.size else raw
        R = self.signals["R"][:, self.contact_columns(j)]
        lifts = [e.t for e in self.switches(j) if e.name == "lift-off"]
        return {
            "kind": self.kinds[j],
            "body_acc_rms": float(np.sqrt(np.mean(acc**2))) if acc.size else math.nan,
            "body_acc_peak": float(np.max(np.abs(raw))) if raw.size else math.nan,
            "body_acc_peak_deviation": float(np.max(np.abs(acc))) if acc.size else math.nan,
            "min_contact_force": float(np.min(R)),
            "weight": self.traffic.passages[j].vehicle.weight(self.g),
            "lift_offs": len(lifts),
            "first_lift_off": lifts[0] if lifts else None,
            **self.traffic.passages[j].vehicle.crossing_summary(self, j),
        }

    def summary(self) -> dict[str, Any]:
        """The figures the ``bridge`` command prints."""
        w_max, w_t = self.midspan_deflection_peak()
        a_max, a_t = self.midspan_acceleration_peak()
        return {
            "max_midspan_deflection": w_max,
            "max_midspan_deflection_t": w_t,
            "static_midspan_deflection": self.static_deflection,
            "amplification": w_max / self.static_deflection,
            **dict(zip(("max_deck_deflection", "max_deck_deflection_x", "max_deck_deflection_t"), self.deflection_peak())),
            "max_midspan_acceleration": a_max,
            "max_midspan_acceleration_t": a_t,
            "accelerations_read": self.acceleration_note(),
            **dict(zip(("max_deck_acceleration", "max_deck_acceleration_x", "max_deck_acceleration_t"), self.deck_acceleration())),
            "vehicles": [self.vehicle_summary(j) for j in range(len(self.kinds))],
            "vehicle_accelerations_read": self.vehicle_acceleration_note(),
            "events": [e.as_dict() for e in self.events],
        }

    def vehicle_acceleration_note(self) -> str:
        """How the vehicles' acceleration peaks (``body_acc_peak``) were read: at the output points,
        with the angle the vehicles' fastest own mode turns between them (what a peak between two
        points can differ by: at most a fraction 1 - cos(turn / 2) of a pure mode's amplitude)."""
        own = [f for p in self.traffic.passages for f in p.vehicle.natural_frequencies()]
        if not own:
            return "at the output points (the vehicles have no modes of their own)"
        f = max(own)
        turn = 2.0 * math.pi * f * self.traffic.dt
        return (f"at the output points, {1e3 * self.traffic.dt:g} ms apart: the vehicles' fastest own mode ({f:.3g} Hz) turns {turn:.2g} rad "
                f"between them (a pure mode's peak read {100 * (1.0 - math.cos(turn / 2.0)):.2g} % low at most); what the deck's fast modes add "
                f"through the tyres is read there too")  # fmt: skip


@checked()
def hermite_peak(t: np.ndarray, y: np.ndarray, dy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The largest value of each row of ``y`` (k, n) sampled at times ``t`` (n,) [s] with its time
    derivative ``dy``, and when [s]: on each step of positive length, the cubic Hermite
    interpolant through the two points' values and slopes (error O(h^4) for a smooth signal);
    steps of zero length (the two limits recorded at a switch or a stop) join nothing.
    Returns (value (k,), time (k,))."""
    t = np.asarray(t, dtype=float)
    y, dy = np.atleast_2d(y), np.atleast_2d(dy)
    best = np.argmax(y, axis=1)
    value, when = y[np.arange(y.shape[0]), best], t[best]
    h = np.diff(t)
    step = np.nonzero(h > 0.0)[0]
    if step.size == 0:
        return value, when
    h = h[step]
    y0, y1, d0, d1 = y[:, step], y[:, step + 1], dy[:, step] * h, dy[:, step + 1] * h
    a, b, c = 2.0 * (y0 - y1) + d0 + d1, 3.0 * (y1 - y0) - 2.0 * d0 - d1, d0
    # p(s) = a s^3 + b s^2 + c s + y0 on s in [0, 1]; p'(s) = 3 a s^2 + 2 b s + c.
    A, B = 3.0 * a, 2.0 * b
    root = np.sqrt(np.maximum(B * B - 4.0 * A * c, 0.0))
    q = -0.5 * (B + np.where(B >= 0.0, root, -root))
    with np.errstate(divide="ignore", invalid="ignore"):
        roots = [np.where(np.abs(A) > 0.0, q / A, -c / B), np.where(q != 0.0, c / q, np.nan)]
    for s in roots:
        inside = (s > 0.0) & (s < 1.0) & (B * B - 4.0 * A * c >= 0.0)
        s = np.where(inside, s, 0.0)
        p = np.where(inside, ((a * s + b) * s + c) * s + y0, -np.inf)
        k = np.argmax(p, axis=1)
        rows = np.arange(y.shape[0])
        better = p[rows, k] > value
        value = np.where(better, p[rows, k], value)
        when = np.where(better, t[step[k]] + s[rows, k] * h[k], when)
    return value, when


def _abs_peak(t: np.ndarray, y: np.ndarray, dy: np.ndarray) -> tuple[int, float, float]:
    """The row of the largest |y| (:func:`hermite_peak` on y and -y), the value and when [s]."""
    up, t_up = hermite_peak(t, y, dy)
    down, t_down = hermite_peak(t, -y, -dy)
    value, when = np.where(up >= down, up, down), np.where(up >= down, t_up, t_down)
    i = int(np.argmax(value))
    return i, float(value[i]), float(when[i])


@checked()
def assemble_crossing(problem: Any, signals: Any, *, t: np.ndarray, t_road: np.ndarray, X: np.ndarray, s: np.ndarray, u: np.ndarray,
                      cumulative: np.ndarray, base: np.ndarray, params: tuple[Span, float], scenario: Traffic, solver: Any,
                      events: list[Event], stats: dict[str, Any], reintegration: Any = None) -> CrossingResult:  # fmt: skip
    """A :class:`CrossingResult` from a run's output points, every signal evaluated.

    Raises
    ------
    SolverError
        If any state or signal is not finite.
    """
    span, g = params
    # A switch names its contact point's vehicle (and the point, where the vehicle has several).
    events = [problem.named(e) for e in events]
    values = signals(t_road[None, :], X.T, s.T, np.atleast_2d(np.asarray(u).T), base)
    named = {name: np.asarray(v).T for name, v in zip(CROSSING_SIGNALS, values)}
    out = {name: (named[name] if name in VEHICLE_SIGNALS or name in ("Tdd", "Tddd") else named[name].ravel()) for name in CROSSING_SIGNALS}
    bad = ~(np.isfinite(X).all(axis=1) & np.isfinite(out["R"]).all(axis=1))
    if bad.any():
        i = int(np.argmax(bad))
        raise SolverError("non-finite values in the solution", float(t[i]), "crossing")
    mid = np.sin(span.wavenumbers(problem.model.N) * span.L / 2.0)
    static_mid = mid @ problem.static_modes(span, g, scenario.passages, problem.positions(span, scenario, t))
    # The static line's peak, also where a vehicle is at mid-span (between output points).
    at_mid = [(0.5 * span.L - x0) / v for x0, v, _, _ in scenario.contact_kinematics(span.L) if v]
    at_mid = np.array([tm for tm in at_mid if t[0] <= tm <= t[-1]])
    peak = float(np.max(static_mid))
    if at_mid.size:
        peak = max(peak, float(np.max(mid @ problem.static_modes(span, g, scenario.passages, problem.positions(span, scenario, at_mid)))))
    return CrossingResult(
        t=t, x=X, s=s, signals=out, static_mid=static_mid, static_peak=peak, cumulative=cumulative, events=events, span=span, g=g,
        traffic=scenario, N=problem.model.N, kinds=problem.structure.kinds, solver=solver.describe(), stats=stats,
        u=np.asarray(u, dtype=float).reshape(t.size, -1), reintegration=reintegration,
    )  # fmt: skip
