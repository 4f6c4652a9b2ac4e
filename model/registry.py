"""Registries: each kind of pluggable object (roads, solvers, contact and pressure laws, vehicle
kinds, controllers) registered once, by name, in the library.

A :class:`Registry` maps names to classes (or, for stateless laws, instances). Everything that
lists the names of a kind (the CLI's choices and help, the sweep's fields, the TOML sections, the
exports, error messages) reads them from its registry, so adding a kind is one decorated class:

.. code-block:: python

    from wheelhop.model.physics.roads import ROADS, RoadProfile

    @ROADS.register("speed-hump")
    class SpeedHump(RoadProfile):
        ...

A class registered from a user's own module works everywhere a built-in one does, once that module
is imported. For the CLI, an installed package can declare such modules as entry points of the
group ``wheelhop.plugins`` (``[project.entry-points."wheelhop.plugins"] name = "package.module"``);
:func:`load_plugins` imports them.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from importlib import import_module
from importlib.metadata import entry_points
from typing import Generic, TypeVar

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError

T = TypeVar("T")

#: The entry-point group whose modules register plugins (see :func:`load_plugins`).
PLUGIN_GROUP = "wheelhop.plugins"


class Registry(Generic[T]):
    """Names of one kind of object and what they stand for, in the order registered.

    Parameters
    ----------
    kind : str
        What is registered, in words ("road", "solver"), for messages.
    field : str
        The field or argument that names one (``road``, ``method``), for :class:`ParameterError`.
    """

    @checked()
    def __init__(self, kind: str, field: str) -> None:
        self.kind = kind
        self.field = field
        self._items: dict[str, T] = {}

    @checked()
    def register(self, name: str, *, replace: bool = False) -> Callable[[T], T]:
        """A decorator registering its class under ``name``; ``replace`` lets a name be taken
        over (otherwise registering a name twice is an error)."""

        def decorate(item: T) -> T:
            self.add(name, item, replace=replace)
            return item

        return decorate

    @checked()
    def add(self, name: str, item: T, *, replace: bool = False) -> None:
        """Register ``item`` under ``name``."""
        if not isinstance(name, str) or not name or name != name.strip():
            raise ParameterError(f"{self.kind} name", name, "must be a non-empty string without surrounding spaces")
        if name in self._items and not replace and self._items[name] is not item:
            raise ParameterError(f"{self.kind} name", name, f"is already registered (to {self._describe(self._items[name])})")
        self._items[name] = item

    @checked()
    def remove(self, name: str) -> T:
        """Unregister ``name`` and return what it stood for (an unknown name: ParameterError listing
        the names)."""
        item = self[name]
        del self._items[name]
        return item

    @contextlib.contextmanager
    @checked()
    def temporarily(self, name: str, item: T) -> Iterator[T]:
        """Register ``item`` under ``name`` for the ``with`` block (over what the name stood for, if
        anything), then restore the registry as it was, in its order.

        Examples
        --------
        >>> from wheelhop.model.physics.roads import ROADS, Flat
        >>> with ROADS.temporarily("level", Flat):
        ...     "level" in ROADS.names()
        True
        >>> "level" in ROADS.names()
        False
        """
        before = list(self._items.items())
        self.add(name, item, replace=True)
        try:
            yield item
        finally:
            self._items.clear()
            self._items.update(before)

    def __getitem__(self, name: str) -> T:
        try:
            return self._items[name]
        except (KeyError, TypeError):
            raise ParameterError(self.field, name, f"must be one of {', '.join(self._items)}") from None

    @checked()
    def get(self, name: str) -> T:
        """What ``name`` stands for; an unknown name raises :class:`ParameterError` listing the
        registered ones."""
        return self[name]

    @checked()
    def name_of(self, item: object) -> str:
        """The name under which ``item`` (a registered class, an instance of one, or a registered
        instance) is registered."""
        for name, registered in self._items.items():
            if item is registered or (isinstance(registered, type) and type(item) is registered):
                return name
        raise ParameterError(
            self.field, self._describe(item), f"is not a registered {self.kind}; register it with {self.kind.upper()}S.register(name)"
        )

    def names(self) -> tuple[str, ...]:
        """The registered names, in the order registered."""
        return tuple(self._items)

    def items(self) -> tuple[tuple[str, T], ...]:
        return tuple(self._items.items())

    @property
    def choices(self) -> Sequence[str]:
        """The names as a live sequence: a field's ``choices`` that sees what is registered
        later (read at check time, not frozen at import)."""
        return _Names(self)

    def __contains__(self, name: object) -> bool:
        return name in self._items

    def __iter__(self) -> Iterator[str]:
        return iter(tuple(self._items))

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        return f"Registry({self.kind!r}: {', '.join(self._items)})"

    @staticmethod
    def _describe(item: object) -> str:
        cls = item if isinstance(item, type) else type(item)
        return f"{cls.__module__}.{cls.__qualname__}"


class _Names(Sequence[str]):
    """The names of a registry, read when used (see :attr:`Registry.choices`)."""

    def __init__(self, registry: Registry[object]) -> None:
        self._registry = registry

    def __getitem__(self, index):  # type: ignore[no-untyped-def]
        return self._registry.names()[index]

    def __len__(self) -> int:
        return len(self._registry)

    def __contains__(self, name: object) -> bool:
        return name in self._registry

    def __iter__(self) -> Iterator[str]:
        return iter(self._registry.names())

    def __repr__(self) -> str:
        return repr(self._registry.names())


@checked()
def load_plugins(group: str = PLUGIN_GROUP) -> list[str]:
    """Import the modules that installed packages declare as entry points of ``group``, so that
    what they register is available; returns the modules' names. A module that fails to import
    raises :class:`ParameterError` naming the entry point."""
    loaded = []
    for point in entry_points(group=group):
        try:
            import_module(point.value.partition(":")[0])
        except Exception as exc:  # a broken plugin is named, not hidden behind a traceback
            raise ParameterError(f"plugin {point.name}", point.value, f"failed to import: {exc}") from None
        loaded.append(point.value)
    return loaded
