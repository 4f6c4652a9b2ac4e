"""Atomic file writes: a reader never sees a half-written file, even if the writer is killed.

Files are written to a temporary file beside the target and renamed; they get the mode an
ordinary ``open()`` would give them (0666 less the umask), and an error names the requested path,
never the temporary one.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError


@checked()
def write_bytes_atomic(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    write_with_atomic(path, lambda tmp: Path(tmp).write_bytes(data))


@checked()
def write_text_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    write_bytes_atomic(path, text.encode("utf-8"))


@checked()
def write_with_atomic(path: str | os.PathLike[str], writer: Callable[[str], object], suffix: str = "") -> None:
    """Let ``writer(tmp_path)`` create the file at a temporary path, then rename it to ``path``.

    Parameters
    ----------
    path : path-like
        Final destination.
    writer : callable
        Called with the temporary path (a str); must write the complete file there.
    suffix : str
        Extension the temporary file must carry, for writers that insist on one (e.g. ``".npz"``).
    """
    path = Path(path)
    check_writable(path)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=f".tmp{suffix}")
        os.close(fd)
        writer(tmp)
        # mkstemp creates the file 0600; give it the mode an ordinary open() would.
        os.chmod(tmp, 0o666 & ~current_umask())
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        raise OSError(exc.errno, exc.strerror, str(path)) from None
    except BaseException:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        raise


@checked()
def current_umask() -> int:
    """The process's umask (read by setting it and setting it back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@checked()
def check_writable(path: str | os.PathLike[str]) -> None:
    """Raise ParameterError, before any work, if ``path`` cannot be an output file: a folder, or
    a parent that is a file."""
    path = Path(path)
    if path.is_dir():
        raise ParameterError("output file", str(path), "is a folder")
    _check_parents(path, "output file")


@checked()
def check_folder(path: str | os.PathLike[str]) -> None:
    """Raise ParameterError, before any work, if ``path`` cannot be an output folder: a file, or
    a parent that is a file or not writable."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ParameterError("output folder", str(path), "is a file, not a folder")
    _check_parents(path / "x", "output folder", shown=path)


def _check_parents(path: Path, what: str, shown: Path | None = None) -> None:
    """The nearest existing parent of ``path`` must be a writable folder."""
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ParameterError(what, str(shown or path), f"cannot be created: {parent} is a file, not a folder")
            if not os.access(parent, os.W_OK):
                raise ParameterError(what, str(shown or path), f"cannot be created: {parent} is not writable")
            break
