"""wheelhop.analysis: the studies (:mod:`wheelhop.analysis.studies`) and, apart from them, the
command line (:mod:`wheelhop.analysis.cli`)."""

from wheelhop.model import __version__

__all__ = ["__version__"]
