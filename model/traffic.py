"""What a crossing run drives: the vehicles and how they travel, the deck's road, the window.

:class:`Traffic` is to the crossing model what :class:`~wheelhop.model.scenario.Scenario` is to
the quarter car: kept apart from the span's physical values and from the model's structure.

Road coordinates: the deck's road profile is given over xi = x + ``approach`` (x along the span,
0 at its near end), so a vehicle that starts ``approach`` metres before the span reads the profile
from xi = 0; a vehicle ``fixed`` at mid-span reads it at xi = V t (the paper's reading).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import NONNEGATIVE, Checked, quantity
from wheelhop.model.physics.roads import Flat, RoadProfile
from wheelhop.model.physics.vehicles import Passage


@dataclass(frozen=True)
class Traffic(Checked):
    """Vehicles on a span, over a window [0, tmax], output every dt.

    Parameters
    ----------
    passages : tuple of Passage
        The vehicles, each with its speed, entry time and path.
    road : RoadProfile, optional
        The deck's surface over xi = x + approach; default :class:`Flat`.
    approach : float
        Road coordinate of the span's near end [m].
    after : float
        Time simulated after the last vehicle leaves the span [s] (the free vibration).
    duration : float, optional
        The window's length [s]; required when a vehicle is fixed, else the time at which the last
        vehicle leaves plus ``after``.
    dt : float
        Output step [s].
    """

    passages: tuple[Passage, ...] = field(default=(Passage(),))
    road: RoadProfile | None = None
    approach: float = quantity(0.0, "m", "road coordinate of the span's near end", NONNEGATIVE)
    after: float = quantity(0.5, "s", "time simulated after the last vehicle leaves the span", NONNEGATIVE)
    duration: float | None = quantity(None, "s", "window length (default: until the last vehicle leaves, plus after)", optional=True)
    dt: float = quantity(1e-3, "s", "output step", lower=1e-5, hint="finer output than 10 us: resample a result instead")

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.passages, tuple) or not self.passages or not all(isinstance(p, Passage) for p in self.passages):
            raise ParameterError("passages", self.passages, "must be a non-empty tuple of Passage")
        if self.road is not None and not isinstance(self.road, RoadProfile):
            raise ParameterError("road", type(self.road).__name__, "must be a RoadProfile")
        if self.duration is None and any(p.path == "fixed" for p in self.passages):
            raise ParameterError("duration", None, "must be given when a vehicle is fixed at mid-span")

    @functools.cached_property
    def profile(self) -> RoadProfile:
        """The deck's road (built once: a profile keeps its compiled height and slope)."""
        return Flat() if self.road is None else self.road

    @checked()
    def tmax(self, L: float) -> float:
        """End of the window [s] over a span of length L [m]: until the last contact point has
        left it, plus ``after``."""
        if self.duration is not None:
            return self.duration
        return max(p.entry + (L + max(p.vehicle.offsets())) / p.V for p in self.passages) + self.after

    @checked()
    def road_kinematics(self, passage: Passage, L: float) -> tuple[float, float]:
        """(xi0, w): the vehicle reads the road at xi0 + w t [m, m/s]."""
        x0, v = passage.kinematics(L)
        return (0.0, passage.V) if passage.path == "fixed" else (x0 + self.approach, v)

    @checked()
    def contact_kinematics(self, L: float) -> list[tuple[float, float, float, float]]:
        """(x0, v, xi0, w) of every contact point, vehicle by vehicle: it is at x0 + v t on the
        span and reads the road at xi0 + w t, its offset behind its vehicle's reference point
        [m, m/s, m, m/s]."""
        out = []
        for p in self.passages:
            x0, v = p.kinematics(L)
            xi0, w = self.road_kinematics(p, L)
            heading = v or w  # a vehicle fixed at mid-span faces the way the road moves beneath it
            out += [(x0 - math.copysign(d, heading) * (heading != 0.0), v, xi0 - math.copysign(d, w) * (w != 0.0), w) for d in p.vehicle.offsets()]
        return out
