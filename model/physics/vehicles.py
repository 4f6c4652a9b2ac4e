"""The vehicles of the crossing model, and how each one travels (SI units).

Every vehicle kind is a frozen dataclass of its physical values implementing the protocol of
:mod:`wheelhop.model.physics.vehicle_kind`, registered in :data:`VEHICLES` by the name the CLI and
the bridge files use. The built-in ones:

- :class:`~wheelhop.model.physics.parameters.Vehicle`, the paper's quarter car (body, wheel,
  suspension, tyre with a growing contact patch and any of the four pressure laws);
- :class:`SprungMass`, one mass on a spring and damper whose foot rides the deck (the vehicle of
  Yang, Lin & Yau 2004 and of drive-by monitoring); the foot never leaves the deck;
- :class:`MovingForce`, a constant force (Frýba's moving load);
- :class:`MovingMass`, a mass resting on the deck with unilateral contact: while in contact it
  follows the deck, with the inertia m (w_tt + 2 V w_xt + V^2 w_xx) at its position; in flight it
  falls freely, and it lands in a perfectly plastic impact.

A :class:`Passage` says where a vehicle is: crossing the span forward (entering at x = 0 at its
entry time) or backward (entering at x = L), or ``fixed`` at mid-span with the road driven beneath
it at its speed (the paper's reading).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import NONNEGATIVE, Checked, choice, quantity
from wheelhop.model.physics.articulated import ARTICULATED_KINDS
from wheelhop.model.physics.axles import AXLE_KINDS, AxleVehicle
from wheelhop.model.physics.parameters import Vehicle
from wheelhop.model.physics.vehicle_kind import ContactOutput, ContactPoint, CrossingVehicle, DeckPoint, StaticDeck, VehicleBlock
from wheelhop.model.registry import Registry

#: The vehicle kinds by name (their value classes, each a :class:`CrossingVehicle`).
VEHICLES: Registry[type] = Registry("vehicle", "vehicle")

#: The gap of a flying mass enters its guard as a force: its weight per this distance [m].
#: (R_if of a flying mass is the force it would need to follow the deck: m (g - a_deck).)
GAP_SCALE = 1e-3


@dataclass(frozen=True)
class SprungMass(Checked, CrossingVehicle):
    """One mass on a spring and a damper; its foot follows the deck (and the road on it) under every
    contact law: it is bonded (its point cannot lose contact), so its contact force goes negative
    where the deck pulls it (docs/guide/bridges.rst; lift-off needs a quarter car or a mass)."""

    m: float = quantity(5750.0, "kg", "sprung mass")
    k: float = quantity(1_595_000.0, "N/m", "suspension stiffness")
    c: float = quantity(0.0, "N s/m", "suspension damping", NONNEGATIVE)

    crossing_values: ClassVar[tuple[str, ...]] = ("m", "k", "c")
    crossing_states: ClassVar[tuple[str, ...]] = ("q", "dq")
    contact_points: ClassVar[tuple[ContactPoint, ...]] = (ContactPoint("foot"),)

    @classmethod
    @checked()
    def crossing_block(cls, values: dict[str, ca.SX], y: ca.SX, points: list[DeckPoint], g: ca.SX) -> VehicleBlock:
        m, k, c = values["m"], values["k"], values["c"]
        q, dq = y[0], y[1]
        p = points[0]
        foot, dfoot = p.wC + p.rC, p.deck_rate + p.rCd
        R = k * (q - foot) + c * (dq - dfoot)
        acc = g - R / m
        contact = ContactOutput(R=R, R_if=R, psi=p.phi, guard=ca.SX(1.0), dz=q - foot, road_power=-R * p.rCd)
        return VehicleBlock(ydot=ca.vertcat(dq, acc), contacts=[contact], body=acc, axle=acc,
                            energy=0.5 * m * dq**2 + 0.5 * k * (q - foot) ** 2 - m * g * q, dissipation=c * (dq - dfoot) ** 2)  # fmt: skip

    @checked()
    def static_loads(self, g: float) -> list[tuple[float, float | None]]:
        return [(self.m * g, None)]

    @checked()
    def static_state(self, g: float, deck: list[StaticDeck]) -> np.ndarray:
        return np.array([self.m * g / self.k + deck[0].w + deck[0].r, 0.0])

    def natural_frequencies(self) -> list[float]:
        return [math.sqrt(self.k / self.m) / (2.0 * math.pi)]


@dataclass(frozen=True)
class MovingForce(Checked, CrossingVehicle):
    """A constant downward force."""

    P: float = quantity(100_000.0, "N", "force")

    crossing_values: ClassVar[tuple[str, ...]] = ("P",)

    @classmethod
    @checked()
    def crossing_block(cls, values: dict[str, ca.SX], y: ca.SX, points: list[DeckPoint], g: ca.SX) -> VehicleBlock:
        p = points[0]
        R = values["P"] + 0.0 * p.s
        contact = ContactOutput(R=R, R_if=R, psi=p.phi, guard=ca.SX(1.0), dz=ca.SX(0.0), road_power=ca.SX(0.0))
        return VehicleBlock(ydot=ca.SX(0, 1), contacts=[contact], body=ca.SX(0.0), axle=ca.SX(0.0), energy=-R * p.wC, dissipation=ca.SX(0.0))

    @checked()
    def static_loads(self, g: float) -> list[tuple[float, float | None]]:
        return [(self.P, None)]


@dataclass(frozen=True)
class MovingMass(Checked, CrossingVehicle):
    """A mass on the deck, with unilateral contact.

    In contact it follows the deck (its states z, z' only carry a flight and are set at each
    switch), with the inertia m (w_tt + 2 V w_xt + V^2 w_xx) at its position; in flight it falls
    freely. Flight holds while the mass is above the deck or the deck falls away faster than g (as
    the quarter car's unilateral law: touch-down needs the gap closed and a pressing force).
    """

    m: float = quantity(10_000.0, "kg", "mass")

    crossing_values: ClassVar[tuple[str, ...]] = ("m",)
    crossing_states: ClassVar[tuple[str, ...]] = ("z", "dz")
    contact_points: ClassVar[tuple[ContactPoint, ...]] = (ContactPoint("mass", switching=True, riding=("z", "dz", "m")),)

    @classmethod
    @checked()
    def crossing_block(cls, values: dict[str, ca.SX], y: ca.SX, points: list[DeckPoint], g: ca.SX) -> VehicleBlock:
        m = values["m"]
        p = points[0]
        s = p.s
        z, dzm = y[0], y[1]
        R_if = m * (g - p.acc)
        acc = s * p.acc + (1.0 - s) * g
        gap = (p.wC - z) * m * g / GAP_SCALE
        dw = p.deck_rate
        energy = s * (0.5 * m * dw**2 - m * g * p.wC) + (1.0 - s) * (0.5 * m * dzm**2 - m * g * z)
        contact = ContactOutput(R=s * R_if, R_if=R_if, psi=p.phi, guard=ca.if_else(s > 0.5, R_if, ca.fmax(gap, -R_if)), dz=(1.0 - s) * (z - p.wC),
                                road_power=ca.SX(0.0))  # fmt: skip
        return VehicleBlock(
            ydot=ca.vertcat(s * dw + (1.0 - s) * dzm, acc), contacts=[contact], body=acc, axle=acc, energy=energy, dissipation=ca.SX(0.0)
        )

    @checked()
    def static_loads(self, g: float) -> list[tuple[float, float | None]]:
        return [(self.m * g, None)]

    @checked()
    def static_state(self, g: float, deck: list[StaticDeck]) -> np.ndarray:
        return np.array([deck[0].w, deck[0].rate])


for _name, _cls in (
    ("quarter-car", Vehicle),
    ("sprung-mass", SprungMass),
    ("force", MovingForce),
    ("mass", MovingMass),
    *zip(AXLE_KINDS, (AxleVehicle,)),
    *ARTICULATED_KINDS.items(),
):
    VEHICLES.add(_name, _cls)
del _name, _cls


@checked()
def kind_of(vehicle: object) -> str:
    """The name under which the vehicle's kind is registered in :data:`VEHICLES` (its class's
    :meth:`~wheelhop.model.physics.vehicle_kind.CrossingVehicle.kind_class`)."""
    if not isinstance(vehicle, CrossingVehicle):
        raise ParameterError(
            "vehicle", type(vehicle).__name__, f"must be a vehicle kind ({', '.join(VEHICLES)}): a CrossingVehicle registered in VEHICLES"
        )
    return VEHICLES.name_of(type(vehicle).kind_class())


PATHS = ("forward", "backward", "fixed")


@dataclass(frozen=True)
class Passage(Checked):
    """A vehicle and how it travels.

    Parameters
    ----------
    vehicle : CrossingVehicle
        A registered vehicle kind: Vehicle (the quarter car), SprungMass, MovingForce, MovingMass, ...
    V : float
        Speed [m/s].
    entry : float
        Time at which the contact point reaches the span [s] (it starts V entry before it, on the
        rigid approach).
    path : {"forward", "backward", "fixed"}
        Forward from x = 0, backward from x = L, or fixed at mid-span with the road moving beneath.
    """

    vehicle: CrossingVehicle = field(default_factory=Vehicle)
    V: float = quantity(100.0 / 3.6, "m/s", "speed", NONNEGATIVE)
    entry: float = quantity(0.0, "s", "time at which the contact point reaches the span", NONNEGATIVE)
    path: str = choice("forward", "forward from x = 0, backward from x = L, or fixed at mid-span", PATHS)

    def __post_init__(self) -> None:
        super().__post_init__()
        kind_of(self.vehicle)
        if self.path != "fixed" and not self.V > 0.0:
            raise ParameterError("V", self.V, f"must be > 0 for a {self.path} crossing")

    @property
    def kind(self) -> str:
        return kind_of(self.vehicle)

    @property
    def shape(self) -> tuple[int, ...]:
        """The vehicle's shape (:attr:`~wheelhop.model.physics.vehicle_kind.CrossingVehicle.shape`)."""
        return self.vehicle.shape

    @checked()
    def kinematics(self, L: float) -> tuple[float, float]:
        """(x0, v): the contact point is at x0 + v t [m, m/s]."""
        if self.path == "fixed":
            return 0.5 * L + self.vehicle.reference_ahead(), 0.0
        if self.path == "forward":
            return -self.V * self.entry, self.V
        return L + self.V * self.entry, -self.V

    @checked()
    def span_times(self, L: float) -> tuple[float, float] | None:
        """Times [s] at which the contact point enters and leaves the span (None if fixed)."""
        if self.path == "fixed":
            return None
        return self.entry, self.entry + L / self.V
