"""``wheelhop convergence``: T_LC and RMS values for N = 1..20 beam modes."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.flags import Resolved
from wheelhop.analysis.cli.limits import Size, points
from wheelhop.analysis.cli.option_rules import COUNT, check_options
from wheelhop.analysis.cli.options import add_contact, add_speed, check_plot
from wheelhop.analysis.cli.output import Output

HELP = "T_LC and RMS values for N = 1..20 beam modes"
KIND = CONFIG
#: The N the paper uses.
PAPER_N = 5


def setup(p: argparse.ArgumentParser) -> None:
    p.add_argument("--max-modes", type=int, default=20, metavar="N", help="largest N (default 20)")
    add_speed(p)
    add_contact(p, switching_only=True)
    p.add_argument("--static-correction", action="store_true", help="also run each N with the modes above it kept quasi-statically")


def budget(args: argparse.Namespace, resolved: Resolved) -> list[Size]:
    """Each N up to --max-modes is a run."""
    scenario = resolved.case.scenario
    return [Size("modes", args.max_modes, "--max-modes"),
            Size("result values", points(scenario.tmax, scenario.dt) * (4 + 2 * args.max_modes), "tmax / dt x states of --max-modes")]  # fmt: skip


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.convergence import convergence, format_table

    config = case_from(args).case
    check_options(args, max_modes=COUNT)
    check_plot(args)
    rows = convergence(config.params, config.structure, config.scenario, range(1, args.max_modes + 1), contact=args.contact,
                       static_correction=args.static_correction)  # fmt: skip
    if args.plot:
        from wheelhop.analysis.studies.plots import convergence_figure, save_figure

        save_figure(convergence_figure(rows, args.max_modes, PAPER_N), args.plot)
    out.emit(args.json, lambda: {"rows": rows, "reference_N": args.max_modes, "paper_N": PAPER_N},
             lambda: format_table(rows, config.scenario.V, args.contact, args.max_modes, PAPER_N))  # fmt: skip
    return 0
