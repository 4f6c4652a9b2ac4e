"""A vehicle with axles: a rigid sprung body in bounce and pitch over any number of axles (SI units).

The body (mass ``mass``, pitch inertia ``pitch_inertia`` about its centre of gravity) rests on
axles at signed positions a_i from the centre of gravity (forward positive, front first). Each
axle has an unsprung mass m_i, a suspension (k_s,i, c_s,i) between the body and the axle and a
tyre (k_t,i, c_t,i, radius r0_i, width bL_i) between the axle and the road, with its own patch
(by the structure's pressure law), contact state and guard, exactly as the quarter car's tyre.

Displacements are down positive (as the quarter car's u1, u2), the pitch theta nose down
positive, so the body above axle i moves by z + a_i theta. With S_i = k_s,i (z + a_i theta - u_i)
+ c_s,i (z' + a_i theta' - u_i') + F_i (F_i an actuator's force between the body and the axle,
positive pushing them apart: the crossing model's input u at the axle's contact point) and the tyre
force R_i (s_i (k_t,i dz_i + c_t,i dz_i')):

    M z''      = M g - sum S_i
    J theta''  = - sum a_i S_i
    m_i u_i''  = m_i g + S_i - R_i.

With one axle at a = 0 this is the quarter car (the pitch stays at rest). One vehicle kind,
``"axles"`` in :data:`~wheelhop.model.physics.vehicles.VEHICLES`, serves every axle count: the
count is the vehicle's :attr:`~AxleVehicle.shape`, ``(n,)``, part of the model's structure (one
contact state each), so the model is built once per count; :func:`axle_vehicle` (or
:meth:`AxleVehicle.of`) builds a vehicle of the class of its count (:meth:`AxleVehicle.of_shape`).
The reference point of a crossing (the passage's position) is the front axle: axle i runs
a_1 - a_i behind it.

Examples
--------
>>> from wheelhop.model.physics.axles import Axle, axle_vehicle
>>> car = axle_vehicle(mass=1200.0, pitch_inertia=1500.0, axles=(Axle(position=1.2), Axle(position=-1.5)))
>>> car.shape, [round(W) for W, _ in car.static_loads(9.81)]
((2,), [11445, 10137])
"""

from __future__ import annotations

import math
import types
from dataclasses import dataclass, field
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import FINITE, NONNEGATIVE, Checked, quantity
from wheelhop.model.physics.pressure import patch_length_squared
from wheelhop.model.physics.vehicle_kind import ContactOutput, ContactPoint, CrossingVehicle, DeckPoint, StaticDeck, VehicleBlock

#: The most axles of one vehicle (each count is its own structure).
MAX_AXLES = 9
#: An axle's values, in the order of its entries in the model's ``base``.
AXLE_VALUES = ("position", "mass", "k_suspension", "c_suspension", "k_tyre", "c_tyre", "r0")
#: The body's values.
BODY_VALUES = ("mass", "pitch_inertia")


@dataclass(frozen=True)
class Axle(Checked):
    """One axle: its position, unsprung mass, suspension and tyre."""

    position: float = quantity(0.0, "m", "position from the body's centre of gravity, forward positive", FINITE)
    mass: float = quantity(500.0, "kg", "unsprung (axle) mass")
    k_suspension: float = quantity(246_000.0, "N/m", "suspension stiffness")
    c_suspension: float = quantity(1500.0, "N s/m", "suspension damping", NONNEGATIVE)
    k_tyre: float = quantity(800_000.0, "N/m", "tyre stiffness")
    c_tyre: float = quantity(62_000.0, "N s/m", "tyre damping", NONNEGATIVE)
    r0: float = quantity(0.45, "m", "unloaded tyre radius")
    bL: float = quantity(0.25, "m", "tyre (load) width")


def _flat_names(n: int) -> tuple[str, ...]:
    return BODY_VALUES + tuple(f"{v}_{i}" for i in range(n) for v in AXLE_VALUES)


def _state_names(n: int, bodies: tuple[str, ...] = ("z", "theta")) -> tuple[str, ...]:
    pos = bodies + tuple(f"u_{i}" for i in range(n))
    return pos + tuple("d" + p for p in pos)


