"""``wheelhop bode``: frequency responses from road height, rigid and deformable road."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.flags import Resolved
from wheelhop.analysis.cli.limits import Size
from wheelhop.analysis.cli.options import add_modes, add_speed, add_vehicle, check_plot
from wheelhop.analysis.cli.output import Output

HELP = "frequency responses from road height, rigid and deformable road"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    add_speed(p, "speed for the wavelength axis [km/h] (default 15); with --vehicle, also the axles' delay")
    add_modes(p, "number of beam modes of the deformable road")
    p.add_argument("--fmin", type=float, default=0.1, help="lowest frequency [Hz] (default 0.1)")
    p.add_argument("--fmax", type=float, default=100.0, help="highest frequency [Hz] (default 100)")
    p.add_argument("--points", type=int, default=1000, help="number of frequencies (default 1000)")
    # Not the field load_width (which --set load_width=consistent sets): the other width beside it.
    p.add_argument(
        "--load-width", dest="both_load_widths", action="store_true", help="also show the other load width (consistent beside the paper's)"
    )
    add_vehicle(p, "the responses of a vehicle with axles on the rigid road (body, pitch, each axle's tyre force; the exact wheelbase delay)")
    p.add_argument(
        "--point", type=float, metavar="X", help="with --vehicle: also the body's acceleration X m ahead of its centre of gravity (behind: < 0)"
    )


def budget(args: argparse.Namespace, resolved: Resolved) -> list[Size]:
    """The frequencies."""
    return [Size("output points", args.points, "--points", "choose fewer --points")]


def run(args: argparse.Namespace, out: Output) -> int:
    import math

    import numpy as np

    from wheelhop.analysis.studies.frequency import bode_study, format_peaks
    from wheelhop.model.errors import ParameterError

    resolved = case_from(args)
    config = resolved.case
    if not 0 < args.fmin < args.fmax:
        raise ParameterError("--fmin/--fmax", (args.fmin, args.fmax), "must satisfy 0 < fmin < fmax [Hz]")
    if not 2 <= args.points <= 100_000:
        raise ParameterError("--points", args.points, "must be from 2 to 100000")
    if args.vehicle is None:
        for given, flag in ((args.point, "--point"),):
            if given is not None:
                raise ParameterError(flag, given, "applies to --vehicle only")
        check_plot(args)
        f = np.geomspace(args.fmin, args.fmax, args.points)
        study = bode_study(config.params, config.structure, f, config.scenario.V, args.both_load_widths)
        if args.plot:
            from wheelhop.analysis.studies.plots import bode_figure, save_figure

            save_figure(bode_figure(f, study["responses"], config.scenario.V), args.plot)
        out.emit(args.json, lambda: {k: v for k, v in study.items() if k != "responses"}, lambda: format_peaks(study))
        return 0
    from wheelhop.analysis.cli.vehicles import vehicle_config
    from wheelhop.analysis.studies.axle_bode import axle_bode_study

    if config.structure.N and "N" in resolved.given:
        raise ParameterError(resolved.given["N"], config.structure.N, "a vehicle's frequency responses are on the rigid road: give 0 or leave it out")
    if args.both_load_widths:
        raise ParameterError("--load-width", True, "applies to the quarter car on the deformable road")
    if args.point is not None and not math.isfinite(args.point):
        raise ParameterError("--point", args.point, "must be finite [m]")
    vehicle, config = vehicle_config(args, resolved)
    check_plot(args)
    f = np.geomspace(args.fmin, args.fmax, args.points)
    study = axle_bode_study(vehicle, f, config.scenario.V, args.point)
    if args.plot:
        from wheelhop.analysis.studies.axle_plots import axle_bode_figure
        from wheelhop.analysis.studies.plots import save_figure

        save_figure(axle_bode_figure(study, args.vehicle), args.plot)
    out.emit(args.json, lambda: {**{k: v for k, v in study.items() if k != "responses"}, "vehicle": args.vehicle},
             lambda: format_peaks(study))  # fmt: skip
    return 0
