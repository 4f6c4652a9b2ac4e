"""The size budget of every command: sizes above which a command takes minutes or gigabytes.

Every command's case goes through :func:`~wheelhop.analysis.cli.cases.case_from`, which measures
it before any work: the case kind's sizes (:meth:`sizes` of the kinds in ``cases.py``: modes,
output points, result values, the road's samples) and the command's own (its module's ``budget``:
runs, workers, ...), each a :class:`Size` naming how the user gave it. :func:`check_budget`
refuses the first above its :data:`LIMITS` in one line with the reason and the way round;
``--no-limits`` lets them all through.
"""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Iterable
from dataclasses import dataclass


@dataclass(frozen=True)
class Limit:
    """A budget entry: the largest size let through, why, and the way round."""

    limit: float
    why: str
    way_round: str
    unit: str | None = None  # default: the entry's name


#: The budget entries; ``--no-limits`` lets any of them through.
LIMITS: dict[str, Limit] = {
    "modes": Limit(60, "more than 60 modes take minutes (the paper's case: 13 s at N = 50) and grow faster than N^2", "choose fewer modes"),
    "output points": Limit(2_000_000, "more than 2e6 output points take minutes and gigabytes", "choose a larger dt or a shorter window"),
    "result values": Limit(
        1e8, "more than 1e8 stored values (output points x states) take gigabytes", "choose a larger dt, a shorter window or fewer modes"
    ),
    "road samples": Limit(
        200_000,
        "a road of more than 2e5 samples takes minutes to build its spline (CasADi's bspline: 1.6 s CPU at 1e5, 53 s at 4e5)",
        "choose a shorter road (span, window) or a coarser sample spacing",
    ),  # fmt: skip
    "runs": Limit(1000, "more than 1000 runs take hours", "choose fewer runs or a coarser grid"),
    "workers": Limit(
        max(2, os.cpu_count() or 1),
        f"more worker processes than this machine's {os.cpu_count() or 1} cores only slow the runs down",
        "choose fewer workers",
    ),  # fmt: skip
    "speed": Limit(
        500,
        "above 500 km/h the quarter car's tyre and patch are outside the model's range, and a bridge's deck road is laid for up to 500 km/h "
        "(a moving force or mass has neither tyre nor patch: with --no-limits it runs on a flat deck)",
        "choose a lower speed",
        "km/h",
    ),
}


@dataclass(frozen=True)
class Size:
    """One size of a command's work: its budget entry, its value and how the user gave it (the
    option as typed, e.g. ``--modes``, ``--set duration``, or the quantity, ``tmax / dt``)."""

    entry: str
    value: float
    source: str
    way_round: str | None = None  # instead of the entry's own


def check_budget(args: argparse.Namespace, sizes: Iterable[Size]) -> None:
    """Refuse the first size above its limit unless ``--no-limits`` was given."""
    if getattr(args, "no_limits", False):
        return
    for size in sizes:
        check_size(args, size.entry, size.value, size.source, size.way_round)


def check_size(args: argparse.Namespace, entry: str, value: float, source: str | None = None, way_round: str | None = None) -> None:
    """Refuse one size above its :data:`LIMITS` entry unless ``--no-limits`` was given; ``source``
    names where the value came from (default the entry), ``way_round`` what to change (default
    the entry's)."""
    from wheelhop.model.errors import ParameterError

    limit = LIMITS[entry]
    if not getattr(args, "no_limits", False) and not value <= limit.limit:
        raise ParameterError(
            source or entry,
            value,
            f"is above {limit.limit:g} {limit.unit or entry}: {limit.why}; {way_round or limit.way_round}, or add --no-limits to run it anyway",
        )


def points(window: float, dt: float) -> float:
    """Output points of a window [s] at step dt [s] (inf if either is not a number)."""
    try:
        count = window / dt
    except (TypeError, ZeroDivisionError):
        return math.inf
    return math.floor(count) + 1 if math.isfinite(count) else math.inf


__all__ = ["LIMITS", "Limit", "Size", "check_budget", "check_size", "points"]
