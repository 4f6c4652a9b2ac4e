"""One path from every flag to its field: each name given once, errors named as the user typed them.

A flag that sets a field is declared once, with :func:`field_flag`: the field it sets, and how its
value becomes the field's (``--speed`` in km/h -> ``V`` in m/s). It has no default of its own
(None), so a value from a file, from ``--set`` or the field's own default is never replaced by a
flag that was not given. :func:`merge` builds a command's case in one order: the field defaults,
the file (``--params``, or a bridge file), ``--set``, the flags; it refuses a field given both by
``--set`` and by its flag, naming both as they were typed, and names the flag (or ``--set NAME``)
in every error of the value it gave. What a command's case is (a :class:`Config`, a bridge case)
is a :class:`CaseKind`; the command's parser carries its kind and its field flags as parser
defaults (``case_kind``, ``field_flags``), so a test (or a help generator) reads them from the
parser itself.
"""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any, Protocol


@dataclass(frozen=True)
class FieldFlag:
    """A flag that sets one field.

    Parameters
    ----------
    flag : str
        The flag as typed, e.g. ``"--speed"``.
    field : str
        The flat name of the field it sets, e.g. ``"V"``.
    dest : str
        Its attribute in the parsed namespace.
    convert : callable, optional
        The flag's value -> the field's (e.g. km/h -> m/s); default: as parsed.
    check : callable, optional
        ``check(args, value)``, run on the flag's value (in its own units) before it is converted;
        raises a ParameterError naming the flag.
    action : argparse.Action
        The parser's action (its type, choices and help).
    """

    flag: str
    field: str
    dest: str
    convert: Callable[[Any], Any] | None = None
    check: Callable[[argparse.Namespace, Any], None] | None = None
    action: argparse.Action | None = field(default=None, compare=False)


class _Once(argparse.Action):
    """Store the value; a second occurrence of the flag is refused (each name once)."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any, option_string: str | None = None) -> None:
        if getattr(namespace, self.dest, None) is not None:
            parser.error(f"argument {option_string}: is given twice: give it once")
        setattr(namespace, self.dest, values)


def field_flag(
    parser: argparse.ArgumentParser,
    flag: str,
    field_name: str,
    *,
    convert: Callable[[Any], Any] | None = None,
    check: Callable[[argparse.Namespace, Any], None] | None = None,
    group: Any = None,
    **options: Any,
) -> FieldFlag:
    """Add ``flag`` to ``parser`` (or to its argument ``group``) as the flag of ``field_name``.

    ``options`` are :meth:`argparse.ArgumentParser.add_argument`'s (type, choices, metavar, help);
    a ``default`` is refused: the field's default (or the file's value) is the flag's.
    """
    if "default" in options or "action" in options:
        raise TypeError(f"{flag}: a field's flag has no default and no action of its own (it sets {field_name})")
    action = (group or parser).add_argument(flag, action=_Once, **options)
    spec = FieldFlag(flag, field_name, action.dest, convert, check, action)
    parser.set_defaults(field_flags=(*field_flags(parser), spec))
    return spec


def field_flags(parser: argparse.ArgumentParser) -> tuple[FieldFlag, ...]:
    """The field flags of a command's parser, in the order they were added."""
    return tuple(parser.get_default("field_flags") or ())


class CaseKind(Protocol):
    """What a command's case is, and how the four sources reach it (see :func:`merge`)."""

    def base(self, args: argparse.Namespace) -> Any:
        """The case of the field defaults and the file the options name."""

    def canonical(self, name: str) -> str:
        """The field a ``--set`` name sets (an old name -> its field's name)."""

    def assign(self, case: Any, assignments: list[str]) -> Any:
        """``case`` with the ``NAME=VALUE`` strings of ``--set`` applied."""

    def with_values(self, case: Any, values: dict[str, Any]) -> Any:
        """``case`` with the fields set to the flags' (converted) values."""

    def get(self, case: Any, name: str) -> Any:
        """The value of a field of ``case``."""

    def names(self) -> set[str]:
        """The names ``--set`` accepts."""

    def finish(self, args: argparse.Namespace, resolved: Resolved) -> Resolved:
        """The case once its budget is checked (what is costly to build, built now)."""

    def sizes(self, args: argparse.Namespace, resolved: Resolved) -> list[Any]:
        """The sizes of the case's work (:class:`~wheelhop.analysis.cli.limits.Size`), for the
        budget."""


