"""Events of the hybrid simulation and the contact laws that define them.

Every event has a declared kind (as PyBaMM's events do):

- ``SWITCH``: the contact state s flips (lift-off or touch-down); located by root finding on a guard.
- ``DISCONTINUITY``: a known instant where an input has a kink (bump entry and exit, an actuator
  sample); the integrator stops and restarts there.

A contact law gives, for each mode, a guard that is **positive while the mode holds**; the mode
switches when its guard crosses zero from above. With Q = k2 dz + c2 dz' (the tyre's
spring-damper force, Eq. 2):

========== ======================== ======================================================
law        contact ends (lift-off)  flight ends (touch-down)
========== ======================== ======================================================
unilateral Q falls to 0             the wheel touches and presses: dz > 0 and Q > 0
paper      Q falls to 0             Q > 0 again (section 3.5, step 10), even while dz < 0
bonded     never (s = 1)            -
========== ======================== ======================================================
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import casadi as ca

from wheelhop.model.equations import QuarterCarModel
from wheelhop.model.errors import ParameterError


class EventKind(enum.Enum):
    """What an event does to the integration."""

    SWITCH = "switch"
    DISCONTINUITY = "discontinuity"


#: Names of the two switch events, by the mode they end (1: contact, 0: flight).
SWITCH_NAMES = {1: "lift-off", 0: "touch-down"}


@dataclass(frozen=True)
class ContactLaw:
    """How the contact state switches.

    Attributes
    ----------
    name : str
        ``"unilateral"``, ``"paper"`` or ``"bonded"``.
    switching : bool
        False for the bonded law (s = 1 throughout: no loss of contact).
    description : str
        One line for reports.
    """

    name: str
    switching: bool
    description: str

    def guard(self, model: QuarterCarModel, s: ca.SX | None = None) -> ca.SX:
        """Guard expression, positive while the mode ``s`` holds (``s`` defaults to ``model.s``)."""
        s = model.s if s is None else s
        Q = model.tyre_force_if_contact
        if not self.switching:
            return ca.SX(1.0)
        if self.name == "paper":
            flight = -Q
        else:
            # -k2 dz rather than -dz so that both branches are forces [N] and share one tolerance.
            flight = ca.fmax(-model.par["k2"] * model.dz, -Q)
        return ca.if_else(s > 0.5, Q, flight)


CONTACT_LAWS: dict[str, ContactLaw] = {
    "unilateral": ContactLaw("unilateral", True, "lift-off at Q = 0; touch-down when dz > 0 and Q > 0"),
    "paper": ContactLaw("paper", True, "lift-off at Q = 0; touch-down when Q > 0 (the paper's step 10)"),
    "bonded": ContactLaw("bonded", False, "s = 1 throughout (the paper's 'NO' case)"),
}


def contact_law(name: str) -> ContactLaw:
    """The :class:`ContactLaw` called ``name``."""
    try:
        return CONTACT_LAWS[name]
    except KeyError:
        raise ParameterError("contact", name, f"must be one of {', '.join(CONTACT_LAWS)}") from None


@dataclass(frozen=True)
class Event:
    """An event that happened during a simulation.

    Attributes
    ----------
    t : float
        Time [s].
    kind : EventKind
        ``SWITCH`` or ``DISCONTINUITY``.
    name : str
        ``"lift-off"``, ``"touch-down"`` or the discontinuity's name (e.g. ``"road kink"``).
    """

    t: float
    kind: EventKind
    name: str

    def as_dict(self) -> dict[str, object]:
        """``{"t": ..., "kind": ...}`` with the switch name as the kind, for JSON output."""
        return {"t": self.t, "kind": self.name}
