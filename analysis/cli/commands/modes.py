"""``wheelhop modes``: natural frequencies, damping and mode shapes of the linear model."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.options import add_modes, add_vehicle, check_plot
from wheelhop.analysis.cli.output import Output

HELP = "natural frequencies, damping and mode shapes of the linear model"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    add_modes(p, "number of beam modes (0: rigid road)")
    p.add_argument("--flight", action="store_true", help="linearise the flight equations (s = 0) instead of contact")
    add_vehicle(
        p, "the modes of a vehicle with axles (bounce, pitch, each axle's hop; on the paper's road, --modes N > 0, the beam's 2N modes under it)"
    )


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.modes import format_table, modes
    from wheelhop.model.linearise import linearise
    from wheelhop.model.physics.contact import ContactState

    resolved = case_from(args)
    config = resolved.case
    state = ContactState.FLIGHT if args.flight else ContactState.CONTACT
    if args.vehicle is not None:
        from wheelhop.analysis.cli.vehicles import vehicle_config
        from wheelhop.analysis.studies.axle_modes import axle_modes
        from wheelhop.model.errors import ParameterError

        if args.flight:
            raise ParameterError("--flight", True, "applies to the quarter car (a vehicle's modes are with every tyre in contact)")
        vehicle, config = vehicle_config(args, resolved)
        check_plot(args)
        s = config.structure
        found = axle_modes(vehicle, config.params, s.N, pressure_law=s.pressure_law, load_width=s.load_width)
        title = f"{args.vehicle}, every tyre in contact"
    else:
        check_plot(args)
        found = modes(linearise(config.params, config.structure, state), config.params)
        title = state
    if args.plot:
        from wheelhop.analysis.studies.plots import modes_figure, save_figure

        save_figure(modes_figure(found, title), args.plot)
    extra = {} if args.vehicle is None else {"vehicle": args.vehicle, "beam_modes": 2 * config.structure.N}
    out.emit(args.json, lambda: {"modes": [m.as_dict() for m in found], "contact": not args.flight, "N": config.structure.N, **extra},
             lambda: format_table(found, title, config.structure.N))  # fmt: skip
    return 0
