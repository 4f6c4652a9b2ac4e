"""The table of commands: name -> its module (``HELP``, ``KIND``, ``setup``, ``run``)."""

from __future__ import annotations

from types import ModuleType

from wheelhop.analysis.cli.commands import (
    bode,
    bridge,
    convergence,
    drive_by,
    export,
    iri,
    liftoff_map,
    modes,
    preview,
    random_road,
    simulate,
    statics,
    sweep,
    table1,
)

#: The commands, in the order ``wheelhop --help`` lists them.
COMMANDS: dict[str, ModuleType] = {
    "table1": table1,
    "simulate": simulate,
    "convergence": convergence,
    "modes": modes,
    "bode": bode,
    "random-road": random_road,
    "preview": preview,
    "iri": iri,
    "sweep": sweep,
    "liftoff-map": liftoff_map,
    "statics": statics,
    "export": export,
    "bridge": bridge,
    "drive-by": drive_by,
}

__all__ = ["COMMANDS"]
