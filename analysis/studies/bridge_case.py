"""A bridge case: the span, the vehicles, the road and the run settings, read from TOML.

.. code-block:: toml

    g = 9.81
    [span]        # L, EI (or E and I, or E b h rho), mu, kS, cS, zeta, zetas (a list), rayleigh_a, rayleigh_b
    [structure]   # N, pressure_law, contact
    [traffic]     # approach, after, duration, dt
    [[vehicles]]  # kind = a name in VEHICLES ("quarter-car", "sprung-mass", "force", "mass", ...), its values,
                  # speed [km/h], entry [s], path = "forward" | "backward" | "fixed"

A :class:`BridgeCase` is frozen and picklable, so a speed sweep sends it to its workers as it is.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field
from typing import Any

from wheelhop.analysis.studies.roads import RoadSpec
from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import check_value, checked_fields, parse_text, parse_toml
from wheelhop.model.physics.crossing import CrossingStructure
from wheelhop.model.physics.parameters import Parameters, from_kmh, read_text
from wheelhop.model.physics.span import Span
from wheelhop.model.physics.vehicle_library import VEHICLE_TABLES
from wheelhop.model.physics.vehicles import VEHICLES, Passage
from wheelhop.model.scenario import Bump, Scenario
from wheelhop.model.solvers.crossing import simulate_crossing
from wheelhop.model.solvers.crossing_result import CrossingResult
from wheelhop.model.traffic import Traffic

#: The run settings of [traffic]: Traffic's checked fields.
TRAFFIC_FIELDS = tuple(f.name for f in checked_fields(Traffic))
#: The speed [m/s] the deck's road is built for (the CLI's limit, 500 km/h): its length does not
#: depend on the run's speed.
FASTEST = 500.0 / 3.6
#: The rules of the run settings and g, as ``--set`` reads them (Traffic's and Parameters' own).
RUN_FIELDS: dict[str, dict[str, Any]] = {
    **{f.name: dict(f.metadata) for f in checked_fields(Traffic) if f.name in TRAFFIC_FIELDS},
    "g": dict(next(f for f in checked_fields(Parameters) if f.name == "g").metadata),
}
#: ``--set speed=KMH``.
SPEED: dict[str, Any] = {"kind": "float", "unit": "km/h", "rule": "> 0"}
#: A vehicle table's fields that belong to its passage (speed in km/h).
PASSAGE_FIELDS = ("speed", "entry", "path")


@dataclass(frozen=True)
class BridgeCase:
    """Everything a bridge run is set up with.

    Parameters
    ----------
    span : Span
    passages : tuple of Passage
    structure : CrossingStructure
        N, pressure law and contact law (its kinds follow the passages).
    road : RoadSpec
        The deck's road (``flat`` by default; a bump starts at the span's near end unless
        ``start`` is given).
    approach, after, duration, dt : float
        As in :class:`~wheelhop.model.traffic.Traffic` [m, s, s, s].
    g : float
        [m/s^2]
    """

    span: Span = field(default_factory=Span)
    passages: tuple[Passage, ...] = (Passage(),)
    structure: CrossingStructure = field(default_factory=CrossingStructure)
    road: RoadSpec = field(default_factory=lambda: RoadSpec("flat"))
    approach: float = 0.0
    after: float = 0.5
    duration: float | None = None
    dt: float = 1e-3
    g: float = 9.81

    def __post_init__(self) -> None:
        if self.structure.N == 0:  # the crossing model's N = 0 is the rigid road, no bridge
            upper = next(f for f in dataclasses.fields(CrossingStructure) if f.name == "N").metadata["upper"]
            raise ParameterError("N", 0, f"must be an integer from 1 to {upper} for a bridge crossing (N = 0, no span modes, is the rigid road)")
        object.__setattr__(self, "structure", self.structure.fitted(self.passages))  # the vehicles' kinds and shapes
        self.traffic()  # checks the settings and builds the road now, not in a worker

    def with_speed(self, V: float) -> BridgeCase:
        """Every vehicle at speed V [m/s]."""
        return dataclasses.replace(self, passages=tuple(dataclasses.replace(p, V=V) for p in self.passages))

    def traffic(self) -> Traffic:
        """The run's :class:`Traffic`, its road built over the length the run reads."""
        base = Traffic(passages=self.passages, approach=self.approach, after=self.after, duration=self.duration, dt=self.dt)
        # The road over the length the run reads at the highest speed the CLI lets through, so that
        # a random road is the same realisation at every speed of a sweep.
        window = self.duration if self.duration is not None else max(p.entry for p in self.passages) + self.after
        reach = self.approach + self.span.L + FASTEST * window
        # RoadSpec builds profiles for a scenario: over `reach` metres, a feature at the span's near end.
        scenario = Scenario(V=1.0, tmax=reach + 1.0, bump=Bump(t0=self.approach))
        return dataclasses.replace(base, road=self.road.profile_for(scenario))

    def run(self, progress: Any = None, solver: Any = None) -> CrossingResult:
        """Simulate the crossing."""
        return simulate_crossing(self.span, self.traffic(), structure=self.structure, g=self.g, solver=solver, progress=progress)

    def describe(self) -> dict[str, Any]:
        """A JSON-ready description (for a sweep's resume check and reports)."""
        return {
            "span": dataclasses.asdict(self.span),
            "vehicles": [
                {"kind": p.kind, **dataclasses.asdict(p.vehicle), "speed_kmh": p.V * 3.6, "entry": p.entry, "path": p.path} for p in self.passages
            ],
            "structure": {"N": self.structure.N, "pressure_law": self.structure.pressure_law, "contact": self.structure.contact},
            "road": self.road.describe(),
            "traffic": {"approach": self.approach, "after": self.after, "duration": self.duration, "dt": self.dt},
            "g": self.g,
        }

    # -- reading -------------------------------------------------------------------------------------

    @classmethod
    def from_toml(cls, text: str, source: str = "bridge file") -> BridgeCase:
        data = parse_toml(text, source)
        known = {"g", "span", "structure", "traffic", "vehicles", "road"}
        for key in data:
            if key not in known:
                raise ParameterError(f"{source}: {key}", None, f"is not a section of a bridge file ({', '.join(sorted(known))})")
        span = span_from(data.get("span", {}), source)
        passages = tuple(passage_from(v, f"{source}: vehicles[{i}]") for i, v in enumerate(data.get("vehicles", [{}])))
        structure = _checked(CrossingStructure, data.get("structure", {}), f"{source}: [structure]", kinds=tuple(p.kind for p in passages), shapes=())
        structure = structure.fitted(passages)
        traffic = data.get("traffic", {})
        for key in traffic:
            if key not in TRAFFIC_FIELDS:
                raise ParameterError(f"{source}: [traffic] {key}", None, f"is not a field (fields: {', '.join(TRAFFIC_FIELDS)})")
        road = data.get("road", {"name": "flat"})
        try:
            road_spec = RoadSpec(**road)
        except TypeError as exc:
            raise ParameterError(f"{source}: [road]", None, f"has an unknown field ({exc})") from None
        g = data.get("g", 9.81)
        return cls(
            span=span,
            passages=passages,
            structure=structure,
            road=road_spec,
            g=check_value("g", g, {"kind": "float", "rule": "> 0", "unit": "m/s^2"}),
            **traffic,
        )

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> BridgeCase:
        return cls.from_toml(read_text(path), source=str(path))

    def with_assignments(self, assignments: list[str]) -> BridgeCase:
        """``NAME=VALUE`` set on the span, the structure, the run settings, or every vehicle that
        has the field (``speed`` in km/h)."""
        case = self
        for item in assignments:
            name, sep, text = item.partition("=")
            name = name.strip()
            if not sep:
                raise ParameterError("--set", item, "must be NAME=VALUE")  # fmt: skip
            case = case._assign(name, text)
        return case

    def _assign(self, name: str, text: str) -> BridgeCase:
        for owner, attr in ((self.span, "span"), (self.structure, "structure")):
            meta = {f.name: dict(f.metadata) for f in checked_fields(type(owner))}
            if name in meta:
                value = parse_text(name, text, meta[name])
                return dataclasses.replace(self, **{attr: dataclasses.replace(owner, **{name: value})})
        if name in TRAFFIC_FIELDS or name == "g":
            meta = RUN_FIELDS[name]
            return dataclasses.replace(self, **{name: check_value(name, parse_text(name, text, meta), meta)})
        if name == "speed":
            return self.with_speed(from_kmh(check_value(name, parse_text(name, text, SPEED), SPEED)))
        passages, changed = [], False
        for p in self.passages:
            own = {f.name: dict(f.metadata) for f in checked_fields(type(p.vehicle))}
            if name in own:
                p = dataclasses.replace(p, vehicle=dataclasses.replace(p.vehicle, **{name: parse_text(name, text, own[name])}))
                changed = True
            elif name in ("entry", "path"):
                meta = {f.name: dict(f.metadata) for f in checked_fields(Passage)}[name]
                p = dataclasses.replace(p, **{name: parse_text(name, text, meta)})
                changed = True
            passages.append(p)
        if not changed:
            raise ParameterError(f"--set {name}", None, "is not a field of the span, the structure, the run or the vehicles")
        return dataclasses.replace(self, passages=tuple(passages))


