"""One explicit, bounded cache of built objects, keyed by value.

Symbolic models, problems, integrators and compiled steppers are expensive to build and depend
only on structural choices (number of modes, pressure law, contact law, road shape, solver
settings), never on parameter values. wheelhop builds each once and keeps it in a :class:`Cache`
under a key made of those choices (frozen dataclasses and strings, compared by value), so runs
that differ only in their numbers share one set.

There is one default cache, :data:`default_cache`, that the library uses unless it is given
another; it holds at most ``maxsize`` objects and drops the least recently used. ``clear()``
empties it; nothing else in wheelhop keeps built objects between calls. Every public entry point
takes ``cache=None`` meaning the default cache, resolves it once (:func:`resolve_cache`) and
passes the resolved cache explicitly to everything it calls.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any, TypeVar

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError

T = TypeVar("T")


class Cache:
    """A least-recently-used cache of at most ``maxsize`` built objects.

    Parameters
    ----------
    maxsize : int
        Largest number of entries.

    Examples
    --------
    >>> cache = Cache(maxsize=2)
    >>> cache.get(("square", 3), lambda: 9)
    9
    """

    @checked()
    def __init__(self, maxsize: int = 128) -> None:
        if isinstance(maxsize, bool) or not isinstance(maxsize, int) or maxsize < 1:
            raise ParameterError("maxsize", maxsize, "must be an integer >= 1")
        self.maxsize = maxsize
        self._entries: OrderedDict[Hashable, Any] = OrderedDict()
        self.hits = 0
        self.misses = 0

    @checked()
    def get(self, key: Hashable, build: Callable[[], T]) -> T:
        """The entry under ``key``, built by ``build()`` if it is not there yet."""
        if key in self._entries:
            self.hits += 1
            self._entries.move_to_end(key)
            return self._entries[key]
        self.misses += 1
        value = build()
        self._entries[key] = value
        while len(self._entries) > self.maxsize:
            self._entries.popitem(last=False)
        return value

    def clear(self) -> None:
        """Drop every entry."""
        self._entries.clear()

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, key: Hashable) -> bool:
        return key in self._entries


#: The cache the library uses when it is not given one.
default_cache = Cache(maxsize=128)


@checked()
def resolve_cache(cache: Cache | None) -> Cache:
    """The cache a public entry point was given, or :data:`default_cache` for None."""
    if cache is None:
        return default_cache
    if not isinstance(cache, Cache):
        raise ParameterError("cache", type(cache).__name__, "must be a Cache (or None: the default cache)")
    return cache
