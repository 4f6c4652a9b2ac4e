"""Compiled CasADi Functions, cached on disk and keyed by a hash of what they compute.

``compile_functions`` generates C code for a set of Functions, compiles it with the system's C
compiler into a shared library, and loads each Function back with :func:`casadi.external`. The
library's file name is the SHA-256 of the Functions' serialisations, the CasADi version and the
compiler flags, so a changed model (structure, road shape, contact law, step counts) gets a new
library and an unchanged one is never compiled twice. Parameter values are inputs of the
Functions, not constants in them, so one library serves every parameter set.

The cache folder is ``$WHEELHOP_CACHE`` or ``~/.cache/wheelhop``. A library is written to a
temporary file and renamed, so a concurrent or interrupted compilation never leaves a broken one.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import signal
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

from wheelhop.model.arguments import checked
from wheelhop.model.errors import CompilerError
from wheelhop.model.native import bound_to_parent, interruptible

CC_FLAGS = ("-shared", "-fPIC")

#: Optimisation level by the size of the generated C: gcc's time grows fast with -O2 on large
#: generated files (measured: 2.4 MB took 38 s at -O2, 24 s at -O1, 8 s at -O0).
OPTIMISATION = ((1 << 20, "-O2"), (8 << 20, "-O1"))
#: Generated code larger than this is not compiled: gcc would take minutes and gigabytes.
MAX_SOURCE_BYTES = 8 << 20
#: A compile that runs longer than this [s] is stopped (override: $WHEELHOP_COMPILE_TIMEOUT).
COMPILE_TIMEOUT = 180.0


@checked()
def cache_dir() -> Path:
    """Folder of the compiled libraries."""
    return Path(os.environ.get("WHEELHOP_CACHE", Path.home() / ".cache" / "wheelhop"))


@checked()
def library_key(functions: list[ca.Function], level: str | None = None) -> str:
    """SHA-256 of the Functions, the CasADi version and the compiler flags."""
    digest = hashlib.sha256()
    digest.update(ca.__version__.encode())
    digest.update(" ".join(CC_FLAGS).encode() + repr(OPTIMISATION if level is None else level).encode())
    for fn in functions:
        digest.update(fn.serialize().encode())
    return digest.hexdigest()


@checked()
def compile_functions(functions: list[ca.Function], label: str, level: str | None = None) -> dict[str, ca.Function]:
    """Compiled versions of ``functions`` (by name), from the cache or compiled now.

    Parameters
    ----------
    functions : list of casadi.Function
        Functions with distinct names; their derivatives are not compiled (the compiled path does
        not need them).
    label : str
        Prefix of the library's file name, for people looking into the cache.
    level : str, optional
        gcc's optimisation flag ("-O1", ...); default: by the generated code's size
        (:data:`OPTIMISATION`).

    Raises
    ------
    CompilerError
        If no C compiler is found or compilation fails.
    """
    compiler = shutil.which(os.environ.get("CC", "gcc")) or shutil.which("cc")
    label = re.sub(r"[^0-9A-Za-z]+", "_", label).strip("_")
    key = library_key(functions, level)
    folder = cache_dir()
    lib = folder / f"{label}_{key[:24]}.so"
    if not lib.exists():
        if compiler is None:
            raise CompilerError("the compiled path needs a C compiler (gcc or $CC); none was found")
        folder.mkdir(parents=True, exist_ok=True)
        remove_stale_builds(folder)
        with tempfile.TemporaryDirectory(dir=folder, prefix=f".build-{os.getpid()}-") as tmp:
            source = f"{label}_{key[:24]}.c"
            gen = ca.CodeGenerator(source, {"with_header": False})
            for fn in functions:
                gen.add(fn)
            interruptible(gen.generate, tmp + os.sep)
            size = (Path(tmp) / source).stat().st_size
            if size > MAX_SOURCE_BYTES:
                raise CompilerError(
                    f"the generated code is {size / 2**20:.1f} MB (more than {MAX_SOURCE_BYTES >> 20} MB): gcc would take minutes "
                    "and gigabytes; use the plain path"
                )
            if level is None:
                level = next(flag for limit, flag in OPTIMISATION if size <= limit) if size <= OPTIMISATION[-1][0] else "-O0"
            partial = Path(tmp) / "lib.so"
            run_compiler([compiler, level, *CC_FLAGS, str(Path(tmp) / source), "-o", str(partial), "-lm"], source)
            os.replace(partial, lib)
    return {fn.name(): ca.external(fn.name(), str(lib)) for fn in functions}


@checked()
def remove_stale_builds(folder: Path) -> None:
    """Remove the build folders of compiles whose process is gone (killed with SIGKILL, which
    leaves no chance to clean up); a folder of a live process, or one not named by this module,
    is left alone."""
    for build in folder.glob(".build-*-*"):
        pid = build.name.split("-")[1]
        if pid.isdigit() and not _alive(int(pid)):
            shutil.rmtree(build, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


@checked()
def run_compiler(command: list[str], source: str) -> None:
    """Run the compiler in its own process group, bounded in time; an interrupt, a termination or
    the timeout kills the whole group, and so does this process's end, however it ends
    (:func:`~wheelhop.model.native.bound_to_parent`): no orphaned compiler. The caller's temporary
    folder is then removed."""
    timeout = float(os.environ.get("WHEELHOP_COMPILE_TIMEOUT", COMPILE_TIMEOUT))
    proc = subprocess.Popen(bound_to_parent(command), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        _, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        _kill(proc)
        raise CompilerError(f"compiling {source} took more than {timeout:g} s; stopped (set WHEELHOP_COMPILE_TIMEOUT to allow more)") from None
    except BaseException:
        _kill(proc)
        raise
    if proc.returncode != 0:
        raise CompilerError(f"compiling {source} failed: {err.strip().splitlines()[-1] if err.strip() else proc.returncode}")


def _kill(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()
