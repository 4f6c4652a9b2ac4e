"""The wheelhop command line: the vertical dynamics of a car on a deformable road with loss of contact.

Every command takes --set NAME=VALUE (repeatable), --params FILE, --json and --plot FILE. Bad input
ends the program with one line on stderr and exit code 2; a computation that fails (a solver, or
some runs of a study) exits with 1; nothing that failed exits 0.
"""

from __future__ import annotations

import argparse
import errno
import os
import re
import signal
import sys
import warnings
from collections.abc import Callable, Sequence
from typing import NoReturn

from wheelhop.analysis.cli.exits import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_TERMINATED
from wheelhop.analysis.cli.flags import field_flags
from wheelhop.analysis.cli.options import add_common
from wheelhop.analysis.cli.output import Output
from wheelhop.analysis.cli.table import COMMANDS

#: Names the library gives some options' values, and the options' attributes (a value an option
#: gave is named by the option in errors).
LIBRARY_NAMES = {"figure": "plot", "path": "save", "assignment": "assignments", "class": "road_class", "range": "values"}


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are a single line, like the rest of the CLI's, and that
    takes a value starting with a minus sign as a value (``--speeds -10:20:10``, ``--seed -1``),
    so that the error names the option and its value, not a missing argument: no option of the
    CLI starts with a digit."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self._negative_number_matcher = re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)  # argparse's: integers and decimals only

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {printable(' '.join(message.split()))}\n")

    def _get_value(self, action: argparse.Action, arg_string: str) -> object:
        """Each value as argparse converts it, but an empty one (``--plot ''``, ``--out ''``) is
        refused: it would read as the option not given and be ignored."""
        if not arg_string.strip() and not isinstance(action, argparse._SubParsersAction):  # the command's own parser checks its values
            name = action.option_strings[-1] if action.option_strings else action.metavar or action.dest
            self.error(f"{name} = {arg_string!r}: must not be empty")
        return super()._get_value(action, arg_string)  # type: ignore[misc]


class Terminated(Exception):
    """SIGTERM: unwinds like an interrupt, so that compilers, workers and temporary files are
    cleaned up."""


