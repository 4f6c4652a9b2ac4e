"""Checked arguments of public functions, by the same rules as the fields.

:func:`checked` wraps a public function so that every argument it is given is checked before any
work, by a rule: the fields' own metadata where the argument is a field (a speed is
``Scenario.V``'s rule: :func:`field_rule`), an array rule (:data:`FREQUENCIES`), an instance rule
(:func:`instance_of`), a choice among a registry's names (:func:`one_of`), or, for every argument
without an explicit rule, the rule read from its type hint (``float`` is a finite real number,
``int`` an integer, ``Parameters`` an instance of a class of that name, ``X | None`` X or None,
None meaning the default the docstring states). A broken rule raises
:class:`~wheelhop.model.errors.ParameterError` naming the argument, its value (shortened where
long) and the rule, as a field does::

    @checked(V=SPEED, f_hz=FREQUENCIES)
    def response(sys: control.StateSpace, V: float, f_hz: np.ndarray) -> ...

Only the arguments given are checked (a default is the library's own value); a missing argument
is still Python's TypeError. This module sits low: it imports only the errors, the fields and
numpy, and knows other classes by name, so any module may use it.
"""

from __future__ import annotations

import abc
import dataclasses
import enum
import functools
import inspect
import math
import numbers
import os
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import FINITE, NONNEGATIVE, POSITIVE, check_value

WRONG = object()
"""A value no rule accepts (the wrong-type probe of the tests)."""


class Shown(str):
    """A long value's shortened text, shown in a message without quotes."""

    def __repr__(self) -> str:
        return str(self)


def shown(value: Any) -> Any:
    """``value`` as a message shows it: itself, or its text cut to 80 characters."""
    try:
        text = repr(value)
    except Exception:  # noqa: BLE001 - a value whose repr fails is still named
        text = f"<{type(value).__name__}>"
    if len(text) <= 80 and not isinstance(value, np.ndarray):
        return value
    text = " ".join(text.split())
    return Shown(text if len(text) <= 80 else text[:77] + "...")


class Refused(Exception):  # noqa: N818 - internal: a rule's refusal, before it is named (cheap: no repr of the value)
    """A rule's refusal of a value, with the rule's words; :meth:`Rule.check` turns it into a
    ParameterError naming the argument and showing the value."""

    def __init__(self, rule: str) -> None:
        super().__init__(rule)
        self.rule = rule


def refuse(name: str, value: Any, rule: str) -> ParameterError:
    """The error for ``name = value`` breaking ``rule``."""
    return ParameterError(name, Shown("None") if value is None else shown(value), rule)


class Rule(abc.ABC):
    """A rule on one argument: :meth:`check` raises ParameterError; :meth:`bad_values` gives values
    the rule refuses (a wrong type first, then values out of range), for the tests."""

    def check(self, name: str, value: Any) -> None:
        """Raise ParameterError naming ``name`` if ``value`` breaks the rule."""
        try:
            self.test(value)
        except Refused as exc:
            raise refuse(name, value, exc.rule) from None

    @abc.abstractmethod
    def test(self, value: Any) -> None:
        """Raise :class:`Refused` (with the rule's words) if ``value`` breaks the rule."""

    def bad_values(self) -> tuple[Any, ...]:
        return (WRONG,)

    def _accepts(self, value: Any) -> bool:
        try:
            self.test(value)
        except Refused:
            return False
        return True


@dataclasses.dataclass(frozen=True)
class Anything(Rule):
    """No rule (``Any``, ``object``, no hint)."""

    def test(self, value: Any) -> None:
        return None

    def bad_values(self) -> tuple[Any, ...]:
        return ()


@dataclasses.dataclass(frozen=True)
class FieldRule(Rule):
    """A field's rule, by its metadata (``quantity``, ``integer`` or ``choice``)."""

    meta: Mapping[str, Any]

    def test(self, value: Any) -> None:
        if self.meta["kind"] == "float" and isinstance(value, np.ndarray) and value.ndim == 0:
            value = value[()]
        probe = value if isinstance(value, (numbers.Number, str, type(None))) else WRONG  # refused alike, without repr of an array
        try:
            check_value("value", probe, dict(self.meta))
        except ParameterError as exc:
            raise Refused(exc.rule) from None

    def bad_values(self) -> tuple[Any, ...]:
        meta, kind = self.meta, self.meta["kind"]
        if kind == "choice":
            return (WRONG, "no-such-" + "-".join(meta["choices"])[:20])
        if kind == "int":
            out = [WRONG, 1.5, meta["lower"] - 1]
            return tuple(out + ([meta["upper"] + 1] if meta["upper"] is not None else []))
        out = ["1.0", math.nan]
        if meta["rule"] in (POSITIVE, NONNEGATIVE):
            out.append(-1.0)
        if meta.get("lower") is not None:
            out.append(meta["lower"] - abs(meta["lower"]) - 1.0)
        if meta.get("upper") is not None:
            out.append(meta["upper"] + abs(meta["upper"]) + 1.0)
        return tuple([WRONG, *out])


