"""The protocol of a vehicle kind on a span: what the crossing model asks of each vehicle.

A vehicle kind is a frozen checked dataclass of its physical values (SI units) that subclasses
:class:`CrossingVehicle` and is registered in :data:`~wheelhop.model.physics.vehicles.VEHICLES`.
It declares

- :attr:`~CrossingVehicle.crossing_values`: the fields that enter the symbolic model (``base``);
- :attr:`~CrossingVehicle.crossing_states`: its states, in order;
- :attr:`~CrossingVehicle.contact_points`: one :class:`ContactPoint` or several (axles), each
  with its own contact state, and :meth:`~CrossingVehicle.contact_offsets`, their distances
  behind the vehicle's reference point (the passage's position) from its values;

and gives

- :meth:`~CrossingVehicle.crossing_block` (a class method: the model is built per structure, the
  values are symbols): from its value symbols, its state symbols and one :class:`DeckPoint` per
  contact point, a :class:`VehicleBlock`: its state derivative, a :class:`ContactOutput` per point
  (contact force, its shape on the modes, guard, ...), its body and axle accelerations, energy and
  dissipation;
- :meth:`~CrossingVehicle.weight`, :meth:`~CrossingVehicle.static_loads` (weight and patch per
  point), :meth:`~CrossingVehicle.static_state` (at rest on the deflected deck) and
  :meth:`~CrossingVehicle.natural_frequencies` (on a rigid road).

A contact point whose mass rides the deck (``riding``: a moving mass) has a contact force that
depends on the deck's acceleration under it, ``DeckPoint.acc``, affinely: the model couples that
inertia into the modes and, at a landing, resolves the plastic impact of all riding points in
contact (:meth:`~wheelhop.model.solvers.crossing.CrossingProblem.reset`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from wheelhop.model.errors import ParameterError


@dataclass(frozen=True)
class ContactPoint:
    """One contact of a vehicle with the deck.

    Parameters
    ----------
    name : str
        Its name in events and reports (``"wheel"``, ``"front axle"``).
    switching : bool
        Whether its contact can be lost (under a switching contact law).
    riding : tuple of str, optional
        For a mass that rides the deck in contact: the names of its position and velocity states
        and of its mass value, ``(z, dz, m)``. In contact those states follow the deck; a landing
        is a perfectly plastic impact.
    """

    name: str = "contact"
    switching: bool = False
    riding: tuple[str, str, str] | None = None


@dataclass
class DeckPoint:
    """What the model gives a vehicle at one contact point (CasADi expressions).

    Attributes
    ----------
    x, v : position [m] and speed [m/s] of the point.
    phi, dphi, ddphi : (N,) the modes, their slopes and curvatures there (0 off the span).
    wC, wt, wx : the deck's deflection [m], velocity [m/s] and slope [-] there.
    rC, rCd : the road input -height [m] and its rate [m/s].
    s : the point's contact state (1 contact, 0 flight).
    acc : a symbol standing for the deck's acceleration following the point [m/s^2]; a riding
        point's contact force may depend on it (affinely).
    law : the switching contact law (:class:`~wheelhop.model.physics.contact.ContactLaw`).
    patch : ``psi = patch(dC2)``: the modal shape (N,) of a tyre patch of squared length dC2
        [m^2] centred at x, by the structure's pressure law.
    actuator : the force of an actuator at the point [N], between the vehicle's body and the
        point's axle, positive pushing them apart (as the quarter car's u); a kind without
        actuators ignores it.
    """

    x: ca.SX
    v: ca.SX
    phi: ca.SX
    dphi: ca.SX
    ddphi: ca.SX
    wC: ca.SX
    wt: ca.SX
    wx: ca.SX
    rC: ca.SX
    rCd: ca.SX
    s: ca.SX
    acc: ca.SX
    law: Any
    patch: Callable[[ca.SX], ca.SX]
    actuator: Any = 0.0

    @property
    def deck_rate(self) -> ca.SX:
        """The deck's vertical velocity following the point, w_t + v w_x [m/s]."""
        return self.wt + self.v * self.wx


@dataclass
class ContactOutput:
    """A vehicle's contact at one point.

    Attributes
    ----------
    R : contact force on the deck, down positive [N] (s R_if).
    R_if : the force if in contact [N].
    psi : (N,) the force's shape on the modes (``phi`` for a point load).
    guard : positive while the contact state holds [N].
    dz : the contact's deflection (tyre, spring, or gap) [m].
    road_power : the power the road input takes, -R r_C' [W] (0 if the contact reads no road).
    """

    R: ca.SX
    R_if: ca.SX
    psi: ca.SX
    guard: ca.SX
    dz: ca.SX
    road_power: ca.SX


