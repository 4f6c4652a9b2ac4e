"""wheelhop.ocp: optimal control (:mod:`wheelhop.ocp.optimal`) and the closed-loop controllers
(:mod:`wheelhop.ocp.controllers`), built on :mod:`wheelhop.model`."""

from wheelhop.model import __version__

__all__ = ["__version__"]
