"""Checked fields of frozen dataclasses, and composites addressed by flat field names.

Every configurable value of wheelhop is a field of a frozen dataclass, declared with one of
:func:`quantity` (a real number with a unit and a rule), :func:`integer` or :func:`choice`. The
field's metadata carries its unit, its meaning and its rule; :class:`Checked` applies the rules on
construction, so an object that exists is valid. A broken rule raises
:class:`~wheelhop.model.errors.ParameterError` naming the field, its value and the rule.

A :class:`Composite` is a frozen dataclass whose fields are checked scalars, :class:`Checked`
groups or further composites. Its fields are addressed by their flat names (``m1``, ``hE``,
``u_max``; every name is unique within a composite), which is what ``--set NAME=VALUE``, sweeps and
TOML files use. Its TOML form has the root's scalars at the top, one ``[section]`` per group, and a
section per nested composite for that composite's own scalars.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import numbers
import tomllib
import types
from collections.abc import Iterable, Iterator, Mapping
from typing import Any

from wheelhop.model.errors import ParameterError

POSITIVE = "> 0"
NONNEGATIVE = ">= 0"
FINITE = "finite"


def quantity(default: Any, unit: str, doc: str, rule: str = POSITIVE, *, lower: float | None = None,
             upper: float | None = None, hint: str = "", label: str | None = None, optional: bool = False) -> Any:  # fmt: skip
    """A real-valued field [unit]: finite, obeying ``rule`` (``"> 0"``, ``">= 0"`` or ``"finite"``)
    and, where given, the sanity bounds ``lower <= value <= upper`` (``hint`` says how to go past
    them). ``label`` names the field in messages (default: its name). A ``default`` of
    ``dataclasses.MISSING`` makes the field required; an ``optional`` field may be None (a value
    derived from others, as its doc says)."""
    meta = {"kind": "float", "unit": unit, "doc": doc, "rule": rule, "lower": lower, "upper": upper, "hint": hint,
            "label": label, "optional": optional}  # fmt: skip
    return dataclasses.field(default=default, metadata=meta)


def integer(default: int, doc: str, minimum: int = 0, maximum: int | None = None, hint: str = "") -> Any:
    """An integer field within [minimum, maximum]; numpy integers are accepted."""
    meta = {"kind": "int", "unit": "-", "doc": doc, "lower": minimum, "upper": maximum, "hint": hint}
    return dataclasses.field(default=default, metadata=meta)


def choice(default: str, doc: str, choices: tuple[str, ...]) -> Any:
    """A field whose value is one of ``choices``."""
    return dataclasses.field(default=default, metadata={"kind": "choice", "unit": "-", "doc": doc, "choices": choices})


def check_value(name: str, value: Any, meta: dict[str, Any]) -> Any:
    """``value`` checked (and converted: float, int or str) by a field's metadata."""
    kind = meta["kind"]
    if value is None and meta.get("optional"):
        return None
    if kind == "choice":
        if value not in meta["choices"]:
            raise ParameterError(name, value, f"must be one of {', '.join(meta['choices'])}")
        return value
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise ParameterError(name, value, f"must be an integer >= {meta['lower']}" + _beyond(meta))
        value = int(value)
        lower, upper = meta["lower"], meta["upper"]
        if value < lower or (upper is not None and value > upper):
            span = f">= {lower}" if upper is None else f"from {lower} to {upper}"
            raise ParameterError(name, value, f"must be an integer {span}{_beyond(meta)}")
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(name, value, "must be a real number")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(name, value, "must be finite")
    rule = meta["rule"]
    if (rule == POSITIVE and not value > 0.0) or (rule == NONNEGATIVE and not value >= 0.0):
        raise ParameterError(name, value, f"must be {rule}")
    lower, upper = meta.get("lower"), meta.get("upper")
    if lower is not None and value < lower:
        raise ParameterError(name, value, f"must be >= {lower:g} {meta['unit']}{_beyond(meta)}")
    if upper is not None and value > upper:
        raise ParameterError(name, value, f"must be <= {upper:g} {meta['unit']}{_beyond(meta)}")
    return value


def _beyond(meta: dict[str, Any]) -> str:
    return f" ({meta['hint']})" if meta.get("hint") else ""


def parse_text(name: str, text: str, meta: dict[str, Any]) -> Any:
    """A field's value from text (a ``--set`` value or a sweep entry), by the field's kind."""
    text = text.strip()
    if meta["kind"] == "choice":
        return text
    try:
        return int(text) if meta["kind"] == "int" else float(text)
    except ValueError:
        raise ParameterError(name, text, "must be an integer" if meta["kind"] == "int" else "must be a number") from None


