"""The two kinds of case a command builds (:func:`~wheelhop.analysis.cli.flags.merge` fills them):
a :class:`Config` for the quarter-car commands, a bridge case for ``bridge`` and ``drive-by``."""

from __future__ import annotations

import argparse
import dataclasses
from typing import Any

from wheelhop.analysis.cli.flags import Resolved, merge, named
from wheelhop.analysis.cli.limits import check_size


class ConfigKind:
    """A :class:`~wheelhop.analysis.studies.config.Config`, from ``--params FILE`` (TOML)."""

    def base(self, args: argparse.Namespace) -> Any:
        from wheelhop.analysis.studies.config import Config

        if not getattr(args, "params", None):
            return Config()
        with named(args.params, ": "):
            return Config.load(args.params)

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

    def check_sizes(self, args: argparse.Namespace, resolved: Resolved) -> None:
        config = resolved.case
        check_size(args, "N", config.structure.N, resolved.source("N"))
        check_size(args, "output points", round(config.scenario.tmax / config.scenario.dt), "tmax / dt")


class BridgeKind:
    """A :class:`~wheelhop.analysis.studies.bridge_case.BridgeCase`, from ``--params FILE`` (a
    bridge file) and ``--vehicles FILE`` or ``--vehicle KIND`` (which replace the file's vehicles).
    Its fields are those ``--set`` reads: the span's, the structure's, the run's, the vehicles'
    (``speed`` in km/h, every vehicle's)."""

    def base(self, args: argparse.Namespace) -> Any:
        from wheelhop.analysis.studies.bridge_case import BridgeCase, passage_from
        from wheelhop.model.errors import ParameterError
        from wheelhop.model.fields import parse_toml
        from wheelhop.model.physics.parameters import read_text
        from wheelhop.model.physics.vehicle_library import AXLE_LIBRARY
        from wheelhop.model.physics.vehicles import VEHICLES

        case = BridgeCase.load(args.params) if getattr(args, "params", None) else BridgeCase()
        vehicles, vehicle = getattr(args, "vehicles", None), getattr(args, "vehicle", None)
        if vehicles and vehicle:
            raise ParameterError("--vehicle", vehicle, "and --vehicles both name the vehicles: give one")
        if vehicles:
            data = parse_toml(read_text(vehicles), vehicles)
            if set(data) != {"vehicles"} or not data["vehicles"]:
                raise ParameterError("--vehicles", vehicles, "must hold [[vehicles]] tables and nothing else")
            case = dataclasses.replace(case, passages=tuple(passage_from(v, f"{vehicles}: vehicles[{i}]") for i, v in enumerate(data["vehicles"])))
        if vehicle and vehicle.endswith(".toml"):  # one vehicle's [[vehicles]] table
            data = parse_toml(read_text(vehicle), vehicle)
            if set(data) != {"vehicles"} or len(data["vehicles"]) != 1:
                raise ParameterError("--vehicle", vehicle, "must hold one [[vehicles]] table and nothing else")
            case = dataclasses.replace(case, passages=(passage_from(data["vehicles"][0], f"{vehicle}: vehicles[0]"),))
        elif vehicle:
            if vehicle not in AXLE_LIBRARY and vehicle not in VEHICLES:
                raise ParameterError("--vehicle", vehicle, f"must be a FILE.toml or one of {', '.join((*VEHICLES.names(), *AXLE_LIBRARY.names()))}")
            built = AXLE_LIBRARY[vehicle]() if vehicle in AXLE_LIBRARY else VEHICLES[vehicle]()
            case = dataclasses.replace(case, passages=(dataclasses.replace(case.passages[0], vehicle=built),))
        return case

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

    def check_sizes(self, args: argparse.Namespace, resolved: Resolved) -> None:
        case = resolved.case
        check_size(args, "N", case.structure.N, resolved.source("N"))
        for p in case.passages:
            check_size(args, "speed", p.V * 3.6, resolved.source("speed"))


CONFIG = ConfigKind()
BRIDGE = BridgeKind()


def case_from(args: argparse.Namespace) -> Resolved:
    """The command's case (``.case``; its kind is the parser's ``case_kind``) and how each field
    was given, its sizes checked against the limits."""
    kind = args.case_kind
    resolved = merge(args, kind)
    kind.check_sizes(args, resolved)
    return resolved


__all__ = ["BRIDGE", "CONFIG", "BridgeKind", "ConfigKind", "case_from"]
