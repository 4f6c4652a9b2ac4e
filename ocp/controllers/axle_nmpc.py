"""Nonlinear MPC of a vehicle with axles on the rigid road, by the real-time iteration.

The quarter car's NMPC (:mod:`wheelhop.ocp.controllers.nmpc`) on the
:class:`~wheelhop.ocp.optimal.axle_plant.AxlePlant`: the problem of
:func:`~wheelhop.ocp.optimal.problem.build_problem` over ``nmpc_horizon`` (each axle's force hard
bounded, its travel and Q_i >= Q_min,i soft), the road previewed under every axle over the horizon
(the plant carries the road at absolute time, each axle d_i / V behind the front), and as terminal
cost the discrete LQR cost-to-go of the linear road-relative model of
:mod:`wheelhop.ocp.controllers.preview_lqr` about the static state moved with the ground,
y0 + S g(t). Each sample is one Gauss-Newton SQP iteration
(:class:`~wheelhop.ocp.structured.rti.RecedingHorizon`).
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np
import scipy.linalg

from wheelhop.model.cache import Cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.contact import ContactState
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.axle_base import AxleController
from wheelhop.ocp.controllers.base import CONTROLLERS, _samples
from wheelhop.ocp.controllers.nmpc import SOFT_PENALTY
from wheelhop.ocp.controllers.preview_lqr import AxleLinearModel, axle_linear_model
from wheelhop.ocp.optimal.axle_plant import AxlePlant
from wheelhop.ocp.optimal.discretisation import MultipleShooting
from wheelhop.ocp.optimal.problem import build_problem
from wheelhop.ocp.settings import ControlWeights
from wheelhop.ocp.structured.rti import RecedingHorizon


@CONTROLLERS.register("nmpc-axles")
class AxleNMPC(AxleController):
    """Nonlinear MPC of a vehicle with axles (module docstring), sampled at ``sample_time``;
    ``compiled`` as for :class:`~wheelhop.ocp.controllers.nmpc.NMPC`."""

    name = "nmpc-axles"

    def __init__(self, case: ControlCase, *, cache: Cache | None = None, compiled: bool | None = None) -> None:
        super().__init__(case, cache=cache)
        settings, weights = case.settings, case.weights
        self.Ts = settings.sample_time
        steps = int(round(settings.nmpc_horizon / self.Ts))
        if steps < 1:
            raise ParameterError("nmpc_horizon", settings.nmpc_horizon, f"must be at least one sample ({self.Ts} s)")
        self.plant = AxlePlant(self.vehicle, case.scenario, "bonded", self.cache, case.params.g, case.params, case.structure)
        self.model = axle_linear_model(self.vehicle, weights)
        grid = self.Ts * np.arange(steps + 1)
        ocp = build_problem(self.plant, grid, case.axles, weights, keep_contact=True, soft=SOFT_PENALTY,  # type: ignore[arg-type]
                            terminal=self._cost_to_go(self.plant, self.model, weights), p=self.plant.q)  # fmt: skip
        substeps = max(2, int(np.ceil(self.Ts * float(np.max(np.abs(np.linalg.eigvals(self.model.A)))) / 1.5)))
        self.horizon = RecedingHorizon(
            ocp, MultipleShooting(substeps), settings.nmpc_iterations, (case.compiled or None) if compiled is None else compiled
        )
        self.u_max = np.array(case.axles.u_max)  # type: ignore[union-attr]

    def _cost_to_go(self, plant: AxlePlant, m: AxleLinearModel, weights: ControlWeights) -> ca.Function:
        """(x - x_ref(t))' P (x - x_ref(t)), P of the discrete LQR of the road-relative model at the
        sample time, x_ref the static state moved with the ground under the axles."""
        Ad, Bu, _ = m.sampled(self.Ts)
        n = Bu.shape[1]
        P = scipy.linalg.solve_discrete_are(
            Ad, Bu, m.Cz.T @ m.Cz * self.Ts, (m.Dz.T @ m.Dz + weights.w_u * np.eye(n)) * self.Ts, s=m.Cz.T @ m.Dz * self.Ts
        )
        x, t, q = ca.SX.sym("x", plant.nx), ca.SX.sym("t"), ca.SX.sym("q", plant.q.size)
        dof, v = m.S.shape[0], plant.offset
        shift = ca.vertcat(ca.mtimes(ca.DM(m.S), plant.ground(t, q)), ca.DM.zeros(dof))
        x_rel = x[v:] - ca.DM(plant.x0[v:]) - shift  # the vehicle's states (the rigid road's model)
        return ca.Function("cost_to_go", [x, t, q], [ca.bilin(ca.DM(P), x_rel, x_rel)])

    def sample_times(self, tmax: float) -> np.ndarray:
        return _samples(self.Ts, tmax)

    @property
    def stats(self) -> dict[str, Any]:
        """The method, and the phases' CPU times (as the quarter car's NMPC)."""
        h = self.horizon
        return {"method": h.method, "iterations_per_sample": h.iterations, "clock": "process_time", "timings": h.stats.timings("cpu"),
                "wall": h.stats.timings("wall"), "compiled": h.problem.compiled, **h.stats.summary()}  # fmt: skip

    def force(self, t: float, x: np.ndarray, state: ContactState) -> np.ndarray:
        u = np.asarray(self.horizon.step(np.asarray(x)[-self.plant.nx :], t), dtype=float)
        return np.clip(u, -self.u_max, self.u_max)

    def report(self) -> dict[str, Any]:
        return {"nmpc": self.horizon.stats.summary()}