def checked_fields(cls: Any) -> list[dataclasses.Field]:
    """The fields of a dataclass that carry a rule."""
    return [f for f in dataclasses.fields(cls) if "kind" in f.metadata]


class Checked:
    """Base of frozen dataclasses whose fields are checked on construction."""

    def __post_init__(self) -> None:
        for f in checked_fields(self):
            label = f.metadata.get("label") or f.name
            object.__setattr__(self, f.name, check_value(label, getattr(self, f.name), dict(f.metadata)))


class Composite(Checked):
    """A frozen dataclass of checked scalars, groups and nested composites, with flat names.

    Subclasses may set ``INLINE`` to the names of nested composites whose scalars belong to the
    parent's top level in TOML (the physical parameters' ``g`` sits at the top of every file).
    """

    INLINE: tuple[str, ...] = ()

    # -- the name tree -----------------------------------------------------------------------------

    @classmethod
    def _children(cls) -> Iterator[tuple[str, Any, dataclasses.Field]]:
        """(field name, default-or-type, field) of the group and composite fields."""
        for f in dataclasses.fields(cls):
            if "kind" not in f.metadata and f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
                yield f.name, f.default_factory(), f  # type: ignore[misc]

    @classmethod
    def field_index(cls) -> Mapping[str, tuple[tuple[str, ...], dict[str, Any]]]:
        """Every flat name -> (path of attribute names, field metadata), in file order (read-only;
        built once per class: the layout of a class does not change)."""
        return _field_index(cls)

    @classmethod
    def _build_field_index(cls) -> dict[str, tuple[tuple[str, ...], dict[str, Any]]]:
        index: dict[str, tuple[tuple[str, ...], dict[str, Any]]] = {}
        for f in checked_fields(cls):
            index[f.name] = ((f.name,), dict(f.metadata))
        for name, default, _ in cls._children():
            sub = type(default)
            if issubclass(sub, Composite):
                items = sub.field_index().items()
            else:
                items = ((g.name, ((g.name,), dict(g.metadata))) for g in checked_fields(sub))
            for leaf, (path, meta) in items:
                index[leaf] = ((name, *path), meta)
        return index

    @classmethod
    def names(cls) -> list[str]:
        """Every flat field name, in file order."""
        return list(cls.field_index())

    @classmethod
    def _lookup(cls, name: str) -> tuple[tuple[str, ...], dict[str, Any]]:
        index = cls.field_index()
        if name not in index:
            raise ParameterError(name, None, f"unknown parameter; valid names are {', '.join(index)}")
        return index[name]

    @classmethod
    def metadata(cls, name: str) -> dict[str, Any]:
        """The metadata (kind, unit, doc, rule) of the field called ``name``."""
        return cls._lookup(name)[1]

    def get(self, name: str) -> Any:
        """The value of the field called ``name``."""
        obj: Any = self
        for part in self._lookup(name)[0]:
            obj = getattr(obj, part)
        return obj

    def with_values(self, **values: Any) -> Any:
        """A copy with the named fields replaced, e.g. ``params.with_values(m1=1200.0)``.

        Raises
        ------
        ParameterError
            For an unknown name (the message lists the valid ones) or a value that breaks a rule.
        """
        nested: dict[str, dict[str, Any]] = {}
        top: dict[str, Any] = {}
        for name, value in values.items():
            path = self._lookup(name)[0]
            if len(path) == 1:
                top[name] = value
            else:
                nested.setdefault(path[0], {})[name] = value
        changes = dict(top)
        for child, kv in nested.items():
            current = getattr(self, child)
            changes[child] = current.with_values(**kv) if isinstance(current, Composite) else dataclasses.replace(current, **kv)
        return dataclasses.replace(self, **changes)

    def with_assignments(self, assignments: Iterable[str]) -> Any:
        """Apply ``NAME=VALUE`` strings (the CLI's ``--set``); each name at most once."""
        return self.with_values(**parse_assignments(type(self), assignments))

    def as_dict(self) -> dict[str, Any]:
        """Flat ``{name: value}`` of every field, in file order."""
        return {name: self.get(name) for name in self.names()}

    # -- TOML ------------------------------------------------------------------------------------

    def toml_sections(self) -> tuple[dict[str, Any], dict[str, Any]]:
        """(top-level scalars, {section: object}) of the TOML form."""
        top: dict[str, Any] = {f.name: self for f in checked_fields(self)}
        sections: dict[str, Any] = {}
        for name, _, _ in self._children():
            value = getattr(self, name)
            if isinstance(value, Composite):
                sub_top, sub_sections = value.toml_sections()
                if name in self.INLINE:
                    top.update(sub_top)
                elif sub_top:
                    sections[name] = value
                sections.update(sub_sections)
            else:
                sections[name] = value
        return top, sections

    def to_toml(self) -> str:
        """TOML text that :meth:`from_toml` reads back to an equal object."""
        top, sections = self.toml_sections()
        lines = [_toml_line(name, owner, next(f for f in dataclasses.fields(owner) if f.name == name)) for name, owner in top.items()]
        for section, obj in sections.items():
            lines += ["", f"[{section}]"]
            own = checked_fields(obj)
            lines += [_toml_line(f.name, obj, f) for f in own]
        return "\n".join(lines).lstrip("\n") + "\n"

    @classmethod
    def section_names(cls) -> dict[str, list[str]]:
        """{section: its field names} of the TOML form ("" for the top level)."""
        return {section: list(names) for section, names in _section_names(cls).items()}

    @classmethod
    def _build_section_names(cls) -> dict[str, list[str]]:
        top, sections = cls().toml_sections()
        out = {"": list(top)}
        for section, obj in sections.items():
            out[section] = [f.name for f in checked_fields(obj)]
        return out

    @classmethod
    def from_mapping(cls, data: dict[str, Any], legacy: dict[str, str] | None = None, source: str = "parameter file") -> Any:
        """Build from parsed TOML. Missing fields keep their defaults; unknown sections and fields
        are rejected naming the valid ones. ``legacy`` maps old section names to a note: their
        fields are routed by name to wherever they live now."""
        layout = cls.section_names()
        values: dict[str, Any] = {}
        for key, item in data.items():
            if isinstance(item, dict):
                if key in layout:
                    valid = layout[key]
                elif legacy and key in legacy:
                    valid = [n for n in item if n in cls.field_index()]
                else:
                    known = ", ".join(s for s in layout if s)
                    raise ParameterError(f"{source} [{key}]", None, f"unknown section; valid sections are {known}")
                for name, value in item.items():
                    if name not in valid:
                        raise ParameterError(f"{key}.{name}", value, f"unknown field; valid fields are {', '.join(sorted(valid))}")
                    values[name] = value
            else:
                if key not in layout[""]:
                    raise ParameterError(f"{source}: {key}", item, f"unknown top-level field; valid ones are {', '.join(layout[''])}")
                values[key] = item
        return cls().with_values(**{k: _coerce(cls.metadata(k), v) for k, v in values.items()})


