"""The ``wheelhop`` command line (:func:`main`)."""

from wheelhop.analysis.cli.main import main

__all__ = ["main"]
