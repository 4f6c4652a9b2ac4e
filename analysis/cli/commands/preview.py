"""``wheelhop preview``: active suspension across the bump, every controller on the hybrid simulator."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.flags import field_flag
from wheelhop.analysis.cli.options import add_modes, add_speed, add_vehicle, check_plot
from wheelhop.analysis.cli.output import Output

HELP = (
    "active suspension across the bump: passive, skyhook, LQR, preview LQR, MPC, NMPC, OCP (every registered controller); "
    "a vehicle with axles (--vehicle): passive, the wheelbase preview LQR, NMPC and the OCP"
)
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    from wheelhop.analysis.studies.preview import CONTROLLERS

    add_speed(p)
    add_modes(p, "number of beam modes")
    p.add_argument("--controller", action="append", choices=CONTROLLERS.names(), help="a registered controller (repeatable; default: every one)")
    field_flag(p, "--u-max", "u_max", type=float, metavar="N", help="actuator force limit [N] (the u_max field)")
    field_flag(p, "--travel-max", "travel_max", type=float, metavar="M", help="suspension travel limit [m] (the travel_max field)")
    field_flag(p, "--q-min", "Q_min", type=float, metavar="N", help="tyre force that keeps the wheel on the road [N] (the Q_min field)")
    p.add_argument("--compiled", action="store_true", help="compile the OCP's and the NMPC's interval Functions (cached on disk)")
    add_vehicle(p, "the vehicle, an actuator at each axle; on the rigid road with --modes 0, else on the paper's beam")


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.preview import format_table, preview_study

    resolved = case_from(args)
    check_plot(args)
    if args.vehicle in (None, "quarter-car"):
        config, vehicle = resolved.case, None
    else:
        from wheelhop.analysis.cli.vehicles import vehicle_config

        vehicle, config = vehicle_config(args, resolved)
    from wheelhop.model.cache import default_cache
    from wheelhop.ocp.case import ControlCase

    case = ControlCase.build(
        config.params,
        config.scenario,
        config.structure,
        config.limits,
        config.weights,
        config.controller,
        args.compiled,
        default_cache,
        vehicle,  # type: ignore[arg-type]
    )
    if vehicle is not None:
        from wheelhop.analysis.studies.preview import check_controllers

        check_controllers(case, args.controller)
    rows, runs = preview_study(case, args.controller, default_cache)
    if args.plot:
        from wheelhop.analysis.studies.plots import save_figure

        if vehicle is None:
            from wheelhop.analysis.studies.plots import preview_figure

            save_figure(preview_figure(runs), args.plot)
        else:
            from wheelhop.analysis.studies.axle_preview_plot import axle_preview_figure

            save_figure(axle_preview_figure(runs, case), args.plot)
    if args.json:
        from wheelhop.model.physics.parameters import to_kmh

        extra = {} if vehicle is None else {"vehicle": args.vehicle, "axle_limits": case.describe_axles()}
        out.json({"controllers": rows, "speed_kmh": to_kmh(config.scenario.V), "limits": case.describe_limits(), **extra})
    elif vehicle is None:
        out.print(format_table(rows, config.scenario.V, case.limits))
    else:
        from wheelhop.analysis.studies.preview import format_axle_table

        out.print(format_axle_table(rows, case))
    return 0
