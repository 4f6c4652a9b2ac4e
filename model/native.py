"""Silence what native libraries print to stderr where wheelhop handles the condition itself.

CasADi prints "Event support is experimental" whenever an integrator with events is built, and
SUNDIALS prints its own diagnostics before an error that wheelhop catches and reports (or works
around) with a proper exception, and qpOASES prints a licence banner on its first solve. None of
it should reach a user's terminal or a ``--json`` pipe.
"""

from __future__ import annotations

import contextlib
import fcntl
import io
import os
import sys
from collections.abc import Iterator

from wheelhop.model.arguments import checked


@contextlib.contextmanager
@checked()
def native_stderr_silenced(stdout: bool = False) -> Iterator[None]:
    """Send file descriptor 2, and Python's ``sys.stderr`` (through which CasADi's Python build
    logs), to the null device for the duration of the block; with ``stdout``, file descriptor 1 too
    (qpOASES prints its banner there)."""
    fds = (1, 2) if stdout else (2,)
    for stream in (sys.stdout, sys.stderr):
        if stream is not None:  # None where the process was started with it closed
            stream.flush()
    saved = {fd: _dup(fd) for fd in fds}
    opened = os.open(os.devnull, os.O_WRONLY)
    devnull = _dup(opened)
    os.close(opened)
    try:
        for fd in fds:
            os.dup2(devnull, fd)
        with contextlib.redirect_stderr(io.StringIO()):
            yield
    finally:
        for fd, copy in saved.items():
            if copy is None:  # it was closed before: close it again
                os.close(fd)
            else:
                os.dup2(copy, fd)
                os.close(copy)
        os.close(devnull)


def _dup(fd: int) -> int | None:
    """A copy of ``fd`` numbered above the standard streams (a plain ``dup`` would take a closed
    stream's number), or None if ``fd`` is not open."""
    try:
        return fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10)
    except OSError:
        return None
