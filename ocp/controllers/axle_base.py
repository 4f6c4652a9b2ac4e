"""What the controllers of a vehicle with axles share: the run on the rigid road, and the passive
baseline.

A controller of a case with a vehicle (``ControlCase.build(..., vehicle=...)``) drives the
vehicle on the case's road (the rigid road, or with N > 0 modes the paper's beam:
:func:`~wheelhop.ocp.optimal.axle_plant.axle_run`), through :func:`~wheelhop.model.solvers.crossing.simulate_crossing` with unilateral contact (each
tyre may lift off on its own); its actuator gives one force per axle, front first, between the body
and the axle, positive pushing them apart. It applies to such a case only (:meth:`applies`).
"""

from __future__ import annotations

from typing import Any

from wheelhop.model.cache import Cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.solvers.crossing import simulate_crossing
from wheelhop.model.solvers.crossing_result import CrossingResult
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.base import CONTROLLERS, Controller
from wheelhop.ocp.optimal.axle_plant import axle_run


class AxleController(Controller):
    """A controller of a vehicle with axles (see the module docstring)."""

    name = "axle controller"

    def __init__(self, case: ControlCase, *, cache: Cache | None = None) -> None:
        super().__init__(case, cache=cache)
        if case.vehicle is None:
            raise ParameterError("controller", self.name, "controls a vehicle with axles: build the case with vehicle=...")
        self.vehicle = case.vehicle

    @classmethod
    def applies(cls, case: ControlCase) -> bool:
        """Whether it controls this case: a case with a vehicle with axles."""
        return case.vehicle is not None

    def run(self) -> tuple[CrossingResult | None, dict[str, Any]]:  # type: ignore[override]
        """The case's road driven on the hybrid simulator with this controller's actuator."""
        case = self.case
        span, traffic, structure = axle_run(self.vehicle, case.scenario, case.params, case.structure)
        result = simulate_crossing(span, traffic, structure=structure, g=case.params.g, cache=self.cache, actuator=self.actuator())
        return result, self.report()


@CONTROLLERS.register("passive-axles")
class AxlePassive(AxleController):
    """No actuator force: the passive vehicle with axles."""

    name = "passive-axles"

    def actuator(self) -> None:
        return None
