"""Events of a hybrid simulation.

Every event has a declared kind (as PyBaMM's events do):

- ``SWITCH``: the contact state flips (lift-off or touch-down); located by root finding on the
  contact law's guard (:mod:`wheelhop.model.physics.contact`).
- ``DISCONTINUITY``: a known instant where an input has a kink (bump entry and exit, an actuator
  sample); the integrator stops and restarts there.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass


class EventKind(enum.Enum):
    """What an event does to the integration."""

    SWITCH = "switch"
    DISCONTINUITY = "discontinuity"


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
    vehicle : int or None
        Which vehicle's contact switched, where a run has several (None otherwise).
    contact : str or None
        Which of the vehicle's contact points switched, where it has several (None otherwise).
    """

    t: float
    kind: EventKind
    name: str
    vehicle: int | None = None
    contact: str | None = None

    def as_dict(self) -> dict[str, object]:
        """``{"t": ..., "kind": ...}`` with the switch name as the kind (and ``"vehicle"`` where a
        run has several), for JSON output."""
        out: dict[str, object] = {"t": float(self.t), "kind": self.name}
        if self.vehicle is not None:
            out["vehicle"] = self.vehicle
        if self.contact is not None:
            out["contact"] = self.contact
        return out
