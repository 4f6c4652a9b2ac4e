"""Limits, weights and settings of the active suspension's controllers and optimal control."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import NONNEGATIVE, Checked, integer, quantity
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.scenario import Scenario

#: The least travel limit a derived default gives [m].
MIN_DERIVED_TRAVEL = 0.05


@dataclass(frozen=True)
class ControlLimits(Checked):
    """Limits of the active suspension: actuator force, suspension travel and tyre force.

    The actuator force u acts between body and wheel in parallel with k1 and c1. Left unset, the
    force and travel limits are derived from the vehicle and the road (:meth:`resolved`): an
    actuator force of m1 g (14.7 kN for the paper's car: the force-to-mass ratio of a production
    active suspension, which can carry the body's weight), and a travel equal to the largest
    height the road rises to or falls to over the run (the bump's h_E = 0.15 m: enough to take the
    bump with the body held level), at least 5 cm. :data:`TIGHT_LIMITS` are the old 5 kN / 0.10 m.
    """

    u_max: float | None = quantity(None, "N", "largest |actuator force| (default: m1 g)", optional=True)
    travel_max: float | None = quantity(
        None, "m", "largest |suspension travel| from the static state (default: the road's largest height, >= 5 cm)", optional=True
    )
    Q_min: float = quantity(500.0, "N", "smallest tyre force that counts as keeping the wheel on the road", NONNEGATIVE)

    @checked()
    def resolved(self, params: Parameters, scenario: Scenario) -> ControlLimits:
        """These limits with the unset ones derived from the vehicle and the road (the road sampled
        by :func:`road_travel`). :class:`~wheelhop.ocp.case.ControlCase` calls it once per case."""
        u_max = self.u_max if self.u_max is not None else params.vehicle.m1 * params.g
        travel = self.travel_max if self.travel_max is not None else road_travel(scenario)
        return dataclasses.replace(self, u_max=u_max, travel_max=travel)


@checked()
def road_travel(scenario: Scenario) -> float:
    """The largest |height| [m] of the scenario's road over the run (sampled every millimetre and
    rounded up to 0.1 mm), at least :data:`MIN_DERIVED_TRAVEL`."""
    xi = np.linspace(0.0, scenario.distance, max(2, int(scenario.distance / 1e-3) + 1))
    peak = float(np.max(np.abs(scenario.profile.height_at(xi))))
    return max(float(np.ceil(peak * 1e4 - 1e-6) / 1e4), MIN_DERIVED_TRAVEL)


@dataclass(frozen=True)
class AxleLimits:
    """The limits in force at each actuated axle, front first (a vehicle with axles; the quarter car
    is the one-axle case, :meth:`of`): the force bound u_max [N], the travel limit travel_max [m]
    (from the static travel) and the tyre-force floor Q_min [N] of each axle."""

    u_max: tuple[float, ...]
    travel_max: tuple[float, ...]
    Q_min: tuple[float, ...]

    def __post_init__(self) -> None:
        n = len(self.u_max)
        if n == 0 or len(self.travel_max) != n or len(self.Q_min) != n:
            raise ParameterError("limits", (len(self.u_max), len(self.travel_max), len(self.Q_min)), "must give each axle's three limits")
        for name in ("u_max", "travel_max", "Q_min"):
            values = tuple(float(v) for v in getattr(self, name))
            if not all(np.isfinite(v) and v >= 0.0 for v in values) or (name != "Q_min" and not all(v > 0.0 for v in values)):
                raise ParameterError(name, values, "must be finite, > 0 (Q_min >= 0)")
            object.__setattr__(self, name, values)

    @classmethod
    @checked()
    def of(cls, limits: ControlLimits, n: int = 1) -> AxleLimits:
        """The same resolved ``limits`` at each of ``n`` axles."""
        if limits.u_max is None or limits.travel_max is None:
            raise ParameterError("limits", limits, "must be resolved (ControlLimits.resolved)")
        return cls((float(limits.u_max),) * n, (float(limits.travel_max),) * n, (float(limits.Q_min),) * n)

    @property
    def n(self) -> int:
        """The number of axles."""
        return len(self.u_max)


@checked()
def axle_limits(configured: ControlLimits, sprung_loads: np.ndarray, scenario: Scenario) -> AxleLimits:
    """The limits at each axle of a vehicle with axles: u_max as configured or, unset, the body's
    static load on that axle's suspension (``sprung_loads`` [N]: the analogue of the quarter car's
    m1 g); travel_max as configured or :func:`road_travel`; Q_min as configured."""
    loads = np.asarray(sprung_loads, dtype=float).ravel()
    u_max = (float(configured.u_max),) * loads.size if configured.u_max is not None else tuple(float(v) for v in loads)
    travel = configured.travel_max if configured.travel_max is not None else road_travel(scenario)
    return AxleLimits(u_max, (float(travel),) * loads.size, (float(configured.Q_min),) * loads.size)


#: The limits of the first version (5 kN, 0.10 m): the paper's bump cannot be crossed in contact.
TIGHT_LIMITS = ControlLimits(u_max=5000.0, travel_max=0.10)


@dataclass(frozen=True)
class ControlWeights(Checked):
    """Weights of the control objective J = integral(acc^2 + w_u u^2 + w_Q (Q - Q0)^2) dt
    + w_T (E(x_end) - E(x0)) (E the mechanical energy of wheelhop.model.physics.energy)."""

    w_u: float = quantity(1e-8, "(m/s^2)^2/N^2", "weight of the actuator force", NONNEGATIVE)
    w_Q: float = quantity(1e-9, "(m/s^2)^2/N^2", "weight of the tyre-load variation", NONNEGATIVE)
    w_T: float = quantity(0.1, "(m/s^2)^2 s/J", "weight of the energy left at the end of the horizon", NONNEGATIVE)


@dataclass(frozen=True)
class ControllerSettings(Checked):
    """Settings of the preview OCP, the MPC and the baseline controllers."""

    ocp_dt: float = quantity(0.005, "s", "interval of the full-preview OCP")
    ocp_lead: float = quantity(0.5, "s", "time before the bump at which the OCP horizon starts")
    ocp_horizon: float = quantity(1.5, "s", "length of the OCP horizon")
    sample_time: float = quantity(0.01, "s", "sample time of the discrete controllers (LQR, preview LQR, MPC)")
    mpc_horizon: float = quantity(0.5, "s", "prediction horizon of the linear MPC")
    nmpc_horizon: float = quantity(0.6, "s", "prediction horizon of the NMPC")
    nmpc_iterations: int = integer(1, "SQP iterations of the NMPC per sample (1: the real-time iteration)", minimum=1)
    preview: float = quantity(0.5, "s", "road preview of the preview LQR", NONNEGATIVE)
    skyhook_zeta: float = quantity(0.7, "-", "skyhook damping ratio on the body mode, c_sky = 2 zeta sqrt(k1 m1)")
    contact_smoothing: float = quantity(20.0, "N", "final smoothing width of the contact force in the hybrid OCP")
