"""Named road profiles with their shape options, as a study describes a road to its workers.

A :class:`RoadSpec` is a small, picklable description ("a pothole 8 cm deep", "ISO 8608 class C,
seed 3"): the name of a road registered in :data:`~wheelhop.model.physics.roads.ROADS` and the
options that road declares (:meth:`~wheelhop.model.physics.profile.RoadProfile.road_options`). It
becomes a :class:`~wheelhop.model.physics.profile.RoadProfile` once the scenario is known: unset
lengths and heights default to the scenario's bump (L_E, h_E, reached at t0), and a random road is
generated as long as the run needs.
"""

from __future__ import annotations

import dataclasses
import importlib
from dataclasses import dataclass
from typing import Any

from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.iso8608 import CLASSES, ISO8608
from wheelhop.model.physics.roads import ROADS, RoadContext, RoadProfile
from wheelhop.model.scenario import Scenario


@dataclass(frozen=True, init=False)
class RoadSpec:
    """A road by name and shape options.

    Parameters
    ----------
    name : str
        A name registered in :data:`~wheelhop.model.physics.roads.ROADS`.
    **options
        The road's own options, each checked by its field's rule (None: the default). The
        built-in roads read ``height`` (bump or step height, pothole depth; default h_E),
        ``length`` (bump, pothole or ramp length; default L_E), ``start`` (default V t0; 0 for the
        sine), ``edge`` (pothole, 0.05 m), ``amplitude`` and ``wavelength`` (sine, 0.01 and 5 m),
        ``road_class`` and ``seed`` (iso8608, C and 0), ``profile`` (csv, required).
    """

    name: str
    options: tuple[tuple[str, Any], ...]

    def __init__(self, name: str = "bump", **options: Any) -> None:
        road = ROADS[name]
        declared = {o.name: o for o in road.road_options()}
        given: dict[str, Any] = {}
        for key, value in options.items():
            if value is None:
                continue
            if key not in declared:
                raise ParameterError(key, value, f"is not an option of the road '{name}' (its options: {', '.join(declared) or 'none'})")
            given[key] = declared[key].check(value)
        for option in declared.values():
            if option.required and option.name not in given:
                raise ParameterError(option.name, None, f"is required with the road '{name}'")
        object.__setattr__(self, "name", name)
        object.__setattr__(self, "options", tuple(given.items()))

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickled with the module that registered the road, which the receiving process (a
        sweep's worker) imports first: a road registered in a user's module works there too."""
        return (_rebuild, (ROADS[self.name].__module__, self.name, dict(self.options)))

    def __getattr__(self, option: str) -> Any:
        """An option's value as given (None where unset)."""
        if option.startswith("_") or option in ("name", "options"):
            raise AttributeError(option)
        return dict(self.options).get(option)

    def describe(self) -> dict[str, Any]:
        """The name and the set options, for reports and sweep descriptions."""
        return {"name": self.name, **dict(self.options)}

    def profile_for(self, scenario: Scenario, iso: ISO8608 | None = None) -> RoadProfile:
        """The road profile for a scenario."""
        return ROADS[self.name].from_options(self.context(scenario, iso), **dict(self.options))

    def sample_count(self, scenario: Scenario, iso: ISO8608 | None = None) -> int:
        """The samples :meth:`profile_for` would store, counted without building the road."""
        return ROADS[self.name].sample_count(self.context(scenario, iso), **dict(self.options))

    @staticmethod
    def context(scenario: Scenario, iso: ISO8608 | None = None) -> RoadContext:
        """What the unset options default to in ``scenario``."""
        bump = scenario.bump
        return RoadContext(bump.LE, bump.hE, scenario.V * bump.t0, scenario.distance, iso)

    def scenario(self, scenario: Scenario, iso: ISO8608 | None = None) -> Scenario:
        """``scenario`` driving this road (unchanged if that is the road it drives already)."""
        road = self.profile_for(scenario, iso)
        return scenario if road == scenario.profile else dataclasses.replace(scenario, road=road)


def _rebuild(module: str, name: str, options: dict[str, Any]) -> RoadSpec:
    importlib.import_module(module)  # registers the road, where that module is not wheelhop's own
    return RoadSpec(name, **options)


__all__ = ["CLASSES", "RoadSpec"]
