"""What a run drives: the road profile, the speed, the horizon and the output step.

A :class:`Scenario` is kept apart from the car and the road beam (:class:`~wheelhop.model.Parameters`)
and from the structure of the symbolic model, as PyBaMM keeps an experiment apart from a model
and its parameter values. Its road is any :class:`~wheelhop.model.physics.roads.RoadProfile`; left
out, it is the paper's parabolic bump (Fig. 6) described by :class:`Bump`, which the wheel reaches
at ``t0`` whatever the speed (Table 1's convention).

Examples
--------
>>> from wheelhop.model import Scenario
>>> from wheelhop.model.physics.roads import Pothole
>>> Scenario(V=20 / 3.6).profile.describe()["start"]       # the bump at t0 = 0.5 s
2.7777777777777777
>>> Scenario(road=Pothole(0.05, 0.6, 0.05, start=3.0), tmax=2.0).profile.name
'pothole'
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

from wheelhop.model.arguments import checked, field_rule
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import NONNEGATIVE, Checked, Composite, quantity
from wheelhop.model.physics.roads import ParabolicBump, RoadProfile


@dataclass(frozen=True)
class Bump(Checked):
    """The paper's parabolic bump (Fig. 6): length, height and the time the wheel reaches it."""

    LE: float = quantity(0.80, "m", "bump length along the road")
    hE: float = quantity(0.15, "m", "bump height")
    t0: float = quantity(0.5, "s", "time at which the wheel enters the bump", NONNEGATIVE)

    @checked()
    def profile(self, V: float) -> ParabolicBump:
        """The bump as a road profile, reached at ``t0`` at speed ``V`` [m/s]."""
        return ParabolicBump(self.LE, self.hE, V * self.t0)


@dataclass(frozen=True)
class Scenario(Composite):
    """A run: the road driven, at a constant speed, over a window [0, tmax], output every dt.

    Parameters
    ----------
    V : float
        Vehicle speed [m/s] (default 15 km/h).
    tmax : float
        End of the simulated window [s].
    dt : float
        Output step [s]; the integration step of the paper's fixed-step procedure.
    road : RoadProfile, optional
        The road; default :attr:`bump` as a profile.
    bump : Bump
        The paper's bump, used when ``road`` is not given.
    """

    V: float = quantity(15.0 / 3.6, "m/s", "vehicle speed (15 km/h)")
    tmax: float = quantity(5.0, "s", "end of the simulated window [0, tmax]")
    dt: float = quantity(1e-3, "s", "output step", lower=1e-5, hint="finer output than 10 us: resample a result instead")
    road: RoadProfile | None = None
    bump: Bump = field(default_factory=Bump)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.road is not None and not isinstance(self.road, RoadProfile):
            raise ParameterError("road", type(self.road).__name__, "must be a RoadProfile (e.g. ParabolicBump, TabularProfile)")
        if not isinstance(self.bump, Bump):
            raise ParameterError("bump", type(self.bump).__name__, "must be a Bump")
        if self.dt > self.tmax:
            raise ParameterError("dt", self.dt, f"must be <= tmax = {self.tmax}")

    @functools.cached_property
    def profile(self) -> RoadProfile:
        """The road driven: :attr:`road`, or the paper's bump reached at ``bump.t0`` (built once
        per scenario: a profile keeps its compiled height and slope)."""
        return self.road if self.road is not None else self.bump.profile(self.V)

    @property
    def distance(self) -> float:
        """Distance driven over the window, V tmax [m]."""
        return self.V * self.tmax

    def check_road(self) -> None:
        """Raise :class:`~wheelhop.model.errors.ProfileError` if the road ends before V tmax."""
        self.profile.check_covers(self.distance)

    def kink_times(self) -> list[float]:
        """Times [s] inside (0, tmax) at which the road's slope or curvature jumps."""
        return sorted({round(k / self.V, 15) for k in self.profile.kinks if 0.0 < k / self.V < self.tmax})


SPEED = field_rule(Scenario, "V")
"""The rule of a speed argument [m/s]: :attr:`Scenario.V`'s (finite, > 0)."""