def _checked(cls: type, values: dict[str, Any], source: str, **fixed: Any) -> Any:
    names = {f.name for f in dataclasses.fields(cls)}
    for key in values:
        if key not in names or key in fixed:
            raise ParameterError(f"{source} {key}", None, f"is not a field (fields: {', '.join(sorted(names - set(fixed)))})")
    try:
        return cls(**values, **fixed)
    except ParameterError as exc:
        raise ParameterError(f"{source} {exc.field}", exc.value, exc.rule) from None


@checked()
def span_from(values: dict[str, Any], source: str) -> Span:
    """A span from ``[span]``: EI and mu, or E and I (with mu), or E, b, h and rho."""
    values = dict(values)
    section = f"{source}: [span]"
    given = set(values)
    if {"b", "h", "rho"} & given:
        if not {"E", "b", "h", "rho"} <= given or {"EI", "I", "mu"} & given:
            raise ParameterError(section, None, "a section (E, b, h, rho) gives EI and mu: give all four and neither EI, I nor mu")
        E, b, h, rho = (_positive(f"{section} {k}", values.pop(k)) for k in ("E", "b", "h", "rho"))
        values.update(EI=E * b * h**3 / 12.0, mu=rho * b * h)
    elif {"E", "I"} & given:
        if "EI" in given or not {"E", "I"} <= given:
            raise ParameterError(section, None, "give EI, or E and I (not both)")
        values["EI"] = _positive(f"{section} E", values.pop("E")) * _positive(f"{section} I", values.pop("I"))
    if "zetas" in values:
        if not isinstance(values["zetas"], list):
            raise ParameterError(f"{section} zetas", values["zetas"], "must be a list of damping ratios, mode 1 first")
        values["zetas"] = tuple(values["zetas"])
    return _checked(Span, values, section)


def _positive(name: str, value: Any) -> float:
    return check_value(name, value, {"kind": "float", "rule": "> 0", "unit": ""})


@checked()
def passage_from(values: dict[str, Any], source: str) -> Passage:
    """A :class:`Passage` from a ``[[vehicles]]`` table (``speed`` in km/h, default 100)."""
    values = dict(values)
    kind = values.pop("kind", "quarter-car")
    if kind not in VEHICLES and kind not in VEHICLE_TABLES:
        raise ParameterError(f"{source} kind", kind, f"must be one of {', '.join((*VEHICLES, *VEHICLE_TABLES))}")
    own = {k: values.pop(k) for k in PASSAGE_FIELDS if k in values}
    vehicle = VEHICLE_TABLES[kind](values, source) if kind in VEHICLE_TABLES else _checked(VEHICLES[kind], values, source)
    speed = own.pop("speed", 100.0)
    if isinstance(speed, bool) or not isinstance(speed, (int, float)):
        raise ParameterError(f"{source} speed", speed, "must be a number [km/h]")
    return Passage(vehicle=vehicle, V=from_kmh(speed), **own)
