"""The event-locating solvers' base: settings of the common driver loop and a stepper.

A :class:`HybridSolver` gives :meth:`HybridSolver.stepper`, the object that advances the state;
the driver loop (:class:`~wheelhop.model.solvers.loop.HybridRun`) does the rest: chunks of output
steps, switch location, stops, outputs. A subclass defined anywhere (a user's module, a test)
runs through :func:`~wheelhop.model.solvers.simulate.simulate` as the built-in ones do.
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass
from typing import Any

from wheelhop.model.solvers.base import LoopSettings, Run, Stepper
from wheelhop.model.solvers.loop import HybridRun


@dataclass(frozen=True)
class HybridSolver(LoopSettings):
    """A solver that locates switches with the common driver loop (settings: :class:`LoopSettings`)."""

    @abstractmethod
    def stepper(self, run: Run) -> Stepper:
        """The stepper of this solver for the run's problem and output step (built once per
        problem and settings, kept in ``run.cache``)."""

    def integrate(self, run: Run) -> Any:
        return HybridRun(self.stepper(run), run, self).run()
