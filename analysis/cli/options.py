"""Options shared by the commands, and how they become library objects.

The CLI turns flags into the library's objects (a :class:`Config`, a :class:`RoadSpec`, a solver);
a flag that sets a field is declared with :func:`~wheelhop.analysis.cli.flags.field_flag`, so it
reaches its field by one path (:func:`~wheelhop.analysis.cli.flags.merge`). Nothing here imports
CasADi at module level, so ``wheelhop --help`` starts fast.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from typing import Any

from wheelhop.analysis.cli.flags import CaseKind, field_flag
from wheelhop.analysis.cli.limits import check_size


def contact_laws(switching_only: bool = False) -> tuple[str, ...]:
    """The registered contact laws' names (``switching_only``: those under which the wheel can
    leave the road)."""
    from wheelhop.model.physics.contact import CONTACT_LAWS

    return tuple(name for name, law in CONTACT_LAWS.items() if law.switching or not switching_only)


def road_classes() -> tuple[str, ...]:
    """The ISO 8608 classes."""
    from wheelhop.model.physics.iso8608 import CLASSES

    return CLASSES


def add_common(parser: argparse.ArgumentParser, kind: CaseKind) -> None:
    """``--set``, ``--params``, ``--json``, ``--plot`` and ``--no-limits``: every command has them;
    ``kind`` is what the command's case is (a :class:`Config` or a bridge case)."""
    parser.add_argument(
        "--set", dest="assignments", action="append", default=[], metavar="NAME=VALUE",
        help="set any field by name, e.g. --set m1=1200 --set N=8 (repeatable; see --params)",
    )  # fmt: skip
    parser.add_argument("--params", metavar="FILE", help="read the configuration from a TOML file first")
    parser.add_argument("--json", action="store_true", help="print machine-readable JSON")
    parser.add_argument("--plot", metavar="FILE", help="save a figure (png, pdf, svg, ...)")
    parser.add_argument("--no-limits", action="store_true", help="let through sizes that take minutes or gigabytes (see LIMITS)")
    parser.set_defaults(case_kind=kind, field_flags=())


def check_speed(args: argparse.Namespace, kmh: float) -> None:
    """A speed [km/h] a road vehicle can have: finite, > 0 and within the limits."""
    from wheelhop.model.errors import ParameterError

    if not (math.isfinite(kmh) and kmh > 0):
        raise ParameterError("--speed", kmh, "must be > 0 km/h")
    check_size(args, "speed", kmh, "--speed")


def _from_kmh(kmh: float) -> float:
    from wheelhop.model.physics.parameters import from_kmh

    return from_kmh(kmh)


def add_speed(parser: argparse.ArgumentParser, what: str = "vehicle speed [km/h] (default 15)") -> None:
    """``--speed KMH``: the field V [m/s]."""
    field_flag(parser, "--speed", "V", convert=_from_kmh, check=check_speed, type=float, metavar="KMH", help=what)


def add_modes(parser: argparse.ArgumentParser, what: str = "number of beam modes (0: rigid road; default 5)", field: str = "N") -> None:
    """``--modes N``: the field N."""
    field_flag(parser, "--modes", field, type=int, metavar="N", help=what)


def add_law(parser: argparse.ArgumentParser, what: str = "pressure law over the contact patch (default uniform)") -> None:
    """``--law NAME``: the field pressure_law."""
    from wheelhop.model.physics.pressure import PRESSURE_LAWS

    field_flag(parser, "--law", "pressure_law", choices=PRESSURE_LAWS.names(), help=what)


def add_run(parser: argparse.ArgumentParser, solver: bool = True) -> None:
    """Options of the commands that simulate: speed, modes, law, window, solver."""
    add_speed(parser)
    add_modes(parser)
    add_law(parser)
    field_flag(parser, "--tmax", "tmax", type=float, metavar="S", help="end of the window [s] (default 5)")
    field_flag(parser, "--dt", "dt", type=float, metavar="S", help="output step [s]; the step of --method paper-rk4 (default 0.001)")
    if solver:
        add_method(parser)
        events = _setting_field("events")
        takes = ", ".join(name for name, cls in _solvers().items() if _has_setting(cls, "events"))
        parser.add_argument(
            "--events",
            choices=events.metadata["choices"],
            help=f"switch detection of {takes}: {', '.join(events.metadata['choices'])} (default {events.default})",
        )
        parser.add_argument("--compiled", action="store_true", help="the compiled fast path (--method compiled: RK4, or the implicit generalised-alpha step for fast beam modes, in C, cached)")  # fmt: skip


