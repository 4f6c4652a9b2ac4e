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
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

from wheelhop.model.errors import CompilerError

CC_FLAGS = ("-O2", "-shared", "-fPIC")


def cache_dir() -> Path:
    """Folder of the compiled libraries."""
    return Path(os.environ.get("WHEELHOP_CACHE", Path.home() / ".cache" / "wheelhop"))


def library_key(functions: list[ca.Function]) -> str:
    """SHA-256 of the Functions, the CasADi version and the compiler flags."""
    digest = hashlib.sha256()
    digest.update(ca.__version__.encode())
    digest.update(" ".join(CC_FLAGS).encode())
    for fn in functions:
        digest.update(fn.serialize().encode())
    return digest.hexdigest()


def compile_functions(functions: list[ca.Function], label: str) -> dict[str, ca.Function]:
    """Compiled versions of ``functions`` (by name), from the cache or compiled now.

    Parameters
    ----------
    functions : list of casadi.Function
        Functions with distinct names; their derivatives are not compiled (the compiled path does
        not need them).
    label : str
        Prefix of the library's file name, for people looking into the cache.

    Raises
    ------
    CompilerError
        If no C compiler is found or compilation fails.
    """
    compiler = shutil.which(os.environ.get("CC", "gcc")) or shutil.which("cc")
    key = library_key(functions)
    folder = cache_dir()
    lib = folder / f"{label}_{key[:24]}.so"
    if not lib.exists():
        if compiler is None:
            raise CompilerError("the compiled path needs a C compiler (gcc or $CC); none was found")
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=folder) as tmp:
            source = f"{label}_{key[:24]}.c"
            gen = ca.CodeGenerator(source, {"with_header": False})
            for fn in functions:
                gen.add(fn)
            gen.generate(tmp + os.sep)
            partial = Path(tmp) / "lib.so"
            done = subprocess.run([compiler, *CC_FLAGS, str(Path(tmp) / source), "-o", str(partial), "-lm"], capture_output=True, text=True)
            if done.returncode != 0:
                raise CompilerError(f"compiling {source} failed: {done.stderr.strip().splitlines()[-1] if done.stderr else done.returncode}")
            os.replace(partial, lib)
    return {fn.name(): ca.external(fn.name(), str(lib)) for fn in functions}
