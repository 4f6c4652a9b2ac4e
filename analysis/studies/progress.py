"""Progress bars on long studies (tqdm, on stderr so that ``--json`` output stays clean)."""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

from tqdm import tqdm

T = TypeVar("T")


def progress(items: Iterable[T], label: str, enabled: bool = True, total: int | None = None) -> Iterator[T]:
    """Iterate over ``items`` with a progress bar when ``enabled`` and stderr is a terminal."""
    yield from tqdm(items, desc=label, total=total, disable=not enabled or not sys.stderr.isatty(), file=sys.stderr, leave=False)
