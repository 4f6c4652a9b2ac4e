"""``--vehicle NAME|FILE.toml`` on the quarter car's commands: the vehicle with axles it names."""

from __future__ import annotations

import argparse
from typing import Any


def axle_vehicle_from(args: argparse.Namespace, config: Any) -> tuple[Any, float | None]:
    """The vehicle with axles ``--vehicle`` names (None without it) and the speed its file gives
    [km/h] (None if none): a built-in vehicle, a file's ``[[vehicles]]`` table (of a vehicle with
    axles, a built-in name or the quarter car), or ``quarter-car``: the configuration's quarter car
    (``--set m1=...``) as the vehicle of one axle under its centre of gravity
    (:func:`~wheelhop.analysis.studies.axle_run.quarter_car_axles`)."""
    from wheelhop.analysis.cli.cases import vehicle_table
    from wheelhop.analysis.studies.axle_run import quarter_car_axles
    from wheelhop.analysis.studies.bridge_case import passage_from
    from wheelhop.model.errors import ParameterError
    from wheelhop.model.physics.axles import BodiesOnAxles
    from wheelhop.model.physics.parameters import Vehicle
    from wheelhop.model.physics.vehicle_library import built_in

    text = getattr(args, "vehicle", None)
    if text is None:
        return None, None
    speed = None
    if text.endswith(".toml"):
        table = vehicle_table(text)
        for key in ("entry", "path"):
            if key in table:
                raise ParameterError(f"{text}: vehicles[0] {key}", table[key], "applies to a bridge crossing only")
        vehicle = passage_from(table, f"{text}: vehicles[0]").vehicle
        speed = table.get("speed")
    elif text == "quarter-car":
        vehicle = config.params.vehicle
    else:
        vehicle = built_in(text)
    if isinstance(vehicle, Vehicle):
        vehicle = quarter_car_axles(vehicle)
    if not isinstance(vehicle, BodiesOnAxles):
        raise ParameterError("--vehicle", text, "must be a vehicle with axles or the quarter car (the other kinds run on a bridge only)")
    return vehicle, speed


def vehicle_config(args: argparse.Namespace, resolved: Any) -> tuple[Any, Any]:
    """(the vehicle with axles, the configuration): the configuration's speed is the vehicle
    file's where the command line gives none (``--speed``, ``--set V``)."""
    from wheelhop.model.physics.parameters import from_kmh

    config = resolved.case
    vehicle, speed = axle_vehicle_from(args, config)
    if speed is not None and "V" not in resolved.given:
        config = config.with_values(V=from_kmh(speed))
    return vehicle, config


def run_setup(args: argparse.Namespace, resolved: Any, road: Any) -> Any:
    """The :class:`~wheelhop.analysis.studies.parallel.RunSetup` of a study's runs (a sweep, a
    lift-off map): the quarter car's, or with ``--vehicle`` the vehicle's
    (:class:`~wheelhop.analysis.studies.axle_sweep.AxleRunSetup`)."""
    from wheelhop.analysis.cli.options import solver_from
    from wheelhop.analysis.studies.parallel import RunSetup

    if getattr(args, "vehicle", None) is None:
        return RunSetup(resolved.case, road, args.contact, solver_from(args))
    from wheelhop.analysis.studies.axle_sweep import AxleRunSetup

    vehicle, config = vehicle_config(args, resolved)
    return AxleRunSetup(config, road, args.contact, solver_from(args), vehicle=vehicle)


def check_study_axes(setup: Any, names: list[str], option: str) -> None:
    """Refuse a varied name that is a vehicle's value (``k_tyre_1``) where the study has no vehicle
    with axles, or that this vehicle does not have (``k_tyre_3`` of a two-axle truck)."""
    from wheelhop.analysis.studies.axle_sweep import AxleRunSetup, vehicle_field_metadata, vehicle_fields
    from wheelhop.analysis.studies.config import Config
    from wheelhop.model.errors import ParameterError

    own = vehicle_fields(setup.vehicle) if isinstance(setup, AxleRunSetup) else ()
    for name in names:
        if name in own or name == "speed" or name in Config.names() or vehicle_field_metadata(name) is None:
            continue
        rule = f"is not a value of this vehicle ({', '.join(own)})" if own else "is a value of a vehicle with axles: give --vehicle"
        raise ParameterError(option, name, rule)
