"""The full-preview OCP as a controller: solved once over the whole road, its force replayed open
loop on the hybrid simulator (:func:`~wheelhop.ocp.optimal.preview.solve_full_preview`)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache
from wheelhop.model.solvers.result import SimulationResult
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.base import CONTROLLERS, Controller
from wheelhop.ocp.optimal.discretisation import Discretisation
from wheelhop.ocp.optimal.preview import PreviewInfeasible, PreviewResult, solve_full_preview


@checked()
def run_preview(controller: Any, solve: Callable[[], Any]) -> tuple[Any, dict[str, Any]]:
    """Solve a full-preview OCP (``solve()``), keep its solution as ``controller.preview`` and
    return its replay and ``controller.report()``; None and the least violation where the limits
    admit no solution (:class:`~wheelhop.ocp.optimal.preview.PreviewInfeasible`)."""
    try:
        preview = solve()
    except PreviewInfeasible as exc:
        return None, {"status": "infeasible", "reason": str(exc), "least_violation": [r.as_dict() for r in exc.reports]}
    controller.preview = preview
    return preview.replay, controller.report()


@CONTROLLERS.register("ocp")
class OCPReplay(Controller):
    """The full-preview OCP (hybrid where keeping contact is infeasible), replayed; ``hybrid`` and
    ``discretisation`` as :func:`solve_full_preview` takes them. :attr:`preview` holds the
    solution after :meth:`run`."""

    name = "ocp"

    def __init__(self, case: ControlCase, *, cache: Cache | None = None, hybrid: str = "auto",
                 discretisation: Discretisation | None = None) -> None:  # fmt: skip
        super().__init__(case, cache=cache)
        self.hybrid = hybrid
        self.discretisation = discretisation
        self.preview: PreviewResult | None = None

    def run(self) -> tuple[SimulationResult | None, dict[str, Any]]:
        """The OCP's replay and its figures; None and the least violation where the limits admit
        no solution."""
        return run_preview(self, lambda: solve_full_preview(self.case, self.discretisation, self.hybrid, self.cache))

    def report(self) -> dict[str, Any]:
        preview = self.preview
        if preview is None:
            return {}
        extra = {
            "status": "solved",
            "hybrid": preview.hybrid,
            "multi_phase": preview.smooth_cost is not None,
            "ocp_cost": preview.solution.cost,
            "smooth_cost": preview.smooth_cost,
            "max_violation": preview.solution.max_violation,
            "solves": preview.solves,
            "replay_check": preview.check.as_dict(),
        }
        if preview.keeping_contact is not None:
            extra["keeping_contact"] = f"infeasible: {preview.keeping_contact.message()}"
        return extra
