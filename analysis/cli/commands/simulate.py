"""``wheelhop simulate``: one run with loss of contact."""

from __future__ import annotations

import argparse
from typing import Any

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.options import add_contact, add_road, add_run, add_vehicle, check_plot, road_from, solver_from
from wheelhop.analysis.cli.output import Output

HELP = "simulate one run with loss of contact"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    add_run(p)
    add_contact(p)
    add_vehicle(p, "a vehicle with axles instead of the quarter car, on the same road: the rigid road (--modes 0) or the paper's beam under it")
    p.add_argument("--save", metavar="FILE", help="write the result to .npz or .csv")
    add_road(p)


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.progress import time_progress
    from wheelhop.analysis.studies.reports import format_run
    from wheelhop.model.errors import ParameterError
    from wheelhop.model.files import check_writable
    from wheelhop.model.solvers.simulate import simulate

    resolved = case_from(args)
    if args.vehicle is not None:
        return _run_vehicle(args, resolved, out)
    config = resolved.case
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


def crossing_solver(args: argparse.Namespace) -> Any:
    """The solver of a vehicle with axles' run: ``--method`` (one that runs crossings), else the
    crossing model's own choice (None)."""
    from wheelhop.model.errors import ParameterError
    from wheelhop.model.solvers.base import Capability

    if args.method == "auto" and not args.compiled and args.events is None:
        return None
    solver = solver_from(args)
    if Capability.CROSSINGS not in type(solver).capabilities:
        flag, value = ("--compiled", True) if args.compiled else ("--method", args.method)
        raise ParameterError(flag, value, "does not run a vehicle with axles (choose idas, cvodes or exponential)")
    return solver


def _run_vehicle(args: argparse.Namespace, resolved: Any, out: Output) -> int:
    """A vehicle with axles on the road the options describe (see
    :mod:`wheelhop.analysis.studies.axle_run`)."""
    from wheelhop.analysis.cli.vehicles import vehicle_config
    from wheelhop.analysis.studies.axle_run import axle_scenario, axle_summary, format_axle_run, run_axles
    from wheelhop.analysis.studies.progress import time_progress
    from wheelhop.model.errors import ParameterError

    vehicle, config = vehicle_config(args, resolved)
    if args.save:
        raise ParameterError("--save", args.save, "applies to the quarter car (a vehicle's run is summarised by --json)")
    if config.structure.static_correction:
        raise ParameterError("--set truncation", "static", "applies to the quarter car, not to a vehicle with axles")
    solver = crossing_solver(args)
    scenario = axle_scenario(road_from(args), config.scenario, config.iso8608, vehicle)
    check_plot(args)
    s = config.structure
    with time_progress(scenario.tmax, f"simulate {args.vehicle} ({args.contact})") as progress:
        result = run_axles(vehicle, config.params, s.N, scenario, pressure_law=s.pressure_law, load_width=s.load_width, contact=args.contact,
                           solver=solver, progress=progress)  # fmt: skip
    summary = axle_summary(result, args.contact, scenario.profile.describe(), args.vehicle)
    if args.plot:
        from wheelhop.analysis.studies.axle_plots import axle_run_figure
        from wheelhop.analysis.studies.plots import save_figure

        save_figure(axle_run_figure(result, summary), args.plot)
    out.emit(args.json, lambda: summary, lambda: format_axle_run(summary))
    return 0
