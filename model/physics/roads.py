"""Road profiles: height over distance, positive **up**, driven at constant speed.

Each profile defines its height as a CasADi expression of the distance travelled xi [m]; its slope
is the exact derivative of that expression (automatic differentiation), so the road input of the
model, r_C(t) = -height(V t) and dr_C/dt = -V slope(V t), carries no numerical differentiation.
Every profile reports its kinks (distances where the slope or curvature jumps) so the integrator
can stop and restart there.

Profiles: :class:`ParabolicBump` (the paper's Fig. 6), :class:`CosineBump`, :class:`RampedStep`,
:class:`Pothole`, :class:`Sine` and :class:`TabularProfile` (measured data, from CSV); ISO 8608
random roads are in :mod:`wheelhop.model.physics.iso8608`.

Every road is registered in :data:`ROADS` under the name the CLI and the studies use, and declares
its options (:meth:`RoadProfile.road_options`): for a dataclass profile, its checked fields, each
with its unit, doc and rule, and, in the field's metadata, the option's name (``option``) and what
an unset value defaults to (``source``: the scenario's bump L_E, h_E, V t0, or the run's length).
To add a road, subclass :class:`RoadProfile` as a frozen checked dataclass (or, for a formula with
numeric parameters, ``_ShapeProfile``), give its height as a CasADi expression and its kinks, and
register it: ``@ROADS.register("speed-hump")``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import casadi as ca

from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import FINITE, NONNEGATIVE, quantity
from wheelhop.model.physics.iso8608 import ISO8608Profile
from wheelhop.model.physics.profile import (
    RoadContext,
    RoadOption,
    RoadProfile,
    Source,
    TabularProfile,
    _ShapeProfile,
    check_samples,
    read_profile_csv,
    road_option,
    symbolic_road_input,
)  # fmt: skip
from wheelhop.model.registry import Registry

#: The roads by name (profile classes).
ROADS: Registry[type] = Registry("road", "road")


def _window(xi: ca.SX, start: ca.SX, length: ca.SX) -> ca.SX:
    return ca.logic_and(xi >= start, xi <= start + length)


@dataclass(frozen=True)
class _Bump(_ShapeProfile):
    """A bump ``length`` long and ``height`` high, ``start`` metres down the road; its ends are
    kinks (the slope or the curvature jumps there)."""

    length: float = road_option(quantity(dataclasses.MISSING, "m", "bump length L_E", label="bump length"), source=Source.BUMP_LENGTH)
    height: float = road_option(quantity(dataclasses.MISSING, "m", "bump height h_E", label="bump height"), source=Source.BUMP_HEIGHT)
    start: float = road_option(quantity(0.0, "m", "distance before the bump", NONNEGATIVE, label="bump start"), source=Source.BUMP_START)

    @property
    def kinks(self) -> tuple[float, ...]:
        return (self.start, self.start + self.length)


@dataclass(frozen=True)
class ParabolicBump(_Bump):
    """The paper's bump (Fig. 6): ``height (1 - (2 xi'/length - 1)^2)`` for 0 <= xi' <= length.

    Parameters
    ----------
    length : float
        Bump length L_E along the road [m].
    height : float
        Bump height h_E [m].
    start : float
        Distance x_0 = V t_0 travelled before the bump [m].
    """

    name: str = field(default="parabolic-bump", init=False)

    def _shape(self, xi: ca.SX, length: ca.SX, height: ca.SX, start: ca.SX) -> ca.SX:
        e = 2.0 * (xi - start) / length - 1.0
        return ca.if_else(_window(xi, start, length), height * (1.0 - e * e), 0.0)


@dataclass(frozen=True)
class CosineBump(_Bump):
    """A smooth bump ``height (1 - cos(2 pi xi'/length)) / 2`` for 0 <= xi' <= length [m]; its
    curvature jumps at both ends."""

    name: str = field(default="cosine-bump", init=False)

    def _shape(self, xi: ca.SX, length: ca.SX, height: ca.SX, start: ca.SX) -> ca.SX:
        phase = 2.0 * math.pi * (xi - start) / length
        return ca.if_else(_window(xi, start, length), 0.5 * height * (1.0 - ca.cos(phase)), 0.0)


@dataclass(frozen=True)
class RampedStep(_ShapeProfile):
    """A step up of ``height`` [m] (negative: down) reached over a linear ramp ``ramp`` [m] long."""

    height: float = road_option(
        quantity(dataclasses.MISSING, "m", "step height (negative: down)", FINITE, label="step height"), source=Source.BUMP_HEIGHT
    )
    ramp: float = road_option(quantity(dataclasses.MISSING, "m", "ramp length", label="ramp length"), "length", Source.BUMP_LENGTH)
    start: float = road_option(quantity(0.0, "m", "distance before the step", NONNEGATIVE, label="step start"), source=Source.BUMP_START)
    name: str = field(default="ramped-step", init=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.height == 0.0:
            raise ParameterError("step height", self.height, "must be a finite, nonzero number")

    def _shape(self, xi: ca.SX, height: ca.SX, ramp: ca.SX, start: ca.SX) -> ca.SX:
        return height * ca.fmin(ca.fmax((xi - start) / ramp, 0.0), 1.0)

    @property
    def kinks(self) -> tuple[float, ...]:
        return (self.start, self.start + self.ramp)


@dataclass(frozen=True)
class Pothole(_ShapeProfile):
    """A pothole ``depth`` [m] deep and ``length`` [m] long, with linear edges ``edge`` [m] long."""

    depth: float = road_option(quantity(dataclasses.MISSING, "m", "pothole depth", label="pothole depth"), "height", Source.BUMP_HEIGHT)
    length: float = road_option(quantity(dataclasses.MISSING, "m", "pothole length", label="pothole length"), source=Source.BUMP_LENGTH)
    edge: float = quantity(0.05, "m", "length of the sloped edges", label="pothole edge")
    start: float = road_option(quantity(0.0, "m", "distance before the pothole", NONNEGATIVE, label="pothole start"), source=Source.BUMP_START)
    name: str = field(default="pothole", init=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        if 2.0 * self.edge > self.length:
            raise ParameterError("pothole edge", self.edge, f"must be <= half the pothole length ({self.length / 2} m)")

    def _shape(self, xi: ca.SX, depth: ca.SX, length: ca.SX, edge: ca.SX, start: ca.SX) -> ca.SX:
        into = (xi - start) / edge
        out = (start + length - xi) / edge
        return -depth * ca.fmax(ca.fmin(ca.fmin(into, out), 1.0), 0.0)

    @property
    def kinks(self) -> tuple[float, ...]:
        a, L, e = self.start, self.length, self.edge
        return (a, a + e, a + L - e, a + L)


@dataclass(frozen=True)
class Flat(_ShapeProfile):
    """A smooth road: zero height everywhere."""

    name: str = field(default="flat", init=False)

    def _shape(self, xi: ca.SX) -> ca.SX:
        return 0.0 * xi


@dataclass(frozen=True)
class Sine(_ShapeProfile):
    """A sinusoidal road ``amplitude sin(2 pi (xi - start) / wavelength)`` from ``start`` on [m]."""

    amplitude: float = quantity(0.01, "m", "sine amplitude", label="sine amplitude")
    wavelength: float = quantity(5.0, "m", "sine wavelength", label="sine wavelength")
    start: float = quantity(0.0, "m", "distance before the sine starts", NONNEGATIVE, label="sine start")
    name: str = field(default="sine", init=False)

    def _shape(self, xi: ca.SX, amplitude: ca.SX, wavelength: ca.SX, start: ca.SX) -> ca.SX:
        return ca.if_else(xi >= start, amplitude * ca.sin(2.0 * math.pi * (xi - start) / wavelength), 0.0)

    @property
    def kinks(self) -> tuple[float, ...]:
        return (self.start,)


for _name, _cls in (("bump", ParabolicBump), ("cosine-bump", CosineBump), ("step", RampedStep), ("pothole", Pothole), ("sine", Sine),
                    ("iso8608", ISO8608Profile), ("csv", TabularProfile), ("flat", Flat)):  # fmt: skip
    ROADS.add(_name, _cls)
del _name, _cls

__all__ = [
    "ROADS", "CosineBump", "Flat", "ISO8608Profile", "ParabolicBump", "Pothole", "RampedStep", "RoadContext", "RoadOption", "RoadProfile",
    "Sine", "Source", "TabularProfile", "check_samples", "read_profile_csv", "road_option", "symbolic_road_input",
]  # fmt: skip