def real(rule: str = FINITE, unit: str = "-", lower: float | None = None, upper: float | None = None) -> FieldRule:
    """A real number [unit], finite, obeying ``rule`` (``"> 0"``, ``">= 0"``, ``"finite"``) and the bounds."""
    return FieldRule({"kind": "float", "unit": unit, "rule": rule, "lower": lower, "upper": upper, "hint": ""})


def integer_in(minimum: int = 0, maximum: int | None = None) -> FieldRule:
    """An integer in [minimum, maximum]."""
    return FieldRule({"kind": "int", "unit": "-", "lower": minimum, "upper": maximum, "hint": ""})


def field_rule(cls: Any, name: str) -> FieldRule:
    """The rule of the field ``name`` of the dataclass ``cls`` (``field_rule(Scenario, "V")``)."""
    for f in dataclasses.fields(cls):
        if f.name == name and "kind" in f.metadata:
            return FieldRule(dict(f.metadata))
    raise ParameterError(f"{cls.__name__}.{name}", None, "is not a checked field")


@dataclasses.dataclass(frozen=True)
class Array(Rule):
    """A finite array of ``ndim`` dimensions (None: any), obeying ``rule`` elementwise, non-empty
    unless ``empty``, real unless not ``real`` (then complex too: a frequency response), finite
    unless not ``finite``."""

    rule: str = FINITE
    ndim: int | None = None
    empty: bool = False
    real: bool = True
    finite: bool = True

    def test(self, value: Any) -> None:
        if isinstance(value, (str, bytes)) or value is None:
            raise Refused("must be an array of real numbers")
        try:
            a = value if isinstance(value, np.ndarray) else np.asarray(value)
        except Exception:  # noqa: BLE001 - ragged or odd containers
            raise Refused("must be an array of real numbers") from None
        if a.dtype.kind not in ("biuf" if self.real else "biufc"):
            raise Refused("must be an array of real numbers" if self.real else "must be an array of numbers")
        if self.ndim is not None and a.ndim != self.ndim:
            raise Refused(f"must be a {self.ndim}-D array (got {a.ndim}-D)")
        if a.size == 0 and not self.empty:
            raise Refused("must not be empty")
        if self.finite and not np.all(np.isfinite(a)):
            raise Refused("must be finite")
        if (self.rule == POSITIVE and not np.all(a > 0)) or (self.rule == NONNEGATIVE and not np.all(a >= 0)):
            raise Refused(f"every value must be {self.rule}")

    def bad_values(self) -> tuple[Any, ...]:
        out: list[Any] = [WRONG, "abc", None] + ([[math.nan]] if self.finite else [])
        if not self.empty:
            out.append([])
        if self.rule in (POSITIVE, NONNEGATIVE):
            out.append([-1.0])
        if self.ndim == 1:
            out.append([[1.0]])
        return tuple(out)


SAMPLES = Array(ndim=1, empty=True, finite=False)
"""Samples of a profile: a 1-D array of real numbers (their count and values are the profile's own
checks, which name the point)."""

FREQUENCIES = Array(POSITIVE, ndim=1)
"""Frequencies [Hz]: a non-empty 1-D array of finite values > 0."""


def _class_names(value: Any) -> set[str]:
    return {c.__name__ for c in type(value).__mro__}


@dataclasses.dataclass(frozen=True)
class InstanceOf(Rule):
    """An instance of one of ``classes`` (classes, or class names matched along the value's
    class hierarchy, so that a module needs not import a class to name it)."""

    classes: tuple[Any, ...]

    def test(self, value: Any) -> None:
        names = _class_names(value)
        for c in self.classes:
            if isinstance(c, str):
                if c in names:
                    return
            elif _is_protocol(c):
                if not getattr(c, "_is_runtime_protocol", False) or isinstance(value, c):
                    return
            elif isinstance(value, c):
                return
        wanted = " or ".join(_a(c) if isinstance(c, str) else _class_words(c) for c in self.classes)
        raise Refused(f"must be {wanted} (got {type(value).__name__})")

    def bad_values(self) -> tuple[Any, ...]:
        return tuple(v for v in (WRONG, [], "") if not self._accepts(v))[:1]


def _class_words(c: type) -> str:
    if issubclass(c, enum.Enum):  # an enum: its members
        return " or ".join(f"{c.__name__}.{m.name}" for m in c)
    return _a(c.__name__)


def _a(name: str) -> str:
    return ("an " if name[:1] in "AEIOU" else "a ") + name


def _is_protocol(c: Any) -> bool:
    return isinstance(c, type) and getattr(c, "_is_protocol", False)


