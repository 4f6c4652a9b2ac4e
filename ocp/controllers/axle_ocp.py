"""The full-preview OCP of a vehicle with axles as a controller: solved once over the road, its
forces replayed open loop on the hybrid simulator (:func:`~wheelhop.ocp.optimal.axle_preview.solve_axle_preview`)."""

from __future__ import annotations

from typing import Any

from wheelhop.model.cache import Cache
from wheelhop.model.solvers.crossing_result import CrossingResult
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.axle_base import AxleController
from wheelhop.ocp.controllers.base import CONTROLLERS
from wheelhop.ocp.controllers.replay import run_preview
from wheelhop.ocp.optimal.axle_preview import AxlePreviewResult, solve_axle_preview


@CONTROLLERS.register("ocp-axles")
class AxleOCPReplay(AxleController):
    """The full-preview OCP of the vehicle with axles (hybrid where keeping contact is infeasible;
    ``hybrid`` as :func:`~wheelhop.ocp.optimal.axle_preview.solve_axle_preview` takes it), replayed;
    :attr:`preview` holds the solution after :meth:`run`."""

    name = "ocp-axles"

    def __init__(self, case: ControlCase, *, cache: Cache | None = None, hybrid: str = "auto") -> None:
        super().__init__(case, cache=cache)
        self.hybrid = hybrid
        self.preview: AxlePreviewResult | None = None

    def run(self) -> tuple[CrossingResult | None, dict[str, Any]]:  # type: ignore[override]
        """The OCP's replay and its figures; None and the least violation where the limits admit
        no solution."""
        return run_preview(self, lambda: solve_axle_preview(self.case, cache=self.cache, hybrid=self.hybrid))

    def report(self) -> dict[str, Any]:
        preview = self.preview
        if preview is None:
            return {}
        extra = {"status": "solved", "hybrid": preview.hybrid, "ocp_cost": preview.solution.cost, "max_violation": preview.solution.max_violation,
                 "solves": preview.solves, "replay_check": preview.check.as_dict()}  # fmt: skip
        if preview.keeping_contact is not None:
            extra["keeping_contact"] = f"infeasible: {preview.keeping_contact.message()}"
        return extra
