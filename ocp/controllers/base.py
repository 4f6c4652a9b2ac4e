"""What the closed-loop controllers share: sampling, saturation, the road ahead, the linear model.

Each controller implements the simulator's :class:`~wheelhop.model.solvers.base.Actuator`
protocol: a force held between samples, computed from the state at each sample and limited to
+-u_max.
"""

from __future__ import annotations

import math

import numpy as np

from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.scenario import Scenario
from wheelhop.ocp.controllers.linear_model import RelativeModel, relative_model
from wheelhop.ocp.settings import ControlLimits


def _samples(Ts: float, tmax: float) -> np.ndarray:
    return Ts * np.arange(1, int(math.floor(tmax / Ts * (1 + 1e-12))) + 1)


class SampledController:
    """Common parts: sampling, saturation, the road under the wheel, the linear model."""

    name = "controller"

    def __init__(
        self, params: Parameters, scenario: Scenario | None, structure: Structure | None, limits: ControlLimits | None, Ts: float
    ) -> None:
        if not Ts > 0:
            raise ParameterError("sample_time", Ts, "must be > 0 s")
        self.params = params
        self.scenario = scenario or Scenario()
        self.structure = structure or Structure()
        self.structure.refuse_static_correction("the controllers")
        self.limits = (limits or ControlLimits()).resolved(params, self.scenario)
        self.Ts = Ts
        self.model: RelativeModel = relative_model(params, self.structure)
        self.saturated = 0

    def sample_times(self, tmax: float) -> np.ndarray:
        return _samples(self.Ts, tmax)

    def road_height(self, t: float | np.ndarray) -> np.ndarray:
        return self.scenario.profile.height_at(self.scenario.V * np.asarray(t, dtype=float))

    def road_velocity(self, t: float | np.ndarray) -> np.ndarray:
        """Road velocity under the wheel [m/s], the right limit at a kink."""
        xi = self.scenario.V * np.asarray(t, dtype=float)
        return self.scenario.V * self.scenario.profile.slope_at(xi + 1e-9 * (1.0 + np.abs(xi)))

    def clip(self, u: float) -> float:
        if abs(u) > self.limits.u_max:
            self.saturated += 1
        return float(np.clip(u, -self.limits.u_max, self.limits.u_max))

    def x_rel(self, t: float, x: np.ndarray) -> np.ndarray:
        return self.model.relative_state(x, float(self.road_height(t)))
