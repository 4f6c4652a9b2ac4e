"""A plugin as a user would write it, outside the package: a road, a solver, a bridge vehicle kind
and a controller, each registered in wheelhop's registry of its kind. Installed through the entry
point group ``wheelhop.plugins`` (see tests/test_plugins.py), the CLI finds them."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from wheelhop.model.fields import NONNEGATIVE, quantity
from wheelhop.model.physics.contact import ContactState
from wheelhop.model.physics.profile import Source, _ShapeProfile, road_option
from wheelhop.model.physics.roads import ROADS
from wheelhop.model.physics.vehicles import VEHICLES, MovingForce
from wheelhop.model.solvers.base import SOLVERS
from wheelhop.model.solvers.idas import IDAS
from wheelhop.ocp.controllers.base import CONTROLLERS, SampledController

#: The plugin controller's force [N].
CONSTANT_FORCE = 250.0


@ROADS.register("triangle")
@dataclass(frozen=True)
class TriangleBump(_ShapeProfile):
    """A triangular bump ``height`` high and ``length`` long, ``start`` metres down the road."""

    length: float = road_option(quantity(dataclasses.MISSING, "m", "bump length"), source=Source.BUMP_LENGTH)
    height: float = road_option(quantity(dataclasses.MISSING, "m", "bump height"), source=Source.BUMP_HEIGHT)
    start: float = road_option(quantity(0.0, "m", "distance before the bump", NONNEGATIVE), source=Source.BUMP_START)
    name: str = field(default="triangle", init=False)

    @property
    def kinks(self) -> tuple[float, ...]:
        return (self.start, self.start + self.length / 2, self.start + self.length)

    def _shape(self, xi: ca.SX, length: ca.SX, height: ca.SX, start: ca.SX) -> ca.SX:
        u = (xi - start) / length
        return ca.if_else(ca.logic_and(u > 0, u < 1), height * (1 - ca.fabs(2 * u - 1)), 0.0)


@SOLVERS.register("loose-idas")
@dataclass(frozen=True)
class LooseIDAS(IDAS):
    """IDAS at looser tolerances (rtol 1e-6, atol 1e-8)."""

    name = "loose-idas"
    rtol: float = quantity(1e-6, "-", "relative tolerance", upper=1e-2)
    atol: float = quantity(1e-8, "m", "absolute tolerance")


@VEHICLES.register("heavy-force")
@dataclass(frozen=True)
class HeavyForce(MovingForce):
    """A moving force of 300 kN."""

    P: float = quantity(300_000.0, "N", "force")


@CONTROLLERS.register("constant-force")
class ConstantForce(SampledController):
    """A constant actuator force (a test of the plug-in route, not a controller to use)."""

    name = "constant-force"

    def force(self, t: float, x: np.ndarray, state: ContactState) -> float:
        return CONSTANT_FORCE