def build_parser(argv: Sequence[str]) -> argparse.ArgumentParser:
    """The parser; only the command named in ``argv`` gets its options (the others are listed),
    so that ``wheelhop --help`` imports nothing heavy."""
    doc = (__doc__ or "").splitlines()
    parser = _Parser(prog="wheelhop", description=doc[0], epilog=" ".join(doc[2:]).strip())
    from wheelhop.model import __version__

    parser.add_argument("--version", action="version", version=f"wheelhop {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    chosen = next((a for a in argv if not a.startswith("-")), None)
    for name, command in COMMANDS.items():
        p = sub.add_parser(name, help=command.HELP, description=command.HELP)
        if name == chosen:
            configure(p, name)
        p.set_defaults(handler=command.run)
    return parser


def configure(p: argparse.ArgumentParser, name: str) -> argparse.ArgumentParser:
    """Give the parser ``p`` the options of the command ``name``: the common ones, its own, and the
    names of its options for errors (``option_names``: attribute -> the option as typed; the field
    flags name their own errors, see :func:`~wheelhop.analysis.cli.flags.merge`)."""
    command = COMMANDS[name]
    add_common(p, command.KIND)
    command.setup(p)
    own = {spec.dest for spec in field_flags(p)}
    names = {a.dest: a.option_strings[-1] for a in p._actions if a.option_strings and a.dest not in own}  # argparse lists no actions publicly
    p.set_defaults(option_names=names, command_budget=getattr(command, "budget", None))
    return p


def command_parser(name: str) -> argparse.ArgumentParser:
    """The parser of one command, alone (``wheelhop NAME`` without the leading name)."""
    return configure(_Parser(prog=f"wheelhop {name}"), name)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``wheelhop`` command; returns the exit code."""
    program = argv is None  # the process is wheelhop (not a caller's main(argv))
    argv = list(sys.argv[1:] if argv is None else argv)
    signals: list[int] = []  # the interrupts received (a native solver may report one as its failure)

    def terminate(signum: int, frame: object) -> None:
        signals.append(signum)
        _mute_stderr()
        raise Terminated()

    def interrupt(signum: int, frame: object) -> None:
        signals.append(signum)
        _mute_stderr()
        raise KeyboardInterrupt()

    # From the start: Ctrl-C while the command's modules import (seconds for scipy) is an interrupt too.
    previous = {s: signal.signal(s, h) for s, h in ((signal.SIGTERM, terminate), (signal.SIGINT, interrupt))} if _main_thread() else {}
    try:
        code = _main(argv, signals)
    except (KeyboardInterrupt, Terminated) as exc:  # before the command ran (plugins, parser)
        command = next((a for a in argv if a in COMMANDS), None)
        _error("", "interrupted", prefix=False, name=f"wheelhop {command}" if command else "wheelhop")
        code = EXIT_TERMINATED if isinstance(exc, Terminated) else EXIT_INTERRUPTED
    finally:
        for s, h in previous.items():
            # A signal in the program's last instants (the interpreter exiting) ends it as at once.
            signal.signal(s, (lambda signum, frame: os._exit(128 + signum)) if program else h)
        if isinstance(sys.stderr, _Muted):
            sys.stderr = sys.stderr.stream
    if code in (EXIT_INTERRUPTED, EXIT_TERMINATED):
        _abandon_native_calls(code)
    return code


def _main(argv: list[str], signals: list[int]) -> int:
    try:
        _load_plugins()
    except ValueError as exc:  # a plugin that fails to import (a ParameterError naming it): one line
        _error("", str(exc), name="wheelhop")
        return EXIT_BAD_INPUT
    if argv and argv[0].startswith("-") and argv[0] not in ("-h", "--help", "--version"):
        command = next((a for a in argv if a in COMMANDS), "COMMAND")
        _error("", f"{argv[0]} is an option of a command: options follow the command (wheelhop {command} {argv[0]} ...)", name="wheelhop")
        return EXIT_BAD_INPUT
    parser = build_parser(argv)
    try:
        args, extra = parser.parse_known_args(argv)
    except SystemExit as exc:  # --help, --version (0) or a usage error (2, already printed)
        return int(exc.code or 0)
    if args.command is None:
        parser.print_usage(sys.stderr)
        return EXIT_BAD_INPUT
    if extra:  # named by the command they were given to, not by the top-level parser
        _error(args.command, f"unrecognized arguments: {' '.join(extra)}")
        return EXIT_BAD_INPUT
    from wheelhop.model.errors import WheelhopWarning

    out = Output()
    with warnings.catch_warnings():
        warnings.simplefilter("always", WheelhopWarning)
        warnings.showwarning = _warning_printer(args.command, out, warnings.showwarning)
        return _run(args, out, signals)


def _abandon_native_calls(code: int) -> None:
    """End the process now if an interrupted native call still runs in its thread (see
    :func:`~wheelhop.model.native.interruptible`): the interpreter's shutdown would otherwise wait
    on CasADi's call and its teardown under it. Everything the command cleans up (workers,
    compilers, temporary files) was cleaned up as the interrupt unwound."""
    from wheelhop.model.native import abandoned_native_calls

    if abandoned_native_calls():
        for stream in (sys.stdout, sys.stderr):
            if stream is not None:
                stream.flush()
        os._exit(code)


def _run(args: argparse.Namespace, out: Output, signals: list[int]) -> int:
    from wheelhop.model.errors import ParameterError, ProfileError, WheelhopError

    try:
        return args.handler(args, out)
    except (ParameterError, ProfileError) as exc:
        field = getattr(exc, "field", "")
        flag = args.option_names.get(LIBRARY_NAMES.get(field, field), "")
        if flag and isinstance(exc, ParameterError) and field != flag:  # the option as typed, in the field's place
            message = str(ParameterError(flag, exc.value, exc.rule))
        else:
            message = f"{flag}: {exc}" if flag and not str(exc).startswith(flag) else str(exc)
        _error(args.command, message)
        return EXIT_BAD_INPUT
    except WheelhopError as exc:
        if signals:  # the failure is the interrupt, as a native solver saw it
            _error(args.command, "interrupted", prefix=False)
            return EXIT_TERMINATED if signals[-1] == signal.SIGTERM else EXIT_INTERRUPTED
        _error(args.command, str(exc))
        return EXIT_FAILED
    except OSError as exc:
        _error(args.command, f"{exc.strerror or exc}: {exc.filename or ''}".rstrip(": "))
        # A path that cannot be used is bad input; a device that fails (full, I/O error) is not.
        return EXIT_FAILED if exc.errno in (errno.ENOSPC, errno.EIO, errno.EDQUOT) else EXIT_BAD_INPUT
    except (KeyboardInterrupt, Terminated) as exc:
        _error(args.command, "interrupted", prefix=False)
        return EXIT_TERMINATED if isinstance(exc, Terminated) else EXIT_INTERRUPTED
    except MemoryError:
        _error(args.command, "out of memory: choose a smaller size (fewer modes, points or runs)")
        return EXIT_FAILED
    except (ArithmeticError, ValueError) as exc:  # numpy's LinAlgError is one; a value the rules let through broke the arithmetic
        if not _numeric_failure(exc):
            raise
        _error(args.command, f"the computation failed: {exc} (are the parameters' magnitudes physical?)")
        return EXIT_FAILED


def _warning_printer(command: str, out: Output, fallback: Callable[..., None]) -> Callable[..., None]:
    """A ``warnings.showwarning`` that prints every warning as one line (the package's are kept
    for the JSON output too; ``fallback``, the previous printer, is no longer called)."""
    from wheelhop.model.errors import WheelhopWarning

    def show(message: Warning | str, category: type[Warning], filename: str, lineno: int, file: object = None,
             line: str | None = None) -> None:  # fmt: skip
        text = printable(" ".join(str(message).split()))
        if issubclass(category, WheelhopWarning):
            out.warnings.append(text)
        if sys.stderr is not None:  # one line, whoever warns (numpy's overflow, a library's deprecation)
            print(f"wheelhop {command}: warning: {text}", file=sys.stderr)

    return show


def _numeric_failure(exc: BaseException) -> bool:
    """Whether ``exc`` is arithmetic failing on non-finite or degenerate numbers (numpy's
    LinAlgError, "array must not contain infs or NaNs", an overflow), not a fault of the code."""
    if type(exc).__name__ == "LinAlgError" or isinstance(exc, (OverflowError, FloatingPointError, ZeroDivisionError)):
        return True
    return isinstance(exc, ValueError) and "infs or nans" in str(exc).lower()


class _Muted:
    """``sys.stderr`` once an interrupt arrived: what native code prints through it as the
    interrupt unwinds ("rhsQ failed: KeyboardInterrupt", from CasADi's integrators) is dropped; the
    CLI's own line goes to ``stream``."""

    def __init__(self, stream: object) -> None:
        self.stream = stream

    def write(self, text: str) -> int:
        return len(text)

    def flush(self) -> None:
        pass


def _mute_stderr() -> None:
    if sys.stderr is not None and not isinstance(sys.stderr, _Muted):
        sys.stderr = _Muted(sys.stderr)  # type: ignore[assignment]


def _error(command: str, message: str, prefix: bool = True, name: str | None = None) -> None:
    line = printable(" ".join(message.split()))  # one line, whatever the message holds
    stream = sys.stderr.stream if isinstance(sys.stderr, _Muted) else sys.stderr
    if stream is None:  # started with stderr closed: the exit code still tells
        return
    print(f"{name or f'wheelhop {command}'}: {'error: ' if prefix else ''}{line}", file=stream)


def _load_plugins() -> None:
    """Import the modules that installed packages declare as ``wheelhop.plugins`` entry points, so
    that the roads, solvers, vehicles and controllers they register are choices of the commands
    (nothing heavy is imported when no plugin is installed)."""
    from importlib.metadata import entry_points

    if entry_points(group="wheelhop.plugins"):
        from wheelhop.model.registry import load_plugins

        load_plugins()


def printable(text: str) -> str:
    """``text`` with each character that does not print (a NUL byte, a control character read from
    a file) escaped as Python writes it (``\\x00``)."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
