"""Exceptions raised by wheelhop.

Every error the package raises derives from :class:`WheelhopError`, so a caller (and the CLI) can
catch the package's own failures without catching programming errors.
"""

from __future__ import annotations


class WheelhopError(Exception):
    """Base class of every error raised by wheelhop."""


class WheelhopWarning(UserWarning):
    """A result was computed, but a condition of its method is not met (the message says which,
    what it does to the result, and what to change). The CLI prints each as one line on stderr
    and lists them in its JSON output under ``"warnings"``."""


class ParameterError(WheelhopError, ValueError):
    """A parameter, option or input value is out of its allowed range.

    Parameters
    ----------
    field : str
        Name of the offending field, e.g. ``"m1"`` or ``"--speed"``.
    value : object
        The value that was given, or None where there is no value to show (an unknown name).
    rule : str
        The rule it breaks, e.g. ``"must be > 0"``.
    """

    def __init__(self, field: str, value: object, rule: str) -> None:
        self.field = field
        self.value = value
        self.rule = rule
        super().__init__(f"{field}: {rule}" if value is None else f"{field} = {value!r}: {rule}")


class ProfileError(WheelhopError, ValueError):
    """A road profile is malformed or does not cover the run."""


class SolverError(WheelhopError, RuntimeError):
    """A numerical solver failed.

    Parameters
    ----------
    message : str
        What went wrong.
    t : float
        Simulation time at which it went wrong [s].
    mode : str
        Contact mode at that time (``"contact"`` or ``"flight"``).
    """

    def __init__(self, message: str, t: float, mode: str) -> None:
        self.t = t
        self.mode = mode
        super().__init__(f"{message} (at t = {t:.6f} s, mode {mode})")


class ChatteringError(SolverError):
    """The contact mode switched more often than the event budget allows (Zeno behaviour)."""


class InfeasibleError(WheelhopError, RuntimeError):
    """An optimal control problem has no solution that satisfies its constraints."""


class CompilerError(WheelhopError, RuntimeError):
    """No C compiler, the generated code did not compile, or a compile exceeded its budget."""
