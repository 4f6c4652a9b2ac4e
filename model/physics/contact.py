"""The contact state and the contact laws that switch it.

The contact state s of Eq. (3) is a :class:`ContactState`: ``CONTACT`` (s = 1) or ``FLIGHT``
(s = 0). A contact law is a small strategy object that gives, for the hybrid simulator, a guard
for each state that is **positive while the state holds** (the state switches when its guard falls
through zero) and, for optimal control, a smooth switch s_eps(x) that tends to the law as its
width eps -> 0. With Q = k2 dz + c2 dz' (the tyre's spring-damper force, Eq. 2):

========== ======================== ================================================== =====================================
law        contact ends (lift-off)  flight ends (touch-down)                           smooth switch s_eps
========== ======================== ================================================== =====================================
unilateral Q falls to 0             the wheel touches and presses: dz > 0 and Q > 0    sigma(Q / eps) sigma(k2 dz / eps)
paper      Q falls to 0             Q > 0 again (section 3.5, step 10), even if dz < 0 sigma(Q / eps)
bonded     never (s = 1)            -                                                  1
========== ======================== ================================================== =====================================

sigma is the logistic function. Neither switching law needs a memory of the state: under the
unilateral law, in contact dz > 0 whenever Q > 0, so s = [Q > 0][dz > 0]; under the paper's rule
s = [Q > 0]. That is what makes a smooth switch of the state possible.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca

from wheelhop.model.arguments import checked
from wheelhop.model.physics.equations import QuarterCarModel
from wheelhop.model.registry import Registry

#: A contact state carried as a floating-point CasADi state drifts by ~1e-15: compare with this.
_STATE_THRESHOLD = 0.5


class ContactState(enum.IntEnum):
    """The contact state s of Eq. (3)."""

    FLIGHT = 0
    CONTACT = 1

    @classmethod
    @checked()
    def of(cls, s: float) -> ContactState:
        """The state a (possibly drifted) floating-point s stands for."""
        return cls.CONTACT if s > _STATE_THRESHOLD else cls.FLIGHT

    @property
    def label(self) -> str:
        """``"contact"`` or ``"flight"``."""
        return "contact" if self is ContactState.CONTACT else "flight"

    @property
    def flipped(self) -> ContactState:
        """The other state."""
        return ContactState.FLIGHT if self is ContactState.CONTACT else ContactState.CONTACT

    @property
    def ending(self) -> str:
        """Name of the switch that ends this state: ``"lift-off"`` or ``"touch-down"``."""
        return "lift-off" if self is ContactState.CONTACT else "touch-down"


def _logistic(z: ca.SX) -> ca.SX:
    """sigma(z) = (1 + tanh(z / 2)) / 2: no overflow for any z, nor in its derivative."""
    return 0.5 * (1.0 + ca.tanh(0.5 * z))


@dataclass(frozen=True)
class ContactLaw:
    """How the contact state switches (see the module docstring). Compared by name."""

    name: ClassVar[str] = "law"
    description: ClassVar[str] = ""
    switching: ClassVar[bool] = True

    def guard(self, model: QuarterCarModel, s: ca.SX | None = None) -> ca.SX:
        """Guard, positive while the state ``s`` holds (``s`` defaults to ``model.s``) [N]."""
        s = model.s if s is None else s
        if not self.switching:
            return ca.SX(1.0)
        return ca.if_else(s > _STATE_THRESHOLD, self.contact_guard(model), self.flight_guard(model))

    def contact_guard(self, model: QuarterCarModel) -> ca.SX:
        """Positive while contact holds: the tyre's spring-damper force Q [N]."""
        return model.Q_if_contact

    def flight_guard(self, model: QuarterCarModel) -> ca.SX:
        """Positive while flight holds [N]."""
        raise NotImplementedError

    def smooth_state(self, model: QuarterCarModel, eps: ca.SX) -> ca.SX:
        """A smooth s_eps(x) in (0, 1) that tends to this law's state as eps [N] -> 0."""
        raise NotImplementedError


@dataclass(frozen=True)
class Unilateral(ContactLaw):
    """Lift-off at Q = 0; touch-down when the wheel touches and presses (dz > 0 and Q > 0)."""

    name: ClassVar[str] = "unilateral"
    description: ClassVar[str] = "lift-off at Q = 0; touch-down when dz > 0 and Q > 0"

    def flight_guard(self, model: QuarterCarModel) -> ca.SX:
        # -k2 dz rather than -dz so that both branches are forces [N] and share one tolerance.
        return ca.fmax(-model.par["k2"] * model.dz, -model.Q_if_contact)

    def smooth_state(self, model: QuarterCarModel, eps: ca.SX) -> ca.SX:
        return _logistic(model.Q_if_contact / eps) * _logistic(model.par["k2"] * model.dz / eps)


@dataclass(frozen=True)
class PaperRule(ContactLaw):
    """Lift-off at Q = 0; touch-down when Q > 0 again (the paper's section 3.5, step 10)."""

    name: ClassVar[str] = "paper"
    description: ClassVar[str] = "lift-off at Q = 0; touch-down when Q > 0 (the paper's step 10)"

    def flight_guard(self, model: QuarterCarModel) -> ca.SX:
        return -model.Q_if_contact

    def smooth_state(self, model: QuarterCarModel, eps: ca.SX) -> ca.SX:
        return _logistic(model.Q_if_contact / eps)


@dataclass(frozen=True)
class Bonded(ContactLaw):
    """s = 1 throughout: the wheel never leaves the road (the paper's "NO" case)."""

    name: ClassVar[str] = "bonded"
    description: ClassVar[str] = "s = 1 throughout (the paper's 'NO' case)"
    switching: ClassVar[bool] = False

    def smooth_state(self, model: QuarterCarModel, eps: ca.SX) -> ca.SX:
        return ca.SX(1.0)


#: The contact laws by name (law instances).
CONTACT_LAWS: Registry[ContactLaw] = Registry("contact law", "contact_law")
for _law in (Unilateral(), PaperRule(), Bonded()):
    CONTACT_LAWS.add(_law.name, _law)
del _law


@checked()
def contact_law(law: str | ContactLaw) -> ContactLaw:
    """The :class:`ContactLaw` called ``law`` in :data:`CONTACT_LAWS` (a law object is returned as
    it is)."""
    return law if isinstance(law, ContactLaw) else CONTACT_LAWS[law]