@dataclass
class VehicleBlock:
    """The symbolic block of one vehicle: ``ydot`` (its state derivative), ``contacts`` (one
    :class:`ContactOutput` per contact point), ``body`` and ``axle`` accelerations [m/s^2, down
    positive], ``energy`` (kinetic, elastic, gravity) [J] and ``dissipation`` [W]."""

    ydot: ca.SX
    contacts: list[ContactOutput]
    body: ca.SX
    axle: ca.SX
    energy: ca.SX
    dissipation: ca.SX


@dataclass(frozen=True)
class StaticDeck:
    """The deck under a contact point at rest: deflection w [m], road input r [m] and the deck's
    vertical velocity following the point, v w_x [m/s]."""

    w: float
    r: float
    rate: float


class CrossingVehicle:
    """The protocol of a vehicle kind (see the module docstring); a mixin of a frozen checked
    dataclass."""

    crossing_values: ClassVar[tuple[str, ...]] = ()
    crossing_states: ClassVar[tuple[str, ...]] = ()
    contact_points: ClassVar[tuple[ContactPoint, ...]] = (ContactPoint(),)

    @property
    def shape(self) -> tuple[int, ...]:
        """What fixes this vehicle's model beyond its kind, hashable (the number of axles of each
        body of a vehicle with axles); () for a kind of one structure. The crossing structure is
        keyed by the vehicles' kinds and shapes (:class:`~wheelhop.model.physics.crossing.CrossingStructure`)."""
        return ()

    @classmethod
    def of_shape(cls, shape: tuple[int, ...]) -> type[CrossingVehicle]:
        """The class whose model (values, states, contact points, block) is that of vehicles of
        this kind and shape: for a kind of one structure, the kind itself (shape ())."""
        if shape != ():
            raise ParameterError("shapes", shape, f"must be () for {cls.__name__}: a kind of one structure")
        return cls

    @classmethod
    def kind_class(cls) -> type[CrossingVehicle]:
        """The class registered as this vehicle's kind (itself, or the kind whose shape it is)."""
        return cls

    @classmethod
    def crossing_block(cls, values: dict[str, ca.SX], y: ca.SX, points: list[DeckPoint], g: ca.SX) -> VehicleBlock:
        """The vehicle's symbolic block from its value symbols, its states ``y`` and its contact
        points on the deck."""
        raise NotImplementedError

    @classmethod
    def contact_offsets(cls, values: dict[str, Any]) -> list[Any]:
        """Each contact point's distance behind the reference point [m], >= 0, from the values
        (symbols in the model, numbers for the run's times and positions: plain arithmetic
        serves both). Default: all at the reference point."""
        return [0.0] * len(cls.contact_points)

    @classmethod
    def patch_reach(cls, values: dict[str, Any]) -> list[Any]:
        """How far each contact point's patch (``DeckPoint.patch``) can reach from its centre [m],
        from the values (symbols in the model): a bound, whatever the tyre's deflection (a tyre's
        patch of Eq. (1) is never longer than its diameter: its radius r0). Only while a patch
        within this reach of a span end can straddle it does the model compute its clipped form.
        Default: unbounded (the clipped form throughout)."""
        return [math.inf] * len(cls.contact_points)

    def offsets(self) -> list[float]:
        """:meth:`contact_offsets` of this vehicle's values [m]."""
        return [float(d) for d in self.contact_offsets({n: getattr(self, n) for n in self.crossing_values})]

    def reference_ahead(self) -> float:
        """How far the reference point (the first contact point) is ahead of the vehicle's centre
        of gravity [m]: a vehicle fixed at mid-span has its centre of gravity there. Default 0."""
        return 0.0

    def weight(self, g: float) -> float:
        """The static load the vehicle puts on the deck [N]."""
        return sum(W for W, _ in self.static_loads(g))

    def static_loads(self, g: float) -> list[tuple[float, float | None]]:
        """Per contact point: its static load [N] and its patch's squared length [m^2] (None:
        a point load)."""
        raise NotImplementedError

    def static_state(self, g: float, deck: list[StaticDeck]) -> np.ndarray:
        """The vehicle's states at rest on the deck (one :class:`StaticDeck` per point)."""
        return np.zeros(len(self.crossing_states))

    def natural_frequencies(self) -> list[float]:
        """Its own frequencies on a rigid road [Hz], lowest first."""
        return []

    def crossing_summary(self, result: Any, j: int) -> dict[str, Any]:
        """What the kind adds to the summary of vehicle ``j`` of a crossing result (a
        :class:`~wheelhop.model.solvers.crossing_result.CrossingResult`). Default: nothing."""
        return {}
