"""The ``wheelhop`` command line.

Every command accepts ``--set NAME=VALUE`` (repeatable) and ``--params FILE``; most accept
``--json`` and ``--plot FILE``. Bad input ends the program with one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

from wheelhop.model.errors import WheelhopError
from wheelhop.model.parameters import Parameters

EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are a single line, like the rest of the CLI's."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _add_common(parser: argparse.ArgumentParser, json_out: bool = True, plot: bool = True) -> None:
    parser.add_argument(
        "--set", dest="assignments", action="append", default=[], metavar="NAME=VALUE",
        help="override a parameter by name, e.g. --set m1=1200 (repeatable)",
    )  # fmt: skip
    parser.add_argument("--params", metavar="FILE", help="read parameters from a TOML file first")
    if json_out:
        parser.add_argument("--json", action="store_true", help="print machine-readable JSON")
    if plot:
        parser.add_argument("--plot", metavar="FILE", help="save a figure (png, pdf, svg, ...)")


def load_parameters(args: argparse.Namespace) -> Parameters:
    """Parameters from ``--params`` and ``--set``."""
    params = Parameters.load(args.params) if args.params else Parameters()
    return params.with_assignments(args.assignments)


def print_json(payload: Any) -> None:
    """Print ``payload`` as JSON; NaN and infinities are refused rather than printed."""
    print(json.dumps(payload, indent=2, allow_nan=False))


# -- commands ---------------------------------------------------------------------------------------


def _cmd_statics(args: argparse.Namespace) -> int:
    from wheelhop.model.statics import static_state

    params = load_parameters(args)
    state = static_state(params)
    summary = state.as_dict()
    if args.json:
        print_json(summary)
    else:
        print(f"static state, N = {params.run.N}, law '{params.run.law}' (lengths in m, forces in N)")
        for key, value in summary.items():
            text = ", ".join(f"{v:.6e}" for v in value) if isinstance(value, list) else f"{value:.6e}"
            print(f"  {key:>4} = {text}")
    if args.plot:
        from wheelhop.analysis.plots import save_figure, statics_figure

        save_figure(statics_figure(params, state), args.plot)
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from wheelhop.model.export import export_model

    params = load_parameters(args)
    for path in export_model(params, args.format, args.out):
        print(path)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``wheelhop`` command."""
    parser = _Parser(prog="wheelhop", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    commands: list[tuple[str, str, Callable[[argparse.Namespace], int], dict[str, bool]]] = [
        ("statics", "static equilibrium, Eqs. (35)-(37)", _cmd_statics, {}),
        ("export", "export the symbolic model (casadi, c, npz, mat, json, txt)", _cmd_export, {"json_out": False, "plot": False}),
    ]
    for name, help_text, handler, common in commands:
        p = sub.add_parser(name, help=help_text, description=help_text)
        _add_common(p, **common)
        p.set_defaults(handler=handler)
        if name == "export":
            from wheelhop.model.export import EXPORT_FORMATS

            p.add_argument("--format", required=True, choices=EXPORT_FORMATS)
            p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``wheelhop`` command; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.handler(args)
    except WheelhopError as exc:
        print(f"wheelhop {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"wheelhop {args.command}: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "), file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"wheelhop {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
