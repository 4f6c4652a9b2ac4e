"""Nonlinear model-predictive control on the simulator's own symbolic problem, by the real-time
iteration.

:class:`NMPC` is the active-suspension controller: the plant is the simulator's problem
(:class:`~wheelhop.ocp.optimal.plant.Plant`, contact law "bonded": the patch-length nonlinearity
and the beam modes included), the road is previewed over the horizon (the plant's dynamics carry
the road at absolute time), multiple shooting with RK4, the OCP's cost, and the LQR cost-to-go of
the linear road-relative model as terminal cost. The force is hard-bounded; the travel and
Q >= Q_min are soft (exact L1 penalty plus a quadratic term), so that a sample never fails, and
how much and how often they were relaxed is recorded.

Each sample is one Gauss-Newton SQP iteration (:class:`~wheelhop.ocp.structured.rti.RecedingHorizon`):
the compiled stage linearisation mapped over the horizon before the measurement (preparation), one
structured HPIPM QP after it (feedback); ``ControllerSettings.nmpc_iterations > 1`` runs more SQP
iterations per sample. :attr:`NMPC.stats` reports the method and the phases' CPU times.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np
import scipy.linalg

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.contact import ContactState
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.base import CONTROLLERS, SampledController
from wheelhop.ocp.controllers.baselines import output_cost
from wheelhop.ocp.optimal.discretisation import MultipleShooting
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.optimal.problem import build_problem
from wheelhop.ocp.settings import ControlWeights
from wheelhop.ocp.structured.rti import HorizonStats, RecedingHorizon

__all__ = ["NMPC", "HorizonStats", "RecedingHorizon", "SOFT_PENALTY", "plant_spectral_radius"]


#: Penalties of the soft constraints (L1, quadratic) on the violation in units of the limit.
SOFT_PENALTY = (1e3, 1e4)


@CONTROLLERS.register("nmpc")
class NMPC(SampledController):
    """Nonlinear MPC with road preview on the simulator's problem (see the module docstring).

    Parameters
    ----------
    case : ControlCase
        Vehicle, road, speed, the controller's model (structure), limits (force hard; travel and
        tyre force soft), weights (the OCP's) and settings (sample time, ``nmpc_horizon``,
        ``nmpc_iterations``).
    cache : Cache, optional
        Where built models are kept (default :data:`wheelhop.model.cache.default_cache`).
    compiled : bool or None
        Compile the stage Functions (cached on disk, built once per structure); ``None`` (default):
        the case's ``compiled`` where it is True, else where a C compiler exists (otherwise the
        plain path, with a warning).
    x_scale : array, optional
        State scaling of the NLP (see :class:`OptimalControl`).
    """

    name = "nmpc"

    def __init__(self, case: ControlCase, *, cache: Cache | None = None, compiled: bool | None = None, x_scale: np.ndarray | None = None) -> None:
        super().__init__(case, cache=cache)
        settings, weights = case.settings, case.weights
        compiled = (case.compiled or None) if compiled is None else compiled
        limits = self.limits
        steps = int(round(settings.nmpc_horizon / self.Ts))
        if steps < 1:
            raise ParameterError("nmpc_horizon", settings.nmpc_horizon, f"must be at least one sample ({self.Ts} s)")
        plant = Plant(case.params, case.scenario, case.structure, "bonded", self.cache, case.static)
        self.plant = plant
        grid = self.Ts * np.arange(steps + 1)
        ocp = build_problem(plant, grid, limits, weights, keep_contact=True, soft=SOFT_PENALTY, terminal=self._cost_to_go(plant, weights),
                            p=plant.q, x_scale=x_scale)  # fmt: skip
        substeps = max(2, int(np.ceil(self.Ts * plant_spectral_radius(self) / 1.5)))
        self.horizon = RecedingHorizon(ocp, MultipleShooting(substeps), settings.nmpc_iterations, compiled)
        self.substeps = substeps

    @property
    def stats(self) -> dict[str, Any]:
        """The method ("rti" or "sqp"), its iterations per sample, the phases' times
        ``{"prep", "feedback", "step"}`` each {"median", "p95", "max"} [s] in CPU time
        (``time.process_time``; ``"wall"`` the same in wall time), whether the stage Functions are
        compiled, and the soft constraints' relaxation."""
        h = self.horizon
        return {"method": h.method, "iterations_per_sample": h.iterations, "clock": "process_time", "timings": h.stats.timings("cpu"),
                "wall": h.stats.timings("wall"), "compiled": h.problem.compiled, **h.stats.summary()}  # fmt: skip

    def _cost_to_go(self, plant: Plant, weights: ControlWeights) -> ca.Function:
        """(x - x_ref(t))' P (x - x_ref(t)): the discrete LQR cost-to-go of the road-relative linear
        model at the sample time, about the static state moved with the road height z_r(t)."""
        m = self.model
        Ad, Bu, _ = m.sampled(self.Ts)
        Cz, Dz, _ = output_cost(m, weights)
        P = scipy.linalg.solve_discrete_are(Ad, Bu[:, None], Cz.T @ Cz * self.Ts, np.array([[(Dz @ Dz + weights.w_u) * self.Ts]]),
                                            s=(Cz.T @ Dz)[:, None] * self.Ts)  # fmt: skip
        x, t, q = ca.SX.sym("x", plant.nx), ca.SX.sym("t"), ca.SX.sym("q", plant.q.size)
        x_rel = x - ca.DM(m.x0) - plant.road_height(t, q) * ca.DM(m.shift)
        return ca.Function("cost_to_go", [x, t, q], [ca.bilin(ca.DM(P), x_rel, x_rel)])

    def force(self, t: float, x: np.ndarray, state: ContactState) -> float:
        return self.clip(float(self.horizon.step(x, t)[0]))

    def report(self) -> dict[str, Any]:
        """The horizon's statistics (steps, times, soft constraints' relaxation)."""
        return {"nmpc": self.horizon.stats.summary()}


@checked()
def plant_spectral_radius(controller: SampledController) -> float:
    """The fastest |eigenvalue| of the controller's linear model [1/s]: RK4 substeps keep
    h |lambda| <= 1.5 (RK4 is stable to 2.78)."""
    return float(np.max(np.abs(np.linalg.eigvals(controller.model.A))))
