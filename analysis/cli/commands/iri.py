"""``wheelhop iri``: the International Roughness Index (ASTM E1926) of a measured profile."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.options import check_plot
from wheelhop.analysis.cli.output import Output

HELP = "International Roughness Index (ASTM E1926) of a measured profile"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    p.add_argument("profile", metavar="PROFILE.csv", help="measured profile, columns distance_m,height_m")
    p.add_argument("--segment", type=float, metavar="M", help="also report the IRI of segments this long [m]")


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.iri import format_result, iri
    from wheelhop.model.physics.roads import read_profile_csv

    config = case_from(args).case
    _only_the_golden_car(args)
    check_plot(args)
    profile = read_profile_csv(args.profile)
    result = iri(*profile, segment=args.segment, car=config.golden_car)
    if args.plot:
        from wheelhop.analysis.studies.plots import iri_figure, save_figure

        save_figure(iri_figure(result, profile=profile), args.plot)
    out.emit(args.json, lambda: result.as_dict(), lambda: format_result(result))
    return 0


def _only_the_golden_car(args: argparse.Namespace) -> None:
    """The IRI is defined by its golden car alone: a ``--set`` of another field is refused, and a
    ``--params`` file's other sections are said to be ignored."""
    import dataclasses
    import tomllib
    import warnings

    from wheelhop.analysis.studies.iri import GoldenCar
    from wheelhop.model.errors import ParameterError, WheelhopWarning

    own = {f.name for f in dataclasses.fields(GoldenCar)}
    for item in args.assignments:
        name = item.partition("=")[0].strip()
        if name not in own:
            raise ParameterError(f"--set {name}", None, f"does not apply to the IRI, whose car is the golden car ({', '.join(sorted(own))})")
    if args.params:
        with open(args.params, "rb") as fh:
            others = sorted(k for k in tomllib.load(fh) if k != "golden_car")
        if others:
            warnings.warn(f"{args.params}: the IRI uses only the [golden_car] section; {', '.join(others)} ignored", WheelhopWarning, stacklevel=2)
