"""The two kinds of case a command builds (:func:`~wheelhop.analysis.cli.flags.merge` fills them):
a :class:`Config` for the quarter-car commands, a bridge case for ``bridge`` and ``drive-by``."""

from __future__ import annotations

import argparse
import dataclasses
from typing import Any

from wheelhop.analysis.cli.flags import Resolved, merge, named
from wheelhop.analysis.cli.limits import Size, check_budget, points


class ConfigKind:
    """A :class:`~wheelhop.analysis.studies.config.Config`, from ``--params FILE`` (TOML)."""

    def base(self, args: argparse.Namespace) -> Any:
        from wheelhop.analysis.studies.config import Config

        if not getattr(args, "params", None):
            return Config()
        with named(args.params, ": "):
            return Config.from_toml(settings_text(args.params), source=args.params)

    def canonical(self, name: str) -> str:
        from wheelhop.analysis.studies.config import LEGACY_NAMES

        return LEGACY_NAMES.get(name, name)

    def assign(self, case: Any, assignments: list[str]) -> Any:
        return case.with_assignments(assignments) if assignments else case

    def with_values(self, case: Any, values: dict[str, Any]) -> Any:
        return case.with_values(**values)

    def get(self, case: Any, name: str) -> Any:
        return case.get(name)

    def names(self) -> set[str]:
        from wheelhop.analysis.studies.config import LEGACY_NAMES, Config

        return set(Config.names()) | set(LEGACY_NAMES)

    def finish(self, args: argparse.Namespace, resolved: Resolved) -> Resolved:
        return resolved

    def sizes(self, args: argparse.Namespace, resolved: Resolved) -> list[Size]:
        """Modes, the speed [km/h], output points, stored values and the road's samples (of ``--road``, for the
        commands that have it)."""
        config = resolved.case
        N, scenario = config.structure.N, config.scenario
        count = points(scenario.tmax, scenario.dt)
        window = f"{resolved.source('tmax')} / {resolved.source('dt')}"
        found = [Size("modes", N, resolved.source("N")), Size("speed", scenario.V * 3.6, f"{resolved.source('V')} in km/h"), Size("output points", count, window),
                 Size("result values", count * (4 + 2 * N), f"{window} x states")]  # fmt: skip
        if getattr(args, "road", None) is not None and hasattr(args, "compiled"):  # the commands with --road and a run
            from wheelhop.analysis.cli.options import road_from

            found.append(Size("road samples", road_from(args).sample_count(scenario, config.iso8608), f"--road {args.road}"))
        return found


