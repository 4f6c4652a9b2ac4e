"""``wheelhop simulate``: one run with loss of contact."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.options import add_contact, add_road, add_run, check_plot, road_from, solver_from
from wheelhop.analysis.cli.output import Output

HELP = "simulate one run with loss of contact"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    add_run(p)
    add_contact(p)
    p.add_argument("--save", metavar="FILE", help="write the result to .npz or .csv")
    add_road(p)


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.progress import time_progress
    from wheelhop.analysis.studies.reports import format_run
    from wheelhop.model.errors import ParameterError
    from wheelhop.model.files import check_writable
    from wheelhop.model.solvers.simulate import simulate

    config = case_from(args).case
    road = road_from(args)
    solver = solver_from(args)
    scenario = road.scenario(config.scenario, config.iso8608)
    if args.save:
        if not args.save.lower().endswith((".npz", ".csv")):
            raise ParameterError("--save", args.save, "must end in .npz or .csv")
        check_writable(args.save)
    check_plot(args)
    setup = dict(structure=config.structure, solver=solver)
    with time_progress(scenario.tmax, f"simulate ({args.contact})") as progress:
        result = simulate(config.params, scenario, contact=args.contact, progress=progress, **setup)
    if args.save:
        result.save(args.save)
    if args.plot:
        from wheelhop.analysis.studies.plots import save_figure, simulation_figure

        bonded = result
        if args.contact != "bonded":
            with time_progress(scenario.tmax, "simulate (bonded, for the figure)") as progress:
                bonded = simulate(config.params, scenario, contact="bonded", progress=progress, **setup)
        save_figure(simulation_figure(result, bonded), args.plot)
    out.emit(args.json, lambda: result.summary(), lambda: format_run(result))
    return 0
