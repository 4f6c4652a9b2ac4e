"""What the controllers share: one constructor shape, the registry, sampling, saturation, the road
ahead, the linear model.

Every controller is built the same way, ``cls(case, *, cache=None)`` (a class may add keyword-only
options of its own after ``cache``), from a :class:`~wheelhop.ocp.case.ControlCase` resolved once,
and is registered by name in :data:`CONTROLLERS`:

.. code-block:: python

    from wheelhop.ocp.controllers.base import CONTROLLERS, SampledController

    @CONTROLLERS.register("bang-bang")
    class BangBang(SampledController):
        def force(self, t, x, state):
            return self.clip(-1e9 * x[self.model.A.shape[0] // 2])

:meth:`Controller.run` drives the case's road on the hybrid simulator (unilateral contact) and
returns the run with the controller's own figures (:meth:`Controller.report`). A controller that
times its steps puts ``stats["timings"] = {"prep": {...}, "feedback": {...}, "step": {...}}``
(each ``{"median", "p95", "max"}`` [s]) and ``stats["method"]`` in its :attr:`Controller.stats`;
the preview study reports them.

A sampled controller implements the simulator's :class:`~wheelhop.model.solvers.base.Actuator`
protocol: a force held between samples, computed from the state at each sample and limited to
+-u_max.
"""

from __future__ import annotations

import math
import types
from typing import Any

import numpy as np

from wheelhop.model.cache import Cache, default_cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.contact import ContactState
from wheelhop.model.registry import Registry
from wheelhop.model.solvers.result import SimulationResult
from wheelhop.model.solvers.simulate import simulate
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.linear_model import RelativeModel, relative_model
from wheelhop.ocp.settings import ControlLimits

#: The controllers, by the names ``wheelhop preview --controller`` takes: classes built as
#: ``cls(case, *, cache=None)``.
CONTROLLERS: Registry[Any] = Registry("controller", "controller")


def _samples(Ts: float, tmax: float) -> np.ndarray:
    return Ts * np.arange(1, int(math.floor(tmax / Ts * (1 + 1e-12))) + 1)


class Controller:
    """A controller of the active suspension on one case (see the module docstring).

    Parameters
    ----------
    case : ControlCase
        The problem, resolved once.
    cache : Cache, optional
        Where built models are kept (default :data:`wheelhop.model.cache.default_cache`).
    """

    name = "controller"
    #: Figures of the run (``"timings"``, ``"method"``: see the module docstring); none by default
    #: (read-only: a controller that keeps figures sets its own, or defines a property).
    stats: Any = types.MappingProxyType({})

    def __init__(self, case: ControlCase, *, cache: Cache | None = None) -> None:
        if not isinstance(case, ControlCase):
            raise ParameterError("case", type(case).__name__, "must be a ControlCase (ControlCase.build(params, ...))")
        self.case = case
        self.cache = default_cache if cache is None else cache

    @property
    def limits(self) -> ControlLimits:
        """The case's limits in force (resolved)."""
        return self.case.limits

    @classmethod
    def applies(cls, case: ControlCase) -> bool:
        """Whether it controls this case (default: the quarter car's, a case without a vehicle with
        axles; :mod:`wheelhop.ocp.controllers.axle_base` for those)."""
        return case.vehicle is None

    def actuator(self) -> Any:
        """What the simulator drives the car with: this controller (None: passive)."""
        return self

    def run(self) -> tuple[SimulationResult | None, dict[str, Any]]:
        """The case's road driven on the hybrid simulator (unilateral contact) with this
        controller; returns the run and :meth:`report`."""
        case = self.case
        result = simulate(case.params, case.scenario, structure=case.structure, contact="unilateral", actuator=self.actuator(), cache=self.cache)
        return result, self.report()

    def report(self) -> dict[str, Any]:
        """The controller's own figures, after a run (none by default)."""
        return {}


@CONTROLLERS.register("passive")
class Passive(Controller):
    """No actuator force: the passive car."""

    name = "passive"

    def actuator(self) -> None:
        return None


class SampledController(Controller):
    """Common parts: sampling at :meth:`sample_time`, saturation, the road under the wheel, the
    road-relative linear model (built once per controller)."""

    def __init__(self, case: ControlCase, *, cache: Cache | None = None) -> None:
        super().__init__(case, cache=cache)
        Ts = self.sample_time(case)
        if not Ts > 0:
            raise ParameterError("sample_time", Ts, "must be > 0 s")
        self.params = case.params
        self.scenario = case.scenario
        self.structure = case.structure
        self.Ts = Ts
        self.model: RelativeModel = relative_model(case.params, case.structure, case.static, self.cache)
        self.saturated = 0
        self._heights: dict[float, float] | None = None  # the road under the wheel at the samples, by time

    def sample_time(self, case: ControlCase) -> float:
        """The sample time [s]: ``sample_time`` of the settings (the output step for the
        continuous-time ones)."""
        return case.settings.sample_time

    def sample_times(self, tmax: float) -> np.ndarray:
        return _samples(self.Ts, tmax)

    def road_height(self, t: float | np.ndarray) -> np.ndarray:
        """Road height under the wheel [m]; at the samples (and t = 0) from one evaluation over them
        all, made on the first call (the same values: the profile evaluated elementwise)."""
        if np.ndim(t) == 0:
            if self._heights is None:
                times = np.concatenate([[0.0], self.sample_times(self.scenario.tmax)])
                self._heights = dict(zip(times.tolist(), self._profile_height(times).tolist()))
            h = self._heights.get(float(t))  # type: ignore[arg-type]
            if h is not None:
                return np.asarray(h)
        return self._profile_height(t)

    def _profile_height(self, t: float | np.ndarray) -> np.ndarray:
        return self.scenario.profile.height_at(self.scenario.V * np.asarray(t, dtype=float))

    def road_velocity(self, t: float | np.ndarray) -> np.ndarray:
        """Road velocity under the wheel [m/s], the right limit at a kink."""
        xi = self.scenario.V * np.asarray(t, dtype=float)
        return self.scenario.V * self.scenario.profile.slope_at(xi + 1e-9 * (1.0 + np.abs(xi)))

    def clip(self, u: float) -> float:
        u_max = self.limits.u_max
        if abs(u) > u_max:
            self.saturated += 1
        return float(np.clip(u, -u_max, u_max))

    def x_rel(self, t: float, x: np.ndarray) -> np.ndarray:
        return self.model.relative_state(x, float(self.road_height(t)))

    def force(self, t: float, x: np.ndarray, state: ContactState) -> float:
        raise NotImplementedError(f"{type(self).__name__} must define force(t, x, state)")
