"""Limits, weights and settings of the active suspension's controllers and optimal control."""

from __future__ import annotations

from dataclasses import dataclass

from wheelhop.model.fields import NONNEGATIVE, Checked, quantity


@dataclass(frozen=True)
class ControlLimits(Checked):
    """Limits of the active suspension: actuator force, suspension travel and tyre force.

    The actuator force u acts between body and wheel in parallel with k1 and c1.
    """

    u_max: float = quantity(5000.0, "N", "largest |actuator force|")
    travel_max: float = quantity(0.10, "m", "largest |suspension travel| from the static state")
    Q_min: float = quantity(500.0, "N", "smallest tyre force that counts as keeping the wheel on the road", NONNEGATIVE)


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
    mpc_horizon: float = quantity(0.5, "s", "prediction horizon of the MPC")
    preview: float = quantity(0.5, "s", "road preview of the preview LQR", NONNEGATIVE)
    skyhook_zeta: float = quantity(0.7, "-", "skyhook damping ratio on the body mode, c_sky = 2 zeta sqrt(k1 m1)")
    contact_smoothing: float = quantity(20.0, "N", "final smoothing width of the contact force in the hybrid OCP")