class BodiesOnAxles(CrossingVehicle):
    """What a vehicle of rigid bodies on axles shares (a mixin of a checked dataclass): its
    generalised body coordinates q (n_q of them, first the state names of :attr:`body_states`),
    given by :meth:`bodies` from its values, symbols or numbers alike:

    - the body mass matrix M_q (a vector: diagonal), the generalised weight per g, G (so the
      bodies' potential is -g G.q), and for each axle the row C_i: the body above axle i moves by
      C_i.q (down positive).

    Then with S_i = k_s,i (C_i.q - u_i) + c_s,i (C_i.q' - u_i') and the tyre force R_i:
    M_q q'' = g G - sum S_i C_i and m_i u_i'' = m_i g + S_i - R_i."""

    body_states: ClassVar[tuple[str, ...]] = ("z", "theta")
    n_axles: ClassVar[int] = 0

    @classmethod
    def bodies(cls, values: dict[str, Any]) -> tuple[list[Any], bool, list[Any], list[list[Any]]]:
        """(M_q, diagonal, G, C) from the values (see the class docstring): M_q as a flat list
        (its diagonal if ``diagonal``, else row by row)."""
        raise NotImplementedError

    def all_axles(self) -> tuple[Axle, ...]:
        """The axles, front first."""
        raise NotImplementedError

    def values(self) -> dict[str, float]:
        """The model's values of this vehicle, by name."""
        return {n: float(getattr(self, n)) for n in self.crossing_values}

    def _numeric_bodies(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        Mq, diagonal, Gv, C = self.bodies(self.values())
        nq = len(Gv)
        M = np.diag(np.array(Mq, dtype=float)) if diagonal else np.array(Mq, dtype=float).reshape(nq, nq)
        return M, np.array(Gv, dtype=float), np.array(C, dtype=float)

    def __getattr__(self, name: str) -> Any:
        """The model's flat value names: ``position_0`` is the front axle's position, ..."""
        value, _, index = name.rpartition("_")
        if value in AXLE_VALUES and index.isdigit():
            axles = self.all_axles()
            if int(index) < len(axles):
                return getattr(axles[int(index)], value)
        raise AttributeError(name)

    @classmethod
    def crossing_block(cls, values: dict[str, ca.SX], y: ca.SX, points: list[DeckPoint], g: ca.SX) -> VehicleBlock:
        n = cls.n_axles
        Mq, diagonal, Gv, C = cls.bodies(values)
        nq = len(Gv)
        q, u = y[:nq], y[nq : nq + n]
        dq, du = y[nq + n : 2 * nq + n], y[2 * nq + n :]
        contacts, wheel_acc = [], []
        Q = [g * Gk for Gk in Gv]
        energy = -g * sum(Gk * q[k] for k, Gk in enumerate(Gv))
        energy += 0.5 * (
            sum(Mq[k] * dq[k] ** 2 for k in range(nq)) if diagonal else sum(Mq[k * nq + l] * dq[k] * dq[l] for k in range(nq) for l in range(nq))
        )
        dissipation = 0.0
        for i, p in enumerate(points):
            _, m, ks, cs, kt, ct, r0 = (values[f"{v}_{i}"] for v in AXLE_VALUES)
            above = sum(C[i][k] * q[k] for k in range(nq))
            above_rate = sum(C[i][k] * dq[k] for k in range(nq))
            stroke, rate = above - u[i], above_rate - du[i]
            S = ks * stroke + cs * rate + p.actuator
            dz = u[i] - p.wC - p.rC
            dzd = du[i] - p.deck_rate - p.rCd
            R_if = kt * dz + ct * dzd
            R = p.s * R_if
            view = types.SimpleNamespace(Q_if_contact=R_if, dz=dz, par={"k2": kt})
            contacts.append(ContactOutput(R=R, R_if=R_if, psi=p.patch(patch_length_squared(dz, r0)),
                                          guard=ca.if_else(p.s > 0.5, R_if, p.law.flight_guard(view)), dz=dz, road_power=-R * p.rCd))  # fmt: skip
            wheel_acc.append((m * g + S - R) / m)
            Q = [Qk - S * C[i][k] for k, Qk in enumerate(Q)]
            energy += 0.5 * m * du[i] ** 2 + 0.5 * ks * stroke**2 + 0.5 * p.s * kt * dz**2 - g * m * u[i]
            dissipation += cs * rate**2 + p.s * ct * dzd**2 + p.actuator * rate  # with the power the actuator takes
        if diagonal:
            qdd = [Qk / Mk for Qk, Mk in zip(Q, Mq)]
        else:
            sol = ca.solve(ca.reshape(ca.vertcat(*Mq), nq, nq).T, ca.vertcat(*Q))
            qdd = [sol[k] for k in range(nq)]
        ydot = ca.vertcat(dq, du, *qdd, *wheel_acc)
        return VehicleBlock(ydot=ydot, contacts=contacts, body=qdd[0], axle=wheel_acc[0], energy=energy, dissipation=dissipation)

    @classmethod
    def patch_reach(cls, values: dict[str, Any]) -> list[Any]:
        """Each axle's tyre radius r0_i: its patch is never longer than the tyre's diameter."""
        return [values[f"r0_{i}"] for i in range(cls.n_axles)]

    def _equilibrium(self, g: float, ground: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, F): the bodies' rest position and each suspension's force [m, rad; N] with the
        ground (deck + road) under axle i at ``ground[i]`` (down positive): each axle is the tyre and
        the suspension in series, F_i = k_i (C_i.q - ground_i - m_i g / k_t,i),
        k_i = k_s k_t / (k_s + k_t), and sum F_i C_i = g G (least squares: a single axle under a
        pitching body leaves the pitch free, and level)."""
        axles = self.all_axles()
        _, Gv, C = self._numeric_bodies()
        ks, kt = np.array([x.k_suspension for x in axles]), np.array([x.k_tyre for x in axles])
        k = ks * kt / (ks + kt)
        shift = ground + np.array([x.mass for x in axles]) * g / kt
        A = (C.T * k) @ C
        rhs = g * Gv + C.T @ (k * shift)
        q = np.linalg.lstsq(A, rhs, rcond=None)[0]
        return q, k * (C @ q - shift)

    def static_loads(self, g: float) -> list[tuple[float, float | None]]:
        axles = self.all_axles()
        _, F = self._equilibrium(g, np.zeros(self.n_axles))
        loads = F + np.array([x.mass for x in axles]) * g
        return [(float(W), float(patch_length_squared(W / x.k_tyre, x.r0))) for W, x in zip(loads, axles)]

    def static_state(self, g: float, deck: list[StaticDeck]) -> np.ndarray:
        axles = self.all_axles()
        ground = np.array([d.w + d.r for d in deck])
        q, F = self._equilibrium(g, ground)
        u = ground + (F + np.array([x.mass for x in axles]) * g) / np.array([x.k_tyre for x in axles])
        return np.concatenate([q, u, np.zeros(len(q) + self.n_axles)])

    @classmethod
    def symbolic_matrices(cls, values: dict[str, ca.SX], s: ca.SX, rC: ca.SX, rCd: ca.SX, g: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
        """(M, C, K, F) on a rigid road, M x'' + C x' + K x = F in x = (q, u_1..u_n), from the
        value symbols, the contact states s (n,) and the road input under each axle, rC (down
        positive, -height) and its rate rCd (n,) [kg, kg m^2; N s/m; N/m; N]."""
        n = cls.n_axles
        Mq, diagonal, Gv, Cq = cls.bodies(values)
        nq = len(Gv)
        M = ca.SX.zeros(nq + n, nq + n)
        for k in range(nq):
            for l in range(nq):
                if diagonal and k == l:
                    M[k, k] = Mq[k]
                elif not diagonal:
                    M[k, l] = Mq[k * nq + l]
        C, K = ca.SX.zeros(nq + n, nq + n), ca.SX.zeros(nq + n, nq + n)
        F = ca.vertcat(*[g * Gk for Gk in Gv], ca.SX.zeros(n))
        for i in range(n):
            _, m, ks, cs, kt, ct, _ = (values[f"{v}_{i}"] for v in AXLE_VALUES)
            M[nq + i, nq + i] = m
            e = ca.vertcat(*Cq[i], ca.SX.zeros(n))
            e[nq + i] = -1.0  # the suspension's stroke e.x
            C += cs * ca.mtimes(e, e.T)
            K += ks * ca.mtimes(e, e.T)
            C[nq + i, nq + i] += s[i] * ct
            K[nq + i, nq + i] += s[i] * kt
            F[nq + i] = m * g + s[i] * (kt * rC[i] + ct * rCd[i])
        return M, C, K, F

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M, C, K) on a rigid road, every tyre in contact, in the coordinates (q, u_1..u_n)
        [kg, kg m^2; N s/m; N/m] (:meth:`symbolic_matrices` at this vehicle's values)."""
        n = self.n_axles
        values = {k: ca.SX(v) for k, v in self.values().items()}
        M, C, K, _ = self.symbolic_matrices(values, ca.SX.ones(n), ca.SX.zeros(n), ca.SX.zeros(n), ca.SX(9.81))
        return tuple(np.array(ca.evalf(A)) for A in (M, C, K))  # type: ignore[return-value]

    def accelerations(self, y: np.ndarray, g: float = 9.81) -> np.ndarray:
        """The bodies' q'' [m/s^2, rad/s^2] at states ``y`` (n, states) of this vehicle."""
        axles = self.all_axles()
        Mq, Gv, C = self._numeric_bodies()
        nq, n = len(Gv), self.n_axles
        y = np.atleast_2d(y)
        ks, cs = np.array([x.k_suspension for x in axles]), np.array([x.c_suspension for x in axles])
        S = ks * (y[:, :nq] @ C.T - y[:, nq : nq + n]) + cs * (y[:, nq + n : 2 * nq + n] @ C.T - y[:, 2 * nq + n :])
        return np.linalg.solve(Mq, (g * Gv[:, None] - C.T @ S.T)).T

    def pitch_acceleration(self, y: np.ndarray) -> np.ndarray:
        """theta'' of the (first) body [rad/s^2] at states ``y`` (n, states) of this vehicle."""
        return self.accelerations(y)[:, 1]

    def crossing_summary(self, result: Any, j: int) -> dict[str, Any]:
        """``pitch_acc_rms`` [rad/s^2] (over the time on the span, its mean removed, as the body's
        acceleration) and ``axles``, front first: ``Q_rms`` (RMS tyre force over the window, the
        static load included) and ``Q_min`` [N], ``t_lc`` (time in flight) [s], ``lift_offs`` and
        ``first_lift_off`` [s]."""
        o = 2 * result.N + sum(len(p.vehicle.crossing_states) for p in result.traffic.passages[:j])
        y = result.x[:, o : o + len(self.crossing_states)]
        mask = result.on_span(j)
        pitch = self.pitch_acceleration(y[mask]) if mask.any() else np.zeros(0)
        pitch = pitch - np.mean(pitch) if pitch.size else pitch
        t = result.t
        duration = t[-1] - t[0]
        axles = []
        for c, point in zip(result.contact_columns(j), self.contact_points):
            R = result.signals["R"][:, c]
            own = [e for e in result.switches(j) if e.contact in (point.name, None)]
            lifts = [e.t for e in own if e.name == "lift-off"]
            lands = [e.t for e in own if e.name == "touch-down"]
            flight = sum(end - start for start, end in zip(lifts, lands + [t[-1]] * (len(lifts) - len(lands))))
            axles.append({"name": point.name, "Q_rms": float(np.sqrt(np.trapezoid(R * R, t) / duration)), "Q_min": float(np.min(R)),
                          "t_lc": float(flight), "lift_offs": len(lifts), "first_lift_off": float(lifts[0]) if lifts else None})  # fmt: skip
        return {"pitch_acc_rms": float(np.sqrt(np.mean(pitch**2))) if pitch.size else math.nan, "axles": axles}

    def natural_frequencies(self) -> list[float]:
        M, _, K = self.matrices()
        w2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
        return sorted(float(math.sqrt(max(v, 0.0)) / (2.0 * math.pi)) for v in w2)


@dataclass(frozen=True)
class AxleVehicle(Checked, BodiesOnAxles):
    """A rigid body in bounce and pitch over axles (see the module docstring).

    Build one with :func:`axle_vehicle` / :meth:`of`: the class is the one of its axle count
    (``AxleVehicle2`` for two axles), the kind ``"axles"`` and the shape ``(2,)``.

    Parameters
    ----------
    mass : float
        Sprung (body) mass [kg].
    pitch_inertia : float
        Pitch inertia of the body about its centre of gravity [kg m^2].
    axles : tuple of Axle
        Front first (positions strictly decreasing).
    """

    mass: float = quantity(3000.0, "kg", "sprung (body) mass")
    pitch_inertia: float = quantity(5467.5, "kg m^2", "pitch inertia of the body about its centre of gravity")
    axles: tuple[Axle, ...] = field(default=())

    def __post_init__(self) -> None:
        super().__post_init__()
        if type(self).n_axles == 0:
            raise ParameterError("axles", self.axles, "build a vehicle with axles with axle_vehicle(...) or AxleVehicle.of(...)")
        if not isinstance(self.axles, tuple) or not all(isinstance(a, Axle) for a in self.axles):
            raise ParameterError("axles", self.axles, "must be a tuple of Axle")
        if len(self.axles) != self.n_axles:
            raise ParameterError("axles", len(self.axles), f"must be {self.n_axles} axles for {type(self).__name__}")
        check_axles(self, "axles", self.axles)

    @classmethod
    def of(cls, mass: float = 3000.0, pitch_inertia: float = 5467.5, axles: tuple[Axle, ...] = ()) -> AxleVehicle:
        """The vehicle of the class for ``len(axles)`` axles."""
        axles = tuple(axles)
        if not 1 <= len(axles) <= MAX_AXLES:
            raise ParameterError("axles", len(axles), f"must be from 1 to {MAX_AXLES} axles")
        return AXLE_CLASSES[len(axles) - 1](mass=mass, pitch_inertia=pitch_inertia, axles=axles)

    def all_axles(self) -> tuple[Axle, ...]:
        return self.__dict__.get("axles", ())

    @property
    def shape(self) -> tuple[int, ...]:
        """``(n,)``: the number of axles."""
        return (self.n_axles,)

    @classmethod
    def of_shape(cls, shape: tuple[int, ...]) -> type[AxleVehicle]:
        """The class of ``(n,)`` axles, 1 <= n <= :data:`MAX_AXLES`."""
        if not (isinstance(shape, tuple) and len(shape) == 1 and isinstance(shape[0], int) and 1 <= shape[0] <= MAX_AXLES):
            raise ParameterError("shapes", shape, f"must be (n,), the number of axles, 1 <= n <= {MAX_AXLES}, for a vehicle with axles")
        return AXLE_CLASSES[shape[0] - 1]

    @classmethod
    def kind_class(cls) -> type[AxleVehicle]:
        return AxleVehicle

    @classmethod
    def bodies(cls, values: dict[str, Any]) -> tuple[list[Any], bool, list[Any], list[list[Any]]]:
        """One body: M_q = diag(M, J), G = (M, 0), C_i = (1, a_i)."""
        M = values["mass"]
        return [M, values["pitch_inertia"]], True, [M, 0.0 * M], [[1.0, values[f"position_{i}"]] for i in range(cls.n_axles)]

    # -- the protocol --------------------------------------------------------------------------------

    @classmethod
    def contact_offsets(cls, values: dict[str, Any]) -> list[Any]:
        """Axle i runs a_1 - a_i behind the front axle (the reference point)."""
        return [0.0] + [values["position_0"] - values[f"position_{i}"] for i in range(1, cls.n_axles)]

    def reference_ahead(self) -> float:
        """The front axle's position a_1 [m]: fixed at mid-span, axle i loads the beam at L/2 + a_i."""
        return self.axles[0].position


@checked()
def check_axles(vehicle: BodiesOnAxles, name: str, axles: tuple[Axle, ...], g: float = 9.81) -> None:
    """Positions strictly decreasing (front first), and each tyre's static deflection below its
    radius."""
    positions = [a.position for a in axles]
    if any(b >= a for a, b in zip(positions, positions[1:])):
        raise ParameterError(name, positions, "positions must be strictly decreasing (front first)")
    for i, ((W, _), a) in enumerate(zip(vehicle.static_loads(g), vehicle.all_axles())):
        if not W / a.k_tyre < a.r0:
            raise ParameterError(f"axles[{i}].k_tyre", a.k_tyre, f"static tyre deflection must be < r0 = {a.r0} m")


def _axle_class(n: int) -> type[AxleVehicle]:
    attrs = {
        "n_axles": n,
        "crossing_values": _flat_names(n),
        "crossing_states": _state_names(n),
        "contact_points": tuple(ContactPoint(f"axle {i + 1}", switching=True) for i in range(n)),
        "__doc__": f"A vehicle with {n} axle{'s' if n > 1 else ''} (:class:`AxleVehicle`).",
        "__module__": __name__,
    }
    cls = type(f"AxleVehicle{n}", (AxleVehicle,), attrs)
    cls.__qualname__ = cls.__name__
    return cls


#: The classes of 1..MAX_AXLES axles (the structures of the shapes (1,) .. (MAX_AXLES,)).
AXLE_CLASSES: tuple[type[AxleVehicle], ...] = tuple(_axle_class(n) for n in range(1, MAX_AXLES + 1))
#: The kind's name in VEHICLES (one for every axle count).
AXLE_KINDS: tuple[str, ...] = ("axles",)
# Module-level names, so that the classes pickle (the sweep's workers).
AxleVehicle1, AxleVehicle2, AxleVehicle3, AxleVehicle4, AxleVehicle5, AxleVehicle6, AxleVehicle7, AxleVehicle8, AxleVehicle9 = AXLE_CLASSES


@checked()
def axle_vehicle(mass: float = 3000.0, pitch_inertia: float = 5467.5, axles: tuple[Axle, ...] = ()) -> AxleVehicle:
    """A vehicle with axles (:meth:`AxleVehicle.of`)."""
    return AxleVehicle.of(mass=mass, pitch_inertia=pitch_inertia, axles=axles)
