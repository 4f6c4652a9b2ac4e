"""Standard output for the commands' reports and JSON."""

from __future__ import annotations

import json
import sys
from typing import Any


class Output:
    """Standard output that survives a reader going away (``| head``): the rest of the output is
    dropped, but the command goes on and writes the files it was asked for."""

    def __init__(self) -> None:
        self.closed = False
        self.warnings: list[str] = []  # the run's WheelhopWarnings, added to the JSON output

    def print(self, text: str = "") -> None:
        if self.closed or sys.stdout is None:  # None: started with stdout closed (>&-)
            self.closed = True
            return
        try:
            print(text)
            sys.stdout.flush()
        except BrokenPipeError:
            import os

            self.closed = True
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())

    def emit(self, as_json: bool, payload: Any, text: Any) -> None:
        """Print ``payload()`` as JSON or ``text()`` as it is (each made only if it is printed)."""
        if as_json:
            self.json(payload())
        else:
            self.print(text())

    def json(self, payload: Any) -> None:
        """Print ``payload`` as JSON (with the run's warnings); NaN and infinities are refused
        rather than printed."""
        if self.warnings and isinstance(payload, dict):
            payload = {**payload, "warnings": list(self.warnings)}
        self.print(json.dumps(payload, indent=2, allow_nan=False, default=_plain))


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as plain numbers and lists."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")
