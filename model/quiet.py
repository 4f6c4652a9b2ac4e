"""Silence what native libraries print to stderr where wheelhop handles the condition itself.

CasADi prints "Event support is experimental" whenever an integrator with events is built, and
SUNDIALS prints its own diagnostics before an error that wheelhop catches and reports (or works
around) with a proper exception. Neither should reach a user's terminal or a ``--json`` pipe.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def native_stderr_silenced() -> Iterator[None]:
    """Send file descriptor 2, and Python's ``sys.stderr`` (through which CasADi's Python build
    logs), to the null device for the duration of the block."""
    sys.stderr.flush()
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        with contextlib.redirect_stderr(io.StringIO()):
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)