@dataclass(frozen=True)
class Resolved:
    """A case and, for each field the user gave, how it was typed (``--modes``, ``--set N``)."""

    case: Any
    given: dict[str, str]

    def source(self, name: str) -> str:
        """How the field was given (its flag or ``--set NAME``), else its own name."""
        return self.given.get(name, name)


def merge(args: argparse.Namespace, kind: CaseKind | None = None) -> Resolved:
    """The command's case: the field defaults, the file, ``--set``, the flags, in that order.

    Raises
    ------
    ParameterError
        A field given both by ``--set`` and by its flag (naming both), or a value that breaks a
        rule, named by what gave it (the flag, or ``--set NAME``).
    """
    from wheelhop.model.errors import ParameterError

    kind = kind or args.case_kind
    assignments = list(getattr(args, "assignments", []) or [])
    typed = {kind.canonical(item.partition("=")[0].strip()): item.partition("=")[0].strip() for item in assignments}
    flags = [(spec, getattr(args, spec.dest)) for spec in getattr(args, "field_flags", ()) if getattr(args, spec.dest, None) is not None]
    for spec, _ in flags:
        if spec.field in typed:
            raise ParameterError(f"--set {typed[spec.field]}", None, f"is also given by {spec.flag}: give it once")
    case = kind.base(args)
    try:
        case = kind.assign(case, assignments)
    except ParameterError as exc:  # name the option the value came from
        where = "--set" if exc.field == "assignment" else exc.field if exc.field.startswith("--set") else f"--set {exc.field}"
        raise ParameterError(where, exc.value, exc.rule) from None
    values: dict[str, Any] = {}
    for spec, value in flags:
        if spec.check is not None:
            spec.check(args, value)
        values[spec.field] = spec.convert(value) if spec.convert is not None else value
    by_field = {spec.field: (spec, value) for spec, value in flags}
    try:
        case = kind.with_values(case, values) if values else case
    except ParameterError as exc:
        if exc.field not in by_field:
            raise
        spec, value = by_field[exc.field]
        shown = value if exc.value == values[exc.field] else exc.value  # the value as typed, in the flag's units
        raise ParameterError(spec.flag, shown, exc.rule) from None
    given = {name: f"--set {name_typed}" for name, name_typed in typed.items()}
    given.update({spec.field: spec.flag for spec, _ in flags})
    return Resolved(case, given)


def refuse_given(resolved: Resolved, varied: dict[str, str]) -> None:
    """Refuse a field that a study varies (``varied``: field -> the axis as typed, e.g.
    ``--vary speed``) and that ``--set`` or its flag also gives: one of the two would be silently
    ignored. A file's value is only a default and may stay."""
    from wheelhop.model.errors import ParameterError

    for name, axis in varied.items():
        if name in resolved.given:
            raise ParameterError(resolved.given[name], None, f"is varied by {axis}: give it once")


@contextlib.contextmanager
def named(option: str, separator: str = " ") -> Iterator[None]:
    """Name ``option`` (as typed: a flag, a file) in the ParameterErrors of the values it gave."""
    from wheelhop.model.errors import ParameterError

    try:
        yield
    except ParameterError as exc:
        if exc.field.startswith(option) or option in str(exc):  # named already
            raise
        raise ParameterError(f"{option}{separator}{exc.field}", exc.value, exc.rule) from None


__all__ = ["CaseKind", "FieldFlag", "Resolved", "field_flag", "field_flags", "merge", "named", "refuse_given"]