def _solvers() -> Any:
    """The solver registry, with the built-ins registered."""
    import wheelhop.model.solvers  # noqa: F401 - registers the built-in solvers
    from wheelhop.model.solvers.base import SOLVERS

    return SOLVERS


def _has_setting(cls: type, name: str) -> bool:
    import dataclasses

    return any(f.name == name for f in dataclasses.fields(cls))


def _setting_field(name: str) -> Any:
    """The field ``name`` of the first registered solver that has it (its choices and default)."""
    import dataclasses

    for _, cls in _solvers().items():
        for f in dataclasses.fields(cls):
            if f.name == name:
                return f
    raise LookupError(name)  # pragma: no cover - a built-in solver has it


def add_method(parser: argparse.ArgumentParser) -> None:
    """``--method NAME``: a registered solver (a user's own included), built with its defaults."""
    solvers = _solvers()
    described = "; ".join(f"{name}: {_summary(cls)}" for name, cls in solvers.items())
    parser.add_argument("--method", choices=solvers.names(), default="auto", help=f"the solver (default auto). {described}")


def _summary(cls: type) -> str:
    """The first sentence of a class's docstring, for help texts."""
    text = " ".join((cls.__doc__ or cls.__name__).split())
    return text.split(". ")[0].rstrip(".")


def add_contact(parser: argparse.ArgumentParser, switching_only: bool = False) -> None:
    """``--contact``: an option of the run (the quarter-car commands; default unilateral), one of
    the registered contact laws (``switching_only``: those under which the wheel can leave)."""
    parser.add_argument("--contact", choices=contact_laws(switching_only), default="unilateral", help="contact law (default unilateral)")


def road_options() -> dict[str, Any]:
    """Every registered road's options, by name: {option: (its RoadOption, the roads that read it)}."""
    from wheelhop.model.physics.roads import ROADS

    found: dict[str, Any] = {}
    for road, cls in ROADS.items():
        for option in cls.road_options():
            found.setdefault(option.name, (option, []))[1].append(road)
    return found


def add_road(parser: argparse.ArgumentParser, default: str | None = "bump") -> None:
    """``--road`` (a registered road, a user's own included) and a flag for each option of the
    registered roads, typed, described and defaulted by the option's field (``default`` None: the
    command's own road, e.g. a bridge file's deck)."""
    from wheelhop.model.physics.roads import ROADS

    group = parser.add_argument_group("road profile")
    what = {"bump": "the paper's parabolic bump", None: "the bridge file's, else flat"}.get(default, default)
    group.add_argument("--road", choices=ROADS.names(), default=default, help=f"the road (default: {what})")
    for name, (option, roads) in road_options().items():
        meta = option.meta
        flags = [f"--{name.replace('_', '-')}"] + ([f"--{name.removeprefix('road_')}"] if name.startswith("road_") else [])
        kind = {"float": float, "int": int}.get(meta["kind"], str)
        unit = f" [{meta['unit']}]" if meta.get("unit") not in (None, "-") else ""
        if option.source is not None:
            default_text = f"; default: the scenario's {option.source.name.lower().replace('_', ' ')}"
        elif option.default is not dataclasses.MISSING:
            default_text = f"; default {option.default}"
        else:
            default_text = "; required"
        group.add_argument(*flags, dest=name, type=kind, choices=meta.get("choices"), metavar=None if meta.get("choices") else name.upper(),
                           help=f"{meta.get('doc', name)}{unit} ({', '.join(roads)}{default_text})")  # fmt: skip


def road_from(args: argparse.Namespace, base: Any = None) -> Any:
    """The road options as a :class:`RoadSpec`. Over ``base`` (a case file's road), the options
    given replace its own and leave the rest; a ``--road`` of another name starts afresh."""
    from wheelhop.analysis.studies.roads import RoadSpec

    given = given_road_options(args)
    if base is not None and args.road in (None, base.name):
        return RoadSpec(base.name, **{**dict(base.options), **given})
    return RoadSpec(args.road, **given)


