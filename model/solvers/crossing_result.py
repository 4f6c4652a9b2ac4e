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
from wheelhop.model.traffic import Traffic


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

    @property
    def max_deflection(self) -> float:
        """Largest mid-span deflection [m] (downward)."""
        return float(np.max(self.w_mid))

    @property
    def static_deflection(self) -> float:
        """Largest static mid-span deflection under the same loads at the positions passed [m]."""
        return self.static_peak

    @property
    def amplification(self) -> float:
        """Dynamic amplification factor: max mid-span deflection / max static one [-]."""
        return self.max_deflection / self.static_deflection

    @checked()
    def deck_acceleration(self, points: int = 101) -> tuple[float, float, float]:
        """The largest |acceleration| of the deck anywhere on the span [m/s^2], where [m] and when
        [s] (over ``points`` positions, from the modal accelerations at the output points)."""
        x = np.linspace(0.0, self.span.L, points)
        acc = np.abs(np.sin(np.outer(x, self.span.wavenumbers(self.N))) @ self.signals["Tdd"].T)
        i, k = np.unravel_index(int(np.argmax(acc)), acc.shape)
        return float(acc[i, k]), float(x[i]), float(self.t[k])

    @checked()
    def vehicle_summary(self, j: int) -> dict[str, Any]:
        """Body acceleration RMS and peak over the time on the span, least contact force, switches."""
        mask = self.on_span(j)
        acc = self.signals["body_acc"][mask, j]
        acc = acc - np.mean(acc) if acc.size else acc
        R = self.signals["R"][:, self.contact_columns(j)]
        lifts = [e.t for e in self.switches(j) if e.name == "lift-off"]
        return {
            "kind": self.kinds[j],
            "body_acc_rms": float(np.sqrt(np.mean(acc**2))) if acc.size else math.nan,
            "body_acc_peak": float(np.max(np.abs(acc))) if acc.size else math.nan,
            "min_contact_force": float(np.min(R)),
            "weight": self.traffic.passages[j].vehicle.weight(self.g),
            "lift_offs": len(lifts),
            "first_lift_off": lifts[0] if lifts else None,
            **self.traffic.passages[j].vehicle.crossing_summary(self, j),
        }

    def summary(self) -> dict[str, Any]:
        """The figures the ``bridge`` command prints."""
        return {
            "max_midspan_deflection": self.max_deflection,
            "static_midspan_deflection": self.static_deflection,
            "amplification": self.amplification,
            "max_midspan_acceleration": float(np.max(np.abs(self.signals["acc_mid"]))),
            **dict(zip(("max_deck_acceleration", "max_deck_acceleration_x", "max_deck_acceleration_t"), self.deck_acceleration())),
            "vehicles": [self.vehicle_summary(j) for j in range(len(self.kinds))],
            "events": [e.as_dict() for e in self.events],
        }


@checked()
def assemble_crossing(problem: Any, signals: Any, *, t: np.ndarray, t_road: np.ndarray, X: np.ndarray, s: np.ndarray, u: np.ndarray,
                      cumulative: np.ndarray, base: np.ndarray, params: tuple[Span, float], scenario: Traffic, solver: Any,
                      events: list[Event], stats: dict[str, Any]) -> CrossingResult:  # fmt: skip
    """A :class:`CrossingResult` from a run's output points, every signal evaluated.

    Raises
    ------
    SolverError
        If any state or signal is not finite.
    """
    span, g = params
    # A switch names its contact point's vehicle (and the point, where the vehicle has several).
    events = [problem.named(e) for e in events]
    values = signals(t_road[None, :], X.T, s.T, u[None, :], base)
    named = {name: np.asarray(v).T for name, v in zip(CROSSING_SIGNALS, values)}
    out = {name: (named[name] if name in VEHICLE_SIGNALS or name == "Tdd" else named[name].ravel()) for name in CROSSING_SIGNALS}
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
    )  # fmt: skip
