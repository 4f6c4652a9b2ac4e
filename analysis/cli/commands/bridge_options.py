"""The options of a bridge case, shared by ``wheelhop bridge`` and ``wheelhop drive-by``."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.flags import field_flag
from wheelhop.analysis.cli.options import add_law, add_modes, add_vehicle, check_speed, contact_laws


def add_bridge_case(p: argparse.ArgumentParser) -> None:
    """--speed, --vehicle, --vehicles, --modes, --law, --contact (the fields of the case, but for
    the vehicles' files and kinds)."""
    field_flag(p, "--speed", "speed", check=check_speed, type=float, metavar="KMH", help="every vehicle's speed [km/h] (default: the file's, or 100)")
    add_vehicle(p, "one vehicle: a kind with its default values (see --set) or a built-in vehicle", kinds=True)
    p.add_argument("--vehicles", metavar="FILE", help="the vehicles from a TOML file of [[vehicles]] tables (a convoy, opposing traffic)")
    add_modes(p, "number of span modes, all of them (default 20)")
    add_law(p, "the quarter car's pressure law (default uniform)")
    field_flag(p, "--contact", "contact", choices=contact_laws(), help="contact law (default: the file's, or unilateral)")
