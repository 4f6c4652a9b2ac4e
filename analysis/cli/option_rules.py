"""The rules of the options that set no field of a case (a seed, a number of runs, a force, a
duration), written as fields are (:func:`~wheelhop.model.fields.integer`,
:func:`~wheelhop.model.fields.quantity`) and checked by the fields' own check, each named by the
option as typed (``--seed = -1: must be an integer >= 0``)."""

from __future__ import annotations

import argparse
import dataclasses

from wheelhop.model.fields import check_value, integer

#: A random generator's seed.
SEED = integer(0, "seed of a random generator")
#: A number of things (runs, modes), at least one.
COUNT = integer(1, "a number of things, at least one", minimum=1)


def check_options(args: argparse.Namespace, **rules: dataclasses.Field) -> None:
    """Check each option ``dest=rule`` of ``args`` by the rule's metadata (a field's); a value
    that breaks it raises ParameterError naming the option as typed."""
    names = getattr(args, "option_names", {})
    for dest, rule in rules.items():
        check_value(names.get(dest, "--" + dest.replace("_", "-")), getattr(args, dest), dict(rule.metadata))