class BridgeKind:
    """A :class:`~wheelhop.analysis.studies.bridge_case.BridgeCase`, from ``--params FILE`` (a
    bridge file) and ``--vehicles FILE`` or ``--vehicle KIND`` (which replace the file's vehicles).
    Its fields are those ``--set`` reads: the span's, the structure's, the run's, the vehicles'
    (``speed`` in km/h, every vehicle's)."""

    def base(self, args: argparse.Namespace) -> Any:
        from wheelhop.analysis.studies.bridge_case import BridgeCase, passage_from
        from wheelhop.model.errors import ParameterError
        from wheelhop.model.fields import parse_toml
        from wheelhop.model.physics.vehicle_library import AXLE_LIBRARY
        from wheelhop.model.physics.vehicles import VEHICLES

        case = BridgeCase.from_toml(settings_text(args.params), source=args.params) if getattr(args, "params", None) else BridgeCase()
        vehicles, vehicle = getattr(args, "vehicles", None), getattr(args, "vehicle", None)
        if vehicles and vehicle:
            raise ParameterError("--vehicle", vehicle, "and --vehicles both name the vehicles: give one")
        if vehicles:
            data = parse_toml(settings_text(vehicles, "--vehicles"), vehicles)
            if set(data) != {"vehicles"} or not data["vehicles"]:
                raise ParameterError("--vehicles", vehicles, "must hold [[vehicles]] tables and nothing else")
            case = dataclasses.replace(case, passages=tuple(passage_from(v, f"{vehicles}: vehicles[{i}]") for i, v in enumerate(data["vehicles"])))
        if vehicle and vehicle.endswith(".toml"):  # one vehicle's [[vehicles]] table
            case = dataclasses.replace(case, passages=(passage_from(vehicle_table(vehicle), f"{vehicle}: vehicles[0]"),))
        elif vehicle:
            if vehicle not in AXLE_LIBRARY and vehicle not in VEHICLES:
                raise ParameterError("--vehicle", vehicle, f"must be a FILE.toml or one of {', '.join((*VEHICLES.names(), *AXLE_LIBRARY.names()))}")
            built = AXLE_LIBRARY[vehicle]() if vehicle in AXLE_LIBRARY else VEHICLES[vehicle]()
            case = dataclasses.replace(case, passages=(dataclasses.replace(case.passages[0], vehicle=built),))
        # The deck's road is built once, by finish(), after the budget: every --set would rebuild it,
        # and a random or measured road over an oversized span takes minutes.
        return dataclasses.replace(case, road=_flat()) if case.road != _flat() else case

    def deck_road(self, args: argparse.Namespace) -> Any:
        """The deck's road (a RoadSpec, not built): the file's, with the road options given."""
        from wheelhop.analysis.cli.options import given_road_options, road_from
        from wheelhop.analysis.studies.roads import RoadSpec
        from wheelhop.model.fields import parse_toml

        road = _flat()
        if getattr(args, "params", None):
            road = RoadSpec(**parse_toml(settings_text(args.params), args.params).get("road", {"name": "flat"}))  # checked by base()
        if hasattr(args, "road") and (args.road is not None or given_road_options(args)):  # the commands with --road
            road = road_from(args, road)
        return road

    def finish(self, args: argparse.Namespace, resolved: Resolved) -> Resolved:
        """The case with its deck's road, built now."""
        road = self.deck_road(args)
        return resolved if road == resolved.case.road else Resolved(dataclasses.replace(resolved.case, road=road), resolved.given)

    def canonical(self, name: str) -> str:
        return name

    def assign(self, case: Any, assignments: list[str]) -> Any:
        return case.with_assignments(assignments) if assignments else case

    def with_values(self, case: Any, values: dict[str, Any]) -> Any:
        # The flags' values take --set's own path (each field's parser and rule).
        return case.with_assignments([f"{name}={value!r}" if isinstance(value, float) else f"{name}={value}" for name, value in values.items()])

    def get(self, case: Any, name: str) -> Any:
        if name == "speed":
            return case.passages[0].V * 3.6
        for owner in (case.structure, case.span):
            if name in {f.name for f in dataclasses.fields(owner)}:
                return getattr(owner, name)
        if hasattr(case, name):
            return getattr(case, name)
        return getattr(case.passages[0].vehicle, name)

    def names(self) -> set[str]:
        from wheelhop.analysis.studies.bridge_case import PASSAGE_FIELDS, TRAFFIC_FIELDS
        from wheelhop.model.physics.crossing import CrossingStructure
        from wheelhop.model.physics.span import Span
        from wheelhop.model.physics.vehicles import VEHICLES

        owners = (Span, CrossingStructure, *(cls for _, cls in VEHICLES.items()))
        return {f.name for cls in owners for f in dataclasses.fields(cls)} | set(TRAFFIC_FIELDS) | {"g", *PASSAGE_FIELDS}

    def sizes(self, args: argparse.Namespace, resolved: Resolved) -> list[Size]:
        """Modes, speeds, output points, stored values and the deck road's samples."""
        from wheelhop.model.traffic import Traffic

        case = resolved.case
        N = case.structure.N
        found = [Size("modes", N, resolved.source("N"))]
        found += [Size("speed", p.V * 3.6, resolved.source("speed")) for p in case.passages]
        tmax = Traffic(passages=case.passages, approach=case.approach, after=case.after, duration=case.duration, dt=case.dt).tmax(case.span.L)
        crossing = f"the crossing time ({', '.join(resolved.given[k] for k in ('L', 'speed') if k in resolved.given)})".replace(" ()", "")
        window = f"{resolved.given.get('duration') or crossing} / {resolved.source('dt')}"
        count = points(tmax, case.dt)
        states = 2 * N + sum(len(p.vehicle.crossing_states) for p in case.passages)
        found += [Size("output points", count, window), Size("result values", count * states, f"{window} x states")]
        found.append(Size("road samples", self.deck_road(args).sample_count(*deck_scenario(case)), "the deck's road"))
        return found


