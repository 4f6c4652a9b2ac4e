"""``wheelhop table1``: the paper's Table 1 and Figs. 7-8, beside the printed values."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.options import add_method, check_plot, solver_from
from wheelhop.analysis.cli.output import Output

HELP = "the paper's Table 1 and Figs. 7-8, beside the printed values"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    add_method(p)


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.table1 import WHY_YES_DIFFERS, format_table, table1
    from wheelhop.model.errors import ParameterError

    resolved = case_from(args)
    if "V" in resolved.given:
        raise ParameterError(resolved.source("V"), None, "table1 runs at Table 1's six speeds (5-30 km/h): the speed cannot be set")
    config = resolved.case
    check_plot(args)
    rows = table1(config.params, config.structure, config.scenario, solver=solver_from(args))
    if args.plot:
        from wheelhop.analysis.studies.plots import save_figure, table1_figure

        save_figure(table1_figure(rows), args.plot)
    out.emit(args.json, lambda: {"rows": [r.as_dict() for r in rows], "note": WHY_YES_DIFFERS}, lambda: format_table(rows))
    return 0