def instance_of(*classes: Any) -> InstanceOf:
    """An instance of one of ``classes`` (classes or class names)."""
    return InstanceOf(tuple(classes))


@dataclasses.dataclass(frozen=True)
class OneOf(Rule):
    """One of ``names``: a tuple, or an object with ``names()`` (a registry, read at each call, so
    a name registered later is accepted)."""

    names: Any

    def choices(self) -> tuple[str, ...]:
        return tuple(self.names.names()) if hasattr(self.names, "names") else tuple(self.names)

    def test(self, value: Any) -> None:
        names = self.choices()
        if not isinstance(value, str) or value not in names:
            raise Refused(f"must be one of {', '.join(names)}")

    def bad_values(self) -> tuple[Any, ...]:
        return (WRONG, "no-such-name")


def one_of(names: Any) -> OneOf:
    """One of ``names`` (a tuple, or a registry)."""
    return OneOf(names)


@dataclasses.dataclass(frozen=True)
class By(Rule):
    """The rule of a checker function that raises ParameterError (``by(check_class)``), naming
    the argument."""

    checker: Callable[[Any], Any]
    bad: tuple[Any, ...] = (WRONG,)

    def test(self, value: Any) -> None:
        try:
            self.checker(value)
        except ParameterError as exc:
            raise Refused(exc.rule) from None

    def bad_values(self) -> tuple[Any, ...]:
        return self.bad


def by(checker: Callable[[Any], Any], *bad: Any) -> By:
    """The rule of ``checker`` (a function raising ParameterError); ``bad``: values it refuses, for the tests."""
    return By(checker, (WRONG, *bad))


@dataclasses.dataclass(frozen=True)
class Either(Rule):
    """Any of ``rules`` (``X | Y``); ``none`` accepts None too (``X | None``: None is the default)."""

    rules: tuple[Rule, ...]
    none: bool = False

    def test(self, value: Any) -> None:
        if value is None and self.none:
            return
        first: Refused | None = None
        for rule in self.rules:
            try:
                rule.test(value)
                return
            except Refused as exc:
                first = first or exc
        if first is None:
            raise Refused("must be None")
        if len(self.rules) == 1:
            raise first
        words = [_rule_words(r).removeprefix("must be ") for r in self.rules] + (["None"] if self.none else [])
        raise Refused("must be " + " or ".join(words))

    def bad_values(self) -> tuple[Any, ...]:
        if any(isinstance(r, Anything) for r in self.rules):
            return ()
        if len(self.rules) == 1:
            return tuple(v for v in self.rules[0].bad_values() if not (v is None and self.none))
        return tuple(v for v in (WRONG, "no-such-name") if not self._accepts(v))


def either(*rules: Rule) -> Either:
    """Any of ``rules`` (a name of a registry or an object: ``either(one_of(CONTACT_LAWS), instance_of(ContactLaw))``)."""
    return Either(tuple(rules))


def optional(rule: Rule) -> Either:
    """``rule``, or None (the default, as the docstring says)."""
    return Either((rule,), none=True)


def _rule_words(rule: Rule) -> str:
    try:
        rule.test(WRONG)
    except Refused as exc:
        return exc.rule.split(" (got")[0]
    return "anything"


@dataclasses.dataclass(frozen=True)
class Kind(Rule):
    """A value of a plain kind: ``accepts`` says whether it is one, ``words`` what it must be."""

    words: str
    accepts: Callable[[Any], bool]
    bad: tuple[Any, ...] = (WRONG,)

    def test(self, value: Any) -> None:
        if not self.accepts(value):
            raise Refused(f"must be {self.words} (got {type(value).__name__})")

    def bad_values(self) -> tuple[Any, ...]:
        return self.bad


def _is_real(v: Any) -> bool:
    return (isinstance(v, numbers.Real) and not isinstance(v, bool)) or (isinstance(v, np.ndarray) and v.ndim == 0 and np.isrealobj(v))


def _is_symbolic(v: Any) -> bool:
    return _is_real(v) or isinstance(v, np.ndarray) or bool(_class_names(v) & {"SX", "MX", "DM"})


def _is_sequence(v: Any) -> bool:
    return (isinstance(v, (Sequence, np.ndarray, range)) or hasattr(v, "__array__")) and not isinstance(v, (str, bytes))


def _is_iterable(v: Any) -> bool:
    return isinstance(v, Iterable) and not isinstance(v, (str, bytes))


