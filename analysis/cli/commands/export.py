"""``wheelhop export``: the symbolic model as casadi, c, npz, mat, json or txt."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.options import add_vehicle, check_plot
from wheelhop.analysis.cli.output import Output

HELP = "export the symbolic model (casadi, c, npz, mat, json, txt); a vehicle with axles: its M, C, K, F (casadi, npz, json)"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    from wheelhop.model.export import EXPORT_FORMATS

    p.add_argument("--format", required=True, choices=EXPORT_FORMATS)
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    add_vehicle(p, "export the M, C, K, F of this vehicle with axles on the rigid road instead of the quarter car's model")


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.model.export import export_model
    from wheelhop.model.files import check_folder

    resolved = case_from(args)
    config = resolved.case
    vehicle = None
    if args.vehicle not in (None, "quarter-car"):
        from wheelhop.analysis.cli.vehicles import vehicle_config
        from wheelhop.model.axle_export import AXLE_EXPORT_FORMATS
        from wheelhop.model.errors import ParameterError

        vehicle, _ = vehicle_config(args, resolved)
        if args.format not in AXLE_EXPORT_FORMATS:
            raise ParameterError("--format", args.format, f"must be one of {', '.join(AXLE_EXPORT_FORMATS)} with --vehicle")
    check_folder(args.out)
    check_plot(args)
    if vehicle is None:
        paths = export_model(config.params, args.format, args.out, config.structure)
    else:
        from wheelhop.model.axle_export import export_axle_vehicle

        paths = export_axle_vehicle(vehicle, args.format, args.out, config.params.g)
    if args.plot:
        from wheelhop.analysis.studies.plots import axle_matrices_figure, matrices_figure, save_figure

        save_figure(matrices_figure(config.params, config.structure) if vehicle is None else axle_matrices_figure(vehicle), args.plot)
    if args.json:
        out.json({"format": args.format, "files": [str(p) for p in paths]})
    else:
        for path in paths:
            out.print(str(path))
    return 0
