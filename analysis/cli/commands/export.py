"""``wheelhop export``: the symbolic model as casadi, c, npz, mat, json or txt."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.options import check_plot
from wheelhop.analysis.cli.output import Output

HELP = "export the symbolic model (casadi, c, npz, mat, json, txt)"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    from wheelhop.model.export import EXPORT_FORMATS

    p.add_argument("--format", required=True, choices=EXPORT_FORMATS)
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.model.export import export_model
    from wheelhop.model.files import check_folder

    config = case_from(args).case
    check_folder(args.out)
    check_plot(args)
    paths = export_model(config.params, args.format, args.out, config.structure)
    if args.plot:
        from wheelhop.analysis.studies.plots import matrices_figure, save_figure

        save_figure(matrices_figure(config.params, config.structure), args.plot)
    if args.json:
        out.json({"format": args.format, "files": [str(p) for p in paths]})
    else:
        for path in paths:
            out.print(str(path))
    return 0
