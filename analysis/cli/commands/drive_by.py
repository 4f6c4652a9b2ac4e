"""``wheelhop drive-by``: the bridge's frequencies from the spectra of a crossing vehicle's accelerations."""

from __future__ import annotations

import argparse
import math

from wheelhop.analysis.cli.cases import BRIDGE, case_from, deck_scenario
from wheelhop.analysis.cli.commands.bridge_options import add_bridge_case
from wheelhop.analysis.cli.flags import Resolved
from wheelhop.analysis.cli.limits import Size
from wheelhop.analysis.cli.option_rules import SEED, check_options
from wheelhop.analysis.cli.options import check_plot, road_classes
from wheelhop.analysis.cli.output import Output

HELP = "drive-by bridge frequencies: spectra of the crossing vehicle's accelerations"
KIND = BRIDGE


def setup(p: argparse.ArgumentParser) -> None:
    add_bridge_case(p)
    p.add_argument("--class", dest="road_class", choices=road_classes(), default="A", help="ISO 8608 class of the rough road (default A)")
    p.add_argument("--seed", type=int, default=0, help="seed of the rough road (default 0)")
    p.add_argument("--truck", type=float, default=300e3, metavar="N", help="the force crossing while the vehicle is parked [N] (default 300 kN)")


def budget(args: argparse.Namespace, resolved: Resolved) -> list[Size]:
    """The rough road's samples: the run on the ISO 8608 road starts at least 10 m before the
    span (see :func:`~wheelhop.analysis.studies.bridge.drive_by`)."""
    from wheelhop.analysis.studies.roads import RoadSpec

    case = resolved.case
    first = case.passages[0]
    back = first.V * (first.entry if first.path == "forward" else case.after)
    approach = max(case.approach, 10.0, back) if math.isfinite(back) else math.inf
    scenario, iso = deck_scenario(case, approach, max(first.entry, approach / first.V) if first.V > 0 else first.entry)
    return [Size("road samples", RoadSpec("iso8608", road_class=args.road_class).sample_count(scenario, iso), "the rough road (span and window)")]


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.bridge import drive_by, drive_by_json, format_drive_by
    from wheelhop.model.fields import quantity

    case = case_from(args).case
    check_options(args, seed=SEED, truck=quantity(300e3, "N", "the force crossing while the vehicle is parked"))
    check_plot(args)
    found = drive_by(case, args.road_class, args.seed, args.truck)
    if args.plot:
        from wheelhop.analysis.studies.bridge_plots import drive_by_figure
        from wheelhop.analysis.studies.plots import save_figure

        save_figure(drive_by_figure(found), args.plot)
    out.emit(args.json, lambda: drive_by_json(found), lambda: format_drive_by(found))
    return 0
