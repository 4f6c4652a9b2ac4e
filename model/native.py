"""Native calls as the package makes them: interruptible, with no child outliving the process, and
silenced where wheelhop handles what they print.

**Interruptible.** CasADi's long native calls (a spline over millions of samples, the Jacobian of a
crossing model with hundreds of modes, an NLP solver's or an integrator's construction with their
derivatives) release the GIL but never look at signals, so Ctrl-C and SIGTERM would wait until the
call returns (minutes). :func:`interruptible` runs such a call in a daemon thread while the main
thread waits: a signal raises its exception in the main thread at once, which unwinds as usual
(compilers killed, workers stopped, temporary files removed), and the command line ends the process
with the abandoned call (``wheelhop.analysis.cli.main``). Every such call site is routed through it:
tests/model/test_native.py walks the package's source and fails on one that is not.

**Children.** :func:`bound_to_parent` wraps a child's command so that it runs in its own process
group under a small supervisor that kills the group when the parent goes, however it goes (SIGKILL
included): no compiler outlives wheelhop.

**Silenced.** CasADi prints "Event support is experimental" whenever an integrator with events is built, and
SUNDIALS prints its own diagnostics before an error that wheelhop catches and reports (or works
around) with a proper exception, and qpOASES prints a licence banner on its first solve. None of
it should reach a user's terminal or a ``--json`` pipe.
"""

from __future__ import annotations

import contextlib
import fcntl
import gc
import io
import os
import sys
import threading
from collections.abc import Callable, Iterator
from typing import Any, TypeVar

from wheelhop.model.arguments import checked

T = TypeVar("T")

#: The name of the threads :func:`interruptible` runs native calls in.
NATIVE_THREAD = "wheelhop native call"

#: The interrupts that abandoned a native call, kept (with their tracebacks, and so the frames they
#: unwound) until the process ends: see :func:`interruptible`.
ABANDONED: list[tuple[threading.Event, BaseException]] = []

#: How often [s] the supervisor of :func:`bound_to_parent` looks whether its parent is still there.
SUPERVISOR_POLL = 0.05

#: The supervisor: runs the command in the process group it leads, passes its exit code on, and kills
#: the group (the compiler driver and what it started: cc1, as, ld) once its parent is gone.
SUPERVISOR = (
    "import os, signal, subprocess, sys, time\n"
    "parent = int(sys.argv[1])\n"
    "child = subprocess.Popen(sys.argv[3:])\n"
    "while child.poll() is None:\n"
    "    if os.getppid() != parent:\n"
    "        os.killpg(0, signal.SIGKILL)\n"
    "    time.sleep(float(sys.argv[2]))\n"
    "sys.exit(child.returncode if child.returncode >= 0 else 128 - child.returncode)\n"
)


@checked()
def interruptible(call: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """``call(*args, **kwargs)``, where a signal can interrupt it: in the main thread the call runs
    in a daemon thread (named :data:`NATIVE_THREAD`) while the main thread waits, so that Ctrl-C or
    SIGTERM raise their exceptions at once (the abandoned call ends with the process); elsewhere
    (a worker process's thread, a nested call) it runs in place. Exceptions of the call are raised
    in the caller's thread."""
    if threading.current_thread() is not threading.main_thread():
        return call(*args, **kwargs)
    box: dict[str, Any] = {}
    done = threading.Event()

    def run() -> None:
        try:
            box["value"] = call(*args, **kwargs)
        except BaseException as exc:  # noqa: BLE001 - re-raised in the caller's thread
            box["error"] = exc
        finally:
            done.set()

    # Waited on through an Event, not Thread.join: an exception raised by a signal handler inside
    # join's wait on the thread's state lock makes CPython 3.11 release that lock and mark the
    # running thread stopped.
    threading.Thread(target=run, name=NATIVE_THREAD, daemon=True).start()
    try:
        while not done.wait(0.05):
            pass
    except BaseException as interrupt:
        _abandon(done, interrupt)
        raise
    if "error" in box:
        raise box.pop("error")
    return box.pop("value")


def _abandon(done: threading.Event, interrupt: BaseException) -> None:
    """Keep alive what the abandoned call may share with the unwinding caller: CasADi counts the
    references of its symbolic nodes without atomics, so a node freed by the caller's thread while
    the call still uses it crashes the process ("pure virtual method called"). The interrupt's
    traceback holds every frame it unwinds, with their locals, until the process ends; the cyclic
    collector is stopped (the process is ending)."""
    gc.disable()
    ABANDONED.append((done, interrupt))


@checked()
def abandoned_native_calls() -> bool:
    """Whether an interrupted :func:`interruptible` call still runs in its thread (the process must
    then end with ``os._exit``: the interpreter's shutdown would wait on it)."""
    return any(not done.is_set() for done, _ in ABANDONED)


@checked()
def bound_to_parent(command: list[str]) -> list[str]:
    """``command`` run by a supervisor that kills it, and every process it starts, when this process
    ends, however it ends: start the result with ``start_new_session=True`` so that the supervisor
    leads the group it kills. Its exit code is the command's (128 + N if signal N ended it)."""
    return [sys.executable, "-I", "-S", "-c", SUPERVISOR, str(os.getpid()), repr(SUPERVISOR_POLL), *command]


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