_ANY_ARRAY = Array(empty=True, real=False, finite=False)  # an array by its hint only: numbers of any size and value
TEXT = Kind("a string", lambda v: isinstance(v, str))
FLAG = Kind("True or False", lambda v: isinstance(v, (bool, np.bool_)))
PATH = Kind("a path (str or os.PathLike)", lambda v: isinstance(v, (str, os.PathLike)) and "\0" not in os.fspath(v))
BYTES = Kind("bytes", lambda v: isinstance(v, (bytes, bytearray, memoryview)))
FUNCTION = Kind("callable", callable)
SYMBOLIC = Kind("a number, an array or a CasADi expression", _is_symbolic)
SEQUENCE = Kind("a sequence (list, tuple or array)", _is_sequence)
ITERABLE = Kind("an iterable", _is_iterable)
MAPPING = Kind("a mapping (dict)", lambda v: isinstance(v, Mapping))
REAL = real()
INTEGER = Kind("an integer", lambda v: isinstance(v, (numbers.Integral, np.integer)) and not isinstance(v, (bool, np.bool_)), (WRONG, 1.5, True))

_BY_NAME: dict[str, Rule] = {
    "float": REAL, "int": INTEGER, "bool": FLAG, "str": TEXT, "bytes": BYTES, "Path": PATH, "PathLike": PATH,
    "ndarray": _ANY_ARRAY, "ArrayLike": _ANY_ARRAY, "NDArray": _ANY_ARRAY, "SX": SYMBOLIC, "MX": SYMBOLIC, "Symbolic": SYMBOLIC,
    "Sequence": SEQUENCE, "list": SEQUENCE, "tuple": SEQUENCE, "Iterable": ITERABLE, "Iterator": ITERABLE,
    "dict": MAPPING, "Mapping": MAPPING, "Callable": FUNCTION, "Progress": FUNCTION, "Rate": FUNCTION, "Any": Anything(), "object": Anything(), "T": Anything(),
}  # fmt: skip


def rule_from_hint(hint: Any, names: Mapping[str, Any] | None = None) -> Rule:
    """The rule a type hint (a string under ``from __future__ import annotations``) implies;
    ``names`` (the function's module globals) resolves protocols and aliases."""
    if hint is inspect.Parameter.empty:
        return Anything()
    text = hint if isinstance(hint, str) else getattr(hint, "__name__", str(hint))
    parts = [p.strip() for p in _split_top(text, "|")]
    none = "None" in parts
    rules = tuple(_rule_of_part(p, names or {}) for p in parts if p != "None")
    if len(rules) == 1 and not none:
        return rules[0]
    return Either(rules, none=none)


def _split_top(text: str, sep: str) -> list[str]:
    out, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        depth += ch == "["
        depth -= ch == "]"
        if ch == sep and depth == 0:
            out.append(text[start:i])
            start = i + 1
    return [*out, text[start:]]


def _rule_of_part(part: str, names: Mapping[str, Any]) -> Rule:
    base = re.sub(r"\[.*\]$", "", part).split(".")[-1]
    if base in _BY_NAME:
        return _BY_NAME[base]
    known = names.get(part)
    if known is not None and not isinstance(known, type):  # an alias: Callable[...] or a union
        return FUNCTION if callable(known) and "Callable" in repr(known) else Anything()
    if isinstance(known, type):  # a class the module imports (a protocol: checked where runtime-checkable)
        return instance_of(known)
    if base == "Function":
        return instance_of("Function")
    return instance_of(base)


def checked(**rules: Rule) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Check a function's given arguments before it runs: by ``rules`` (argument name -> rule),
    and every other argument by its type hint (:func:`rule_from_hint`)."""

    def wrap(fn: Callable[..., Any]) -> Callable[..., Any]:
        sig = inspect.signature(fn)
        unknown = set(rules) - set(sig.parameters)
        if unknown:
            raise ParameterError(fn.__qualname__, sorted(unknown), "names no argument of the function")
        table: dict[str, Rule] = {}
        for name, p in sig.parameters.items():
            if name in ("self", "cls") or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
                continue
            table[name] = rules[name] if name in rules else rule_from_hint(p.annotation, fn.__globals__)
        table = {name: rule for name, rule in table.items() if not isinstance(rule, Anything)}

        positional = [name for name, p in sig.parameters.items() if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]

        spare = any(p.kind == p.VAR_POSITIONAL for p in sig.parameters.values())

        @functools.wraps(fn)
        def call(*args: Any, **kwargs: Any) -> Any:
            if len(args) > len(positional) and not spare:
                return fn(*args, **kwargs)  # a call that does not fit: Python's own error
            for name, value in zip(positional, args):
                rule = table.get(name)
                if rule is not None:
                    rule.check(name, value)
            for name, value in kwargs.items():
                rule = table.get(name)
                if rule is not None:
                    rule.check(name, value)
            return fn(*args, **kwargs)

        call.__rules__ = table  # type: ignore[attr-defined]
        return call

    return wrap


def check(name: str, value: Any, rule: Rule) -> Any:
    """``value`` checked by ``rule`` (for a constructor's ``__post_init__``); returns ``value``."""
    rule.check(name, value)
    return value
