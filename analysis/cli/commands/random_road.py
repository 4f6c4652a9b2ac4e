"""``wheelhop random-road``: ISO 8608 random road: Lyapunov RMS, loss of contact, Monte Carlo."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.flags import Resolved
from wheelhop.analysis.cli.limits import Size, points
from wheelhop.analysis.cli.option_rules import COUNT, SEED, check_options
from wheelhop.analysis.cli.options import add_modes, add_speed, check_plot, road_classes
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

    config = case_from(args).case
    check_options(args, runs=COUNT, duration=quantity(30.0, "s", "analysed seconds per run"), seed=SEED)
    check_plot(args)
    road = RoadSpectrum(args.road_class, config.scenario.V, config.iso8608)
    study = random_road_study(config.params, road, config.structure, args.runs, args.duration, args.seed, dt=config.scenario.dt)
    if args.plot:
        from wheelhop.analysis.studies.plots import random_road_figure, save_figure

        save_figure(random_road_figure(config.params, config.structure, road, study), args.plot)
    out.emit(args.json, lambda: study, lambda: format_study(study))
    return 0
