"""Options shared by the commands, and how they become library objects.

The CLI turns flags into the library's objects (a :class:`Config`, a :class:`RoadSpec`, a solver);
a flag that sets a field is declared with :func:`~wheelhop.analysis.cli.flags.field_flag`, so it
reaches its field by one path (:func:`~wheelhop.analysis.cli.flags.merge`). Nothing here imports
CasADi at module level, so ``wheelhop --help`` starts fast.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from wheelhop.analysis.cli.flags import CaseKind, field_flag
from wheelhop.analysis.cli.limits import check_size

#: The choices of the options (checked against the library's own tables in the tests).
CONTACT_LAWS = ("unilateral", "paper", "bonded")
PRESSURE_LAWS = ("uniform", "parabola", "cosine", "cosine2")
METHODS = ("auto", "idas", "cvodes", "exponential", "paper-rk4")
EVENT_MODES = ("auto", "casadi", "chunked")
ROADS = ("bump", "cosine-bump", "step", "pothole", "sine", "iso8608", "csv", "flat")
ROAD_CLASSES = tuple("ABCDEFGH")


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
    field_flag(parser, "--law", "pressure_law", choices=PRESSURE_LAWS, help=what)


def add_run(parser: argparse.ArgumentParser, solver: bool = True) -> None:
    """Options of the commands that simulate: speed, modes, law, window, solver."""
    add_speed(parser)
    add_modes(parser)
    add_law(parser)
    field_flag(parser, "--tmax", "tmax", type=float, metavar="S", help="end of the window [s] (default 5)")
    field_flag(parser, "--dt", "dt", type=float, metavar="S", help="output step [s]; the step of --method paper-rk4 (default 0.001)")
    if solver:
        add_method(
            parser,
            "auto (default: cvodes for an oscillatory model, idas for a stiff one), idas, cvodes, exponential (ETDRK4 on the linear model's modes), or the paper's paper-rk4",
        )
        parser.add_argument("--events", choices=EVENT_MODES, help="switch detection of idas: auto (default), casadi or chunked")
        parser.add_argument(
            "--compiled",
            action="store_true",
            help="the compiled fast path (RK4, or the implicit generalised-alpha step for fast beam modes, in C, cached)",
        )


def add_method(parser: argparse.ArgumentParser, what: str = "auto (default), idas, cvodes, exponential or paper-rk4") -> None:
    parser.add_argument("--method", choices=METHODS, default="auto", help=what)


def add_contact(parser: argparse.ArgumentParser, laws: tuple[str, ...] = CONTACT_LAWS) -> None:
    """``--contact``: an option of the run (the quarter-car commands; default unilateral)."""
    parser.add_argument("--contact", choices=laws, default="unilateral", help="contact law (default unilateral)")


def add_road(parser: argparse.ArgumentParser, default: str | None = "bump") -> None:
    """``--road`` and the shape options of each profile (``default`` None: the command's own, e.g.
    a bridge file's deck)."""
    group = parser.add_argument_group("road profile")
    what = {"bump": "the paper's parabolic bump", None: "the bridge file's, else flat"}.get(default, default)
    group.add_argument("--road", choices=ROADS, default=default, help=f"the road (default: {what})")
    group.add_argument("--height", type=float, help="bump or step height, pothole depth [m] (default hE)")
    group.add_argument("--length", type=float, help="bump, pothole or ramp length [m] (default LE)")
    group.add_argument("--start", type=float, help="distance before the feature [m] (default V t0)")
    group.add_argument("--edge", type=float, help="length of a pothole's sloped edges [m] (default 0.05)")
    group.add_argument("--amplitude", type=float, help="sine amplitude [m] (default 0.01)")
    group.add_argument("--wavelength", type=float, help="sine wavelength [m] (default 5)")
    group.add_argument("--class", dest="road_class", choices=ROAD_CLASSES, help="ISO 8608 class (iso8608; default C)")
    group.add_argument("--seed", type=int, help="seed of the random road (iso8608; default 0)")
    group.add_argument("--profile", metavar="CSV", help="measured profile, columns distance_m,height_m (csv)")


def road_from(args: argparse.Namespace, base: Any = None) -> Any:
    """The road options as a :class:`RoadSpec`. Over ``base`` (a case file's road), the options
    given replace its own and leave the rest; a ``--road`` of another name starts afresh."""
    import dataclasses

    from wheelhop.analysis.studies.roads import RoadSpec

    given = {k: getattr(args, k) for k in ROAD_OPTIONS if getattr(args, k, None) is not None}
    if base is not None and args.road in (None, base.name):
        return dataclasses.replace(base, **given)
    return RoadSpec(args.road, **given)


#: The shape options of ``--road`` (the fields of a RoadSpec).
ROAD_OPTIONS = ("height", "length", "start", "edge", "amplitude", "wavelength", "road_class", "seed", "profile")


def solver_from(args: argparse.Namespace) -> Any:
    """The solver the options name (``--method``, ``--compiled``, ``--events``; a command without
    one of them has its default): auto (CVODES or IDAS by the model's eigenvalues), IDAS,
    CVODES, the compiled path (RK4 or the implicit step, by the fastest eigenvalue) or the paper's
    procedure."""
    from wheelhop.model.errors import ParameterError
    from wheelhop.model.solvers.choose import Auto, Compiled
    from wheelhop.model.solvers.idas import CVODES, IDAS
    from wheelhop.model.solvers.paper import PaperRK4

    method, compiled, events = getattr(args, "method", "auto"), getattr(args, "compiled", False), getattr(args, "events", None)
    if method == "paper-rk4":
        if compiled:
            raise ParameterError("--compiled", True, "picks its own scheme: give no --method (paper-rk4 is the paper's own procedure)")
        if events is not None:
            raise ParameterError("--events", events, "applies to the adaptive methods only (paper-rk4 checks the guard after each step)")
        return PaperRK4()
    if compiled:
        if method not in ("auto", "idas"):
            raise ParameterError("--compiled", True, f"picks its own scheme: give no --method (got {method})")
        if events == "casadi":
            raise ParameterError("--events", events, "the compiled path locates switches itself: use auto or chunked")
        return Compiled()
    if method == "exponential":
        from wheelhop.model.solvers.exponential import Exponential

        if events is not None:
            raise ParameterError("--events", events, "applies to idas and cvodes (exponential locates switches on its output grid)")
        return Exponential()
    return {"auto": Auto, "idas": IDAS, "cvodes": CVODES}[method](events=events or "auto")


def check_plot(args: argparse.Namespace) -> None:
    """Refuse a bad ``--plot`` path before any work."""
    if getattr(args, "plot", None):
        from wheelhop.analysis.studies.plots import check_figure_path

        check_figure_path(args.plot)
