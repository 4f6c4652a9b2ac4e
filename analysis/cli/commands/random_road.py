"""``wheelhop random-road``: ISO 8608 random road: Lyapunov RMS, loss of contact, Monte Carlo."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.flags import Resolved
from wheelhop.analysis.cli.limits import Size, points
from wheelhop.analysis.cli.option_rules import COUNT, SEED, check_options
from wheelhop.analysis.cli.options import add_modes, add_speed, add_vehicle, check_plot, road_classes
from wheelhop.analysis.cli.output import Output

HELP = "ISO 8608 random road: Lyapunov RMS, loss of contact, Monte Carlo"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    p.add_argument("--class", dest="road_class", choices=road_classes(), default="C", help="ISO 8608 class (default C)")
    add_speed(p, "speed [km/h] (default 15)")
    add_modes(p, "number of beam modes")
    p.add_argument("--runs", type=int, default=4, help="Monte Carlo runs (default 4)")
    p.add_argument("--duration", type=float, default=30.0, help="analysed seconds per run (default 30)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first profile (default 0)")
    add_vehicle(p, "a vehicle with axles on the rigid random road: the RMS with the axles' correlated inputs (exact delays) beside Monte Carlo")


def budget(args: argparse.Namespace, resolved: Resolved) -> list[Size]:
    """The runs, each run's output points and its road's samples (settle time included)."""
    import inspect

    from wheelhop.analysis.studies.random_road import monte_carlo

    config = resolved.case
    window = inspect.signature(monte_carlo).parameters["settle"].default + args.duration
    dx = config.iso8608.dx
    return [Size("runs", args.runs, "--runs"), Size("output points", points(window, config.scenario.dt), "--duration / dt"),
            Size("result values", points(window, config.scenario.dt) * (4 + 2 * config.structure.N), "--duration / dt x states"),
            Size("road samples", points(config.scenario.V * window, dx), "--duration x speed / dx", "choose a shorter --duration")]  # fmt: skip


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.random_road import RoadSpectrum, format_study, random_road_study
    from wheelhop.model.fields import quantity

    resolved = case_from(args)
    config = resolved.case
    check_options(args, runs=COUNT, duration=quantity(30.0, "s", "analysed seconds per run"), seed=SEED)
    if args.vehicle is not None:
        return _run_vehicle(args, resolved, out)
    check_plot(args)
    road = RoadSpectrum(args.road_class, config.scenario.V, config.iso8608)
    study = random_road_study(config.params, road, config.structure, args.runs, args.duration, args.seed, dt=config.scenario.dt)
    if args.plot:
        from wheelhop.analysis.studies.plots import random_road_figure, save_figure

        save_figure(random_road_figure(config.params, config.structure, road, study), args.plot)
    out.emit(args.json, lambda: study, lambda: format_study(study))
    return 0


def _run_vehicle(args: argparse.Namespace, resolved: Resolved, out: Output) -> int:
    """A vehicle with axles on the rigid random road (:mod:`wheelhop.analysis.studies.axle_random_road`)."""
    from wheelhop.analysis.cli.vehicles import vehicle_config
    from wheelhop.analysis.studies.axle_random_road import axle_random_road_study, format_axle_study
    from wheelhop.analysis.studies.random_road import RoadSpectrum
    from wheelhop.model.errors import ParameterError

    if resolved.case.structure.N and "N" in resolved.given:
        raise ParameterError(resolved.given["N"], resolved.case.structure.N, "a vehicle rides the random road rigid: give 0 or leave it out")
    vehicle, config = vehicle_config(args, resolved)
    check_plot(args)
    road = RoadSpectrum(args.road_class, config.scenario.V, config.iso8608)
    study = axle_random_road_study(vehicle, config.params, road, args.runs, args.duration, args.seed, dt=config.scenario.dt)
    if args.plot:
        from wheelhop.analysis.studies.axle_plots import axle_random_road_figure
        from wheelhop.analysis.studies.plots import save_figure

        save_figure(axle_random_road_figure(vehicle, road, study, args.vehicle), args.plot)
    out.emit(args.json, lambda: {**study, "vehicle": args.vehicle}, lambda: format_axle_study(study))
    return 0
