"""``wheelhop modes``: natural frequencies, damping and mode shapes of the linear model."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.options import add_modes, check_plot
from wheelhop.analysis.cli.output import Output

HELP = "natural frequencies, damping and mode shapes of the linear model"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    add_modes(p, "number of beam modes (0: rigid road)")
    p.add_argument("--flight", action="store_true", help="linearise the flight equations (s = 0) instead of contact")


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.modes import format_table, modes
    from wheelhop.model.linearise import linearise
    from wheelhop.model.physics.contact import ContactState

    config = case_from(args).case
    check_plot(args)
    state = ContactState.FLIGHT if args.flight else ContactState.CONTACT
    found = modes(linearise(config.params, config.structure, state), config.params)
    if args.plot:
        from wheelhop.analysis.studies.plots import modes_figure, save_figure

        save_figure(modes_figure(found, state), args.plot)
    out.emit(args.json, lambda: {"modes": [m.as_dict() for m in found], "contact": not args.flight, "N": config.structure.N},
             lambda: format_table(found, state, config.structure.N))  # fmt: skip
    return 0