def given_road_options(args: argparse.Namespace) -> dict[str, Any]:
    """The road options given on the command line."""
    return {name: getattr(args, name) for name in road_options() if getattr(args, name, None) is not None}


def solver_from(args: argparse.Namespace) -> Any:
    """The solver the options name (``--method``, ``--compiled``, ``--events``; a command without
    one of them has its default), looked up in the solver registry and built with its defaults and
    the settings the options give."""
    from wheelhop.model.errors import ParameterError

    method, compiled, events = getattr(args, "method", "auto"), getattr(args, "compiled", False), getattr(args, "events", None)
    if compiled:
        if method != "auto":
            raise ParameterError("--compiled", True, f"picks its own scheme: give no --method (got {method}; --compiled is --method compiled)")
        method = "compiled"
    cls = _solvers().get(method)
    settings = {}
    if events is not None:
        if not _has_setting(cls, "events"):
            takes = ", ".join(name for name, c in _solvers().items() if _has_setting(c, "events"))
            raise ParameterError("--events", events, f"applies to {takes}; {'--compiled' if compiled else method} locates switches its own way")
        settings["events"] = events
    return cls(**settings)


#: Local worker processes when --workers is not given.
DEFAULT_WORKERS = 2


def add_workers(parser: argparse.ArgumentParser, what: str = "local worker processes") -> None:
    """``--workers N`` (default :data:`DEFAULT_WORKERS`; see :func:`workers_from`)."""
    parser.add_argument("--workers", type=int, help=f"{what} (default {DEFAULT_WORKERS}; at most the machine's cores, see --no-limits)")


def workers_from(args: argparse.Namespace) -> int:
    """The local workers: ``--workers``, else the default; refused beside ``--scheduler``, whose
    cluster runs the runs on its own workers (a value given would be ignored)."""
    from wheelhop.model.errors import ParameterError

    if args.workers is not None and getattr(args, "scheduler", None):
        raise ParameterError("--workers", args.workers, "applies to local runs: with --scheduler the cluster's own workers run them")
    return DEFAULT_WORKERS if args.workers is None else args.workers


def check_plot(args: argparse.Namespace) -> None:
    """Refuse a bad ``--plot`` path before any work."""
    if getattr(args, "plot", None):
        from wheelhop.analysis.studies.plots import check_figure_path

        check_figure_path(args.plot)


def vehicle_names(kinds: bool = False) -> tuple[str, ...]:
    """The names ``--vehicle`` takes: the quarter car and the built-in vehicles with axles
    (:data:`~wheelhop.model.physics.vehicle_library.AXLE_LIBRARY`); with ``kinds`` (a bridge) every
    vehicle kind that has default values in their place of the quarter car (the kinds of vehicles
    with axles have none: their vehicles are the built-in ones or a file's)."""
    from wheelhop.model.physics.axles import BodiesOnAxles
    from wheelhop.model.physics.vehicle_library import AXLE_LIBRARY
    from wheelhop.model.physics.vehicles import VEHICLES

    own = tuple(name for name, cls in VEHICLES.items() if not issubclass(cls, BodiesOnAxles)) if kinds else ("quarter-car",)
    return (*own, *AXLE_LIBRARY.names())


def add_vehicle(parser: argparse.ArgumentParser, what: str, kinds: bool = False) -> None:
    """``--vehicle NAME|FILE.toml``: one of :func:`vehicle_names` (``kinds``: a bridge's), or a
    file holding one ``[[vehicles]]`` table (:func:`vehicle_table`)."""
    choices = vehicle_names(kinds)
    names = ", ".join(choices)

    def vehicle(text: str) -> str:
        if text.endswith(".toml") or text in choices:
            return text
        raise argparse.ArgumentTypeError(f"invalid choice: {text!r} (choose from {names}, or give a FILE.toml)")

    parser.add_argument("--vehicle", type=vehicle, metavar="NAME|FILE.toml", help=f"{what} ({names}, or a FILE.toml of one [[vehicles]] table)")
