"""The wheelhop command line: the vertical dynamics of a car on a deformable road with loss of contact.

Every command takes --set NAME=VALUE (repeatable), --params FILE, --json and --plot FILE. Bad input
ends the program with one line on stderr and exit code 2; a computation that fails (a solver, or
some runs of a study) exits with 1; nothing that failed exits 0.
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Sequence
from typing import NoReturn

from wheelhop.analysis.cli.commands import EXIT_FAILED, command_table
from wheelhop.analysis.cli.options import FLAGS, Output, add_common

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are a single line, like the rest of the CLI's."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


class Terminated(Exception):
    """SIGTERM: unwinds like an interrupt, so that compilers, workers and temporary files are
    cleaned up."""


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("wheelhop")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "unknown"


def build_parser(argv: Sequence[str]) -> argparse.ArgumentParser:
    """The parser; only the command named in ``argv`` gets its options (the others are listed),
    so that ``wheelhop --help`` imports nothing heavy."""
    doc = (__doc__ or "").splitlines()
    parser = _Parser(prog="wheelhop", description=doc[0], epilog=" ".join(doc[2:]).strip())
    parser.add_argument("--version", action="version", version=f"wheelhop {_version()}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    chosen = next((a for a in argv if not a.startswith("-")), None)
    for name, (help_text, handler, setup) in command_table().items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name == chosen:
            add_common(p)
            if setup is not None:
                setup(p)
        p.set_defaults(handler=handler)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``wheelhop`` command; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(argv)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version (0) or a usage error (2, already printed)
        return int(exc.code or 0)
    if args.command is None:
        parser.print_usage(sys.stderr)
        return EXIT_BAD_INPUT
    from wheelhop.model.errors import ParameterError, ProfileError, WheelhopError

    def terminate(signum: int, frame: object) -> None:
        raise Terminated()

    previous = signal.signal(signal.SIGTERM, terminate) if _main_thread() else None
    out = Output()
    try:
        return args.handler(args, out)
    except (ParameterError, ProfileError) as exc:
        flag = FLAGS.get(getattr(exc, "field", ""), "")
        _error(args.command, f"{flag}: {exc}" if flag and not str(exc).startswith(flag) else str(exc))
        return EXIT_BAD_INPUT
    except WheelhopError as exc:
        _error(args.command, str(exc))
        return EXIT_FAILED
    except OSError as exc:
        _error(args.command, f"{exc.strerror or exc}: {exc.filename or ''}".rstrip(": "))
        return EXIT_BAD_INPUT
    except (KeyboardInterrupt, Terminated):
        _error(args.command, "interrupted", prefix=False)
        return EXIT_INTERRUPTED
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _error(command: str, message: str, prefix: bool = True) -> None:
    line = " ".join(message.split())  # one line, whatever the message holds
    print(f"wheelhop {command}: {'error: ' if prefix else ''}{line}", file=sys.stderr)


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
