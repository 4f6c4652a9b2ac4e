"""``wheelhop liftoff-map``: where the wheel leaves the road over speed and bump height (or another field)."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.exits import EXIT_FAILED
from wheelhop.analysis.cli.flags import Resolved, refuse_given
from wheelhop.analysis.cli.limits import Size
from wheelhop.analysis.cli.options import add_contact, add_modes, add_vehicle, add_workers, check_plot, workers_from
from wheelhop.analysis.cli.output import Output
from wheelhop.analysis.cli.vehicles import check_study_axes, run_setup

HELP = "where the wheel leaves the road over speed and bump height (or another field)"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    p.add_argument("--speeds", default="5:30:5", metavar="START:STOP:STEP", help="speeds [km/h] (default 5:30:5)")
    p.add_argument("--param", default="hE", help="second axis: hE (default) or any field, e.g. c2")
    p.add_argument("--range", dest="values", metavar="START:STOP:STEP", help="values of --param (default 0.01:0.20:0.01 for hE)")
    p.add_argument("--tol", type=float, default=1e-3, help="bisection tolerance of the onset (default 0.001, i.e. 1 mm for hE)")
    add_modes(p, "number of beam modes")
    add_contact(p, switching_only=True)
    add_workers(p)
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster")
    p.add_argument("--compiled", action="store_true", help="use the compiled fast path")
    add_vehicle(p, "a vehicle with axles instead of the quarter car (the map adds which axle leaves the road first)")


def _axes(args: argparse.Namespace) -> tuple[tuple[float, ...], tuple]:
    """The speeds and the values of --param."""
    from wheelhop.analysis.studies.sweep import parse_range
    from wheelhop.model.errors import ParameterError

    speeds = parse_range("speed", args.speeds, "--speeds").values
    default = "0.01:0.20:0.01" if args.param == "hE" else None
    if args.values is None and default is None:
        raise ParameterError("--range", None, f"is required with --param {args.param}")
    return speeds, parse_range(args.param, args.values or default, "--range").values


def budget(args: argparse.Namespace, resolved: Resolved) -> list[Size]:
    """A bisection per cell (speeds x values), the workers, the largest speed."""
    speeds, values = _axes(args)
    found = [Size("runs", len(speeds) * len(values), "--speeds x --range (the map's cells)"), Size("speed", max(speeds), "--speeds")]
    workers = workers_from(args)  # refused beside --scheduler
    return found + ([Size("workers", workers, "--workers")] if args.scheduler is None else [])


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.liftoff_map import format_map, liftoff_map
    from wheelhop.analysis.studies.parallel import ALIASES, check_workers, connect
    from wheelhop.analysis.studies.roads import RoadSpec

    resolved = case_from(args)
    speeds, values = _axes(args)
    refuse_given(resolved, {"V": "--speeds", ALIASES.get(args.param, args.param): f"--param {args.param}"})
    setup = run_setup(args, resolved, RoadSpec())
    check_study_axes(setup, [args.param], "--param")
    check_plot(args)
    client = connect(args.scheduler) if args.scheduler else None
    if client is None:
        check_workers(workers_from(args))
    try:
        found = liftoff_map(setup, speeds, args.param, values, args.tol, workers_from(args), client)
    finally:
        if client is not None:
            client.close()
    if args.plot:
        from wheelhop.analysis.studies.plots import liftoff_map_figure, save_figure

        save_figure(liftoff_map_figure(found), args.plot)
    out.emit(args.json, lambda: found, lambda: format_map(found, args.contact))
    return EXIT_FAILED if found["failures"] else 0