@functools.cache  # keyed by class: one entry per composite class, never stale (a class's fields are fixed)
def _field_index(cls: type[Composite]) -> Mapping[str, tuple[tuple[str, ...], dict[str, Any]]]:
    return types.MappingProxyType(cls._build_field_index())


@functools.cache  # as above
def _section_names(cls: type[Composite]) -> dict[str, tuple[str, ...]]:
    return {section: tuple(names) for section, names in cls._build_section_names().items()}


def parse_assignments(cls: Any, assignments: Iterable[str]) -> dict[str, Any]:
    """``{name: value}`` from ``NAME=VALUE`` strings, values parsed by each field's kind."""
    values: dict[str, Any] = {}
    for item in assignments:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ParameterError("assignment", item, "must have the form NAME=VALUE")
        if name in values:
            raise ParameterError("assignment", item, f"sets {name} a second time")
        values[name] = parse_text(name, text, cls.metadata(name))
    return values


def parse_toml(text: str, source: str) -> dict[str, Any]:
    """Parsed TOML; an error names ``source`` (the file) and the line, not the contents."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(source, None, f"is not valid TOML ({exc})") from None


def _coerce(meta: dict[str, Any], value: Any) -> Any:
    """Accept TOML integers for real-valued fields (``m1 = 1500``)."""
    if meta["kind"] == "float" and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def _toml_line(name: str, owner: Any, f: dataclasses.Field) -> str:
    value = getattr(owner, name)
    if value is None:  # an optional field left to its derived value: TOML has no null
        return f"# {name} = (derived)  # [{f.metadata.get('unit', '-')}] {f.metadata.get('doc', '')}"
    text = '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"' if isinstance(value, str) else repr(value)
    return f"{name} = {text}  # [{f.metadata.get('unit', '-')}] {f.metadata.get('doc', '')}"
