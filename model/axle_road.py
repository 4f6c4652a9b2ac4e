"""A vehicle with axles on the road a quarter-car case describes, as a crossing run.

A quarter-car case (the paper's beam, N, the speed, the window, a road profile) describes a road;
a vehicle with axles runs on it through the crossing model
(:func:`~wheelhop.model.solvers.crossing.simulate_crossing`). The simulator's commands
(:mod:`wheelhop.analysis.studies.axle_run`) and the controllers
(:mod:`wheelhop.ocp.optimal.axle_plant`) both take their run from :func:`axle_setup`:

- N = 0, the rigid road: the vehicle drives the profile, the front axle reading it at V t and
  axle i at V t - d_i (d_i its distance behind the front axle), so each axle meets a bump at its
  own time (a road sampled from xi = 0, as ISO 8608's, is read from the last axle's start: the
  front axle at d_n + V t, :func:`road_lead`). The crossing model runs it with no span modes
  (``CrossingStructure(N=0)``: the vehicle's states alone), the vehicle on the approach of a span
  it never reaches.
- N > 0, the paper's deformable road: the beam of length L (the paper's section, foundation and
  load width) under the vehicle, its centre of gravity fixed above mid-span, axle i's patch loading
  the beam at L/2 + its position, the road moving beneath. ``N`` counts the paper's symmetric modes
  (as for the quarter car); an axle off mid-span also loads the antisymmetric ones between them, so
  the beam carries all the modes sin(k pi x / L), k = 1..2N.
"""

from __future__ import annotations

import math
from typing import Any

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.axles import BodiesOnAxles
from wheelhop.model.physics.crossing import CrossingStructure
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.profile import RoadProfile
from wheelhop.model.physics.span import Span
from wheelhop.model.physics.vehicles import Passage
from wheelhop.model.scenario import Scenario
from wheelhop.model.traffic import Traffic

#: How long after the window the vehicle on the rigid road would reach its span [s]: never, in the
#: run, nor in a controller's horizon past the window's end (a wheelbase delay, an NMPC's horizon).
NEVER = 10.0


@checked()
def check_axle_vehicle(vehicle: Any) -> None:
    """Refuse a vehicle that is not one with axles (a ParameterError naming ``vehicle``)."""
    if not isinstance(vehicle, BodiesOnAxles):
        raise ParameterError("vehicle", type(vehicle).__name__, "must be a vehicle with axles")


@checked()
def axle_setup(vehicle: BodiesOnAxles, params: Parameters, N: int, scenario: Scenario, *, pressure_law: str = "uniform",
               load_width: str = "paper", contact: str = "unilateral") -> tuple[Span, Traffic, CrossingStructure]:  # fmt: skip
    """The span, traffic and structure of ``vehicle`` on the quarter car's road: the rigid road for
    N = 0, else the paper's beam of ``params.road`` with 2N modes (see the module docstring);
    ``scenario`` gives the speed, the window, the output step and the road profile."""
    check_axle_vehicle(vehicle)
    V = scenario.V
    lead = road_lead(vehicle, scenario.profile)
    if N == 0:
        entry = scenario.tmax + NEVER
        traffic = Traffic(passages=(Passage(vehicle, V=V, entry=entry),), road=scenario.profile, approach=V * entry + lead, duration=scenario.tmax,
                          dt=scenario.dt)  # fmt: skip
        return Span(), traffic, CrossingStructure(N=0, pressure_law=pressure_law, contact=contact).fitted(traffic.passages)
    if lead > 0.0:
        raise ParameterError("road", scenario.profile.name, "is sampled from xi = 0: on the paper's beam the axles behind the front one would read it "
                             "before it starts; run it on the rigid road (N = 0)")  # fmt: skip
    width = vehicle.all_axles()[0].bL if load_width == "paper" else None
    span = Span.from_road(params.road, load_width=width)
    traffic = Traffic(passages=(Passage(vehicle, V=V, path="fixed"),), road=scenario.profile, duration=scenario.tmax, dt=scenario.dt)
    return span, traffic, CrossingStructure(N=2 * N, pressure_law=pressure_law, contact=contact).fitted(traffic.passages)


@checked()
def road_lead(vehicle: BodiesOnAxles, profile: RoadProfile) -> float:
    """How far ahead of V t the front axle reads the road [m]: 0 on a road defined everywhere (a
    formula: the front axle at V t, axle i at V t - d_i); on a road sampled from xi = 0 (ISO 8608,
    measured) the last axle's distance behind the front one, so that the last axle starts at xi = 0."""
    return max(vehicle.offsets()) if math.isfinite(profile.extent) else 0.0
