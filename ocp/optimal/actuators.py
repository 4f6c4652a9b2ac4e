"""Open-loop actuator inputs for the hybrid simulator (the :class:`~wheelhop.model.solvers.base.Actuator`
protocol): a force held constant between given instants, as an OCP's solution is."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.contact import ContactState


@dataclass(frozen=True)
class PiecewiseConstantForce:
    """``values[k]`` [N] from ``times[k]`` to ``times[k + 1]`` [s]; zero before ``times[0]`` and
    after ``end``. ``values`` (k,) is one force, (k, m) one force per actuator (a vehicle's axles)."""

    times: np.ndarray
    values: np.ndarray
    end: float

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=float)
        v = np.asarray(self.values, dtype=float)
        if t.ndim != 1 or v.ndim not in (1, 2) or t.size != v.shape[0] or t.size == 0:
            raise ParameterError("times", t.size, f"must be a vector as long as values ({v.shape[0] if v.ndim else 0})")
        if np.any(np.diff(t) <= 0) or not self.end > t[-1]:
            raise ParameterError("times", "not increasing", "must increase and end before 'end'")
        if not np.all(np.isfinite(v)):
            raise ParameterError("values", "non-finite", "must be finite forces [N]")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "values", v)

    def sample_times(self, tmax: float) -> np.ndarray:
        return np.append(self.times, self.end)

    def force(self, t: float, x: np.ndarray, state: ContactState) -> float | np.ndarray:
        if t < self.times[0] - 1e-12 or t >= self.end - 1e-12:
            return 0.0 if self.values.ndim == 1 else np.zeros(self.values.shape[1])
        k = int(np.searchsorted(self.times, t + 1e-12, side="right")) - 1
        return float(self.values[k]) if self.values.ndim == 1 else self.values[k].copy()
