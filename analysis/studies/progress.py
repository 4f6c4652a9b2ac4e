"""Progress bars on long studies (tqdm, on stderr so that ``--json`` output stays clean)."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import TypeVar

from tqdm import tqdm

from wheelhop.model.arguments import checked

T = TypeVar("T")


@checked()
def progress(items: Iterable[T], label: str, enabled: bool = True, total: int | None = None) -> Iterator[T]:
    """Iterate over ``items`` with a progress bar when ``enabled`` and stderr is a terminal."""
    shown = enabled and sys.stderr is not None and sys.stderr.isatty()
    yield from tqdm(items, desc=label, total=total, disable=not shown, file=sys.stderr, leave=False)


@contextmanager
@checked()
def time_progress(tmax: float, label: str, enabled: bool = True) -> Iterator[Callable[[float], None]]:
    """A progress bar over a run's simulated time [0, tmax] [s]; yields the callback that
    :func:`~wheelhop.model.simulate` takes as ``progress``."""
    shown = enabled and sys.stderr is not None and sys.stderr.isatty()
    bar = tqdm(total=tmax, desc=label, unit="s", disable=not shown, file=sys.stderr, leave=False,
               bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s [{elapsed}<{remaining}]")  # fmt: skip

    def update(t: float) -> None:
        bar.update(max(min(t, tmax) - bar.n, 0.0))

    try:
        yield update
    finally:
        bar.close()
