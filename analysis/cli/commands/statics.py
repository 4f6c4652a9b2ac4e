"""``wheelhop statics``: the static equilibrium, Eqs. (35)-(37)."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.options import check_plot
from wheelhop.analysis.cli.output import Output

HELP = "static equilibrium, Eqs. (35)-(37)"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    """No options of its own (those of every command: --set, --params, --json, --plot)."""


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.reports import format_statics
    from wheelhop.model.physics.statics import static_state

    config = case_from(args).case
    check_plot(args)
    state = static_state(config.params, config.structure)
    if args.plot:
        from wheelhop.analysis.studies.plots import save_figure, statics_figure

        save_figure(statics_figure(config.params, config.structure, state), args.plot)
    out.emit(args.json, lambda: state.as_dict(), lambda: format_statics(state, config.structure))
    return 0