def _flat() -> Any:
    from wheelhop.analysis.studies.roads import RoadSpec

    return RoadSpec("flat")


def deck_scenario(case: Any, approach: float | None = None, entry: float | None = None) -> tuple[Any, Any]:
    """The scenario (and ISO 8608 settings) a bridge case builds its deck's road for, as
    :meth:`BridgeCase.traffic` does (``approach``, ``entry``: the first vehicle's, if changed)."""
    from wheelhop.analysis.studies.bridge_case import FASTEST
    from wheelhop.model.scenario import Bump, Scenario

    approach = case.approach if approach is None else approach
    entries = [p.entry for p in case.passages]
    if entry is not None:
        entries[0] = entry
    window = case.duration if case.duration is not None else max(entries) + case.after
    reach = approach + case.span.L + FASTEST * window
    return Scenario(V=1.0, tmax=reach + 1.0, bump=Bump(t0=approach)), None


def settings_text(path: str, flag: str = "--params") -> str:
    """The text of a settings file (given by ``flag``), refused if it cannot be read, is not TOML
    or holds no settings (an empty file, or one of comments only, would silently run the
    defaults); errors name the flag and the file."""
    from wheelhop.model.errors import ParameterError
    from wheelhop.model.fields import parse_toml
    from wheelhop.model.physics.parameters import read_text

    try:
        text = read_text(path)
        data = parse_toml(text, path)
    except ParameterError as exc:
        raise ParameterError(flag, path, exc.rule) from None
    if not data:
        raise ParameterError(flag, path, f"holds no settings: give the settings to change, or leave {flag} out to run the defaults")
    return text


def vehicle_table(path: str) -> dict[str, Any]:
    """The one ``[[vehicles]]`` table of a ``--vehicle FILE.toml`` (refused if the file holds
    anything else)."""
    from wheelhop.model.errors import ParameterError
    from wheelhop.model.fields import parse_toml

    data = parse_toml(settings_text(path, "--vehicle"), path)
    if set(data) != {"vehicles"} or not isinstance(data["vehicles"], list) or len(data["vehicles"]) != 1:
        raise ParameterError("--vehicle", path, "must hold one [[vehicles]] table and nothing else")
    return data["vehicles"][0]


CONFIG = ConfigKind()
BRIDGE = BridgeKind()


def case_from(args: argparse.Namespace) -> Resolved:
    """The command's case (``.case``; its kind is the parser's ``case_kind``) and how each field
    was given, its sizes (:func:`budget`) checked against the limits before any work."""
    kind = args.case_kind
    resolved = merge(args, kind)
    check_budget(args, budget(args, resolved))
    return kind.finish(args, resolved)


def budget(args: argparse.Namespace, resolved: Resolved) -> list[Size]:
    """The sizes of a command's work, measured before any: its case kind's, and those of its own
    options (its module's ``budget(args, resolved)``, if it declares one)."""
    own = getattr(args, "command_budget", None)
    return [*args.case_kind.sizes(args, resolved), *(own(args, resolved) if own is not None else ())]


__all__ = ["BRIDGE", "CONFIG", "BridgeKind", "ConfigKind", "budget", "case_from", "deck_scenario", "vehicle_table"]
