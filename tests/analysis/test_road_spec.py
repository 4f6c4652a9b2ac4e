"""A road registered outside the package works through RoadSpec (its options from its fields'
metadata, defaults from the scenario), a sweep's picklable description and ``simulate``."""

from __future__ import annotations

import dataclasses
import pickle
from dataclasses import dataclass

import casadi as ca
import pytest

from wheelhop.analysis.studies.roads import RoadSpec
from wheelhop.model import Parameters, Scenario, Structure, simulate
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import NONNEGATIVE, quantity
from wheelhop.model.physics.profile import RoadProfile, Source, road_option
from wheelhop.model.physics.roads import ROADS, ParabolicBump


@dataclass(frozen=True)
class Hump(RoadProfile):
    """The paper's parabolic bump, written here again: ``h (1 - (2 (xi - a) / l - 1)^2)`` on [a, a + l]."""

    rise: float = road_option(quantity(dataclasses.MISSING, "m", "hump height", label="hump height"), "height", Source.BUMP_HEIGHT)
    length: float = road_option(quantity(dataclasses.MISSING, "m", "hump length", label="hump length"), source=Source.BUMP_LENGTH)
    start: float = road_option(quantity(0.0, "m", "distance before the hump", NONNEGATIVE), source=Source.BUMP_START)
    name: str = dataclasses.field(default="hump", init=False)

    def symbolic(self, xi: ca.SX, theta: ca.SX) -> ca.SX:
        e = 2.0 * (xi - self.start) / self.length - 1.0
        return ca.if_else(ca.logic_and(xi >= self.start, xi <= self.start + self.length), self.rise * (1.0 - e * e), 0.0)

    @property
    def key(self) -> str:
        return f"Hump:{self.rise!r}:{self.length!r}:{self.start!r}"

    @property
    def kinks(self) -> tuple[float, ...]:
        return (self.start, self.start + self.length)


@pytest.fixture
def hump(registered) -> type:  # type: ignore[no-untyped-def]
    registered(ROADS, "hump", Hump)
    return Hump


def test_a_registered_road_is_built_from_its_options(hump: type) -> None:
    scenario = Scenario()
    spec = RoadSpec("hump", height=0.05)
    assert pickle.loads(pickle.dumps(spec)) == spec and spec.describe() == {"name": "hump", "height": 0.05}
    road = spec.profile_for(scenario)
    bump = scenario.bump
    assert road == Hump(0.05, bump.LE, scenario.V * bump.t0)  # unset options from the scenario's bump
    with pytest.raises(ParameterError, match="edge = 0.1: is not an option of the road 'hump' \\(its options: height, length, start\\)"):
        RoadSpec("hump", edge=0.1)
    with pytest.raises(ParameterError, match="hump height = -0.05: must be > 0"):
        RoadSpec("hump", height=-0.05)


def test_a_registered_road_runs_through_simulate(hump: type) -> None:
    """The hump of the scenario's bump's size drives the quarter car as the built-in bump does
    (the same formula, written twice)."""
    scenario = dataclasses.replace(Scenario(), tmax=1.0)
    structure = Structure(N=2)
    mine = simulate(Parameters(), RoadSpec("hump").scenario(scenario), structure=structure)
    builtin = simulate(Parameters(), dataclasses.replace(scenario, road=ParabolicBump(scenario.bump.LE, scenario.bump.hE, scenario.V * scenario.bump.t0)),
                       structure=structure)  # fmt: skip
    assert mine.x.shape == builtin.x.shape
    assert abs(mine.x - builtin.x).max() <= 1e-9 * abs(builtin.x).max()
