"""Sizes above which a command takes minutes or gigabytes; ``--no-limits`` lets them through."""

from __future__ import annotations

import argparse

#: Sizes above which a command takes minutes or gigabytes, and why; ``--no-limits`` lets them through.
LIMITS = {
    "N": (60, "more than 60 beam modes take minutes (the paper's case: 13 s at N = 50) and grow faster than N^2"),
    "output points": (2_000_000, "more than 2e6 output points take gigabytes; choose a larger --dt"),
    "--max-modes": (60, "each N up to it is a run, and more than 60 modes take minutes each"),
    "--runs": (200, "Monte Carlo runs above 200 take hours"),
    "speed": (
        500,
        "above 500 km/h the quarter car's tyre and patch are outside the model's range, and a bridge's deck road is laid for up to 500 km/h "
        "(a moving force or mass has neither tyre nor patch: with --no-limits it runs on a flat deck)",
    ),
}


def check_size(args: argparse.Namespace, name: str, value: float, source: str | None = None) -> None:
    """Refuse a size above :data:`LIMITS` unless ``--no-limits`` was given; ``source`` names
    where the value came from (default ``name``)."""
    from wheelhop.model.errors import ParameterError

    limit, why = LIMITS[name]
    if value > limit and not getattr(args, "no_limits", False):
        raise ParameterError(source or name, value, f"is above {limit:g}: {why}; add --no-limits to run it anyway")


__all__ = ["LIMITS", "check_size"]
