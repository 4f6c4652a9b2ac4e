"""wheelhop.analysis: the studies (:mod:`wheelhop.analysis.studies`) and, apart from them, the
command line (:mod:`wheelhop.analysis.cli`)."""

from typing import Any

__all__ = ["__version__"]


def __getattr__(name: str) -> Any:
    """``__version__``, read when asked (importing this package stays light: the command line
    installs its signal handlers first thing)."""
    if name == "__version__":
        from wheelhop.model import __version__

        return __version__
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
