"""The options of a bridge case, shared by ``wheelhop bridge`` and ``wheelhop drive-by``."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.flags import field_flag
from wheelhop.analysis.cli.options import add_law, add_modes, check_speed, contact_laws


def add_bridge_case(p: argparse.ArgumentParser) -> None:
    """--speed, --vehicle, --vehicles, --modes, --law, --contact (the fields of the case, but for
    the vehicles' files and kinds)."""
    from wheelhop.model.physics.articulated import ARTICULATED_KINDS
    from wheelhop.model.physics.axles import AXLE_KINDS
    from wheelhop.model.physics.vehicle_library import AXLE_LIBRARY
    from wheelhop.model.physics.vehicles import VEHICLES

    field_flag(p, "--speed", "speed", check=check_speed, type=float, metavar="KMH", help="every vehicle's speed [km/h] (default: the file's, or 100)")
    # The kinds of vehicles with axles have no default values: their vehicles are the built-in ones or a file's.
    choices = (*(n for n in VEHICLES.names() if n not in AXLE_KINDS and n not in ARTICULATED_KINDS), *AXLE_LIBRARY.names())
    names = ", ".join(choices)

    def vehicle(text: str) -> str:
        if text.endswith(".toml") or text in choices:
            return text
        raise argparse.ArgumentTypeError(f"invalid choice: {text!r} (choose from {names}, or give a FILE.toml)")

    p.add_argument(
        "--vehicle",
        type=vehicle,
        metavar="NAME|FILE.toml",
        help=f"one vehicle: a kind with its default values (see --set), a built-in vehicle, or a file's [[vehicles]] table ({names})",
    )
    p.add_argument("--vehicles", metavar="FILE", help="the vehicles from a TOML file of [[vehicles]] tables (a convoy, opposing traffic)")
    add_modes(p, "number of span modes, all of them (default 20)")
    add_law(p, "the quarter car's pressure law (default uniform)")
    field_flag(p, "--contact", "contact", choices=contact_laws(), help="contact law (default: the file's, or unilateral)")
