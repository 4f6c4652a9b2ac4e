"""Mechanical energy of the vehicle-road system and the powers that change it.

With the beam's modal equations multiplied by (b L / 2) (the modal mass of a mode is
rho b h L / 2), the system's energy::

    E = 1/2 m1 u1'^2 + 1/2 m2 u2'^2 + 1/2 (rho b h L/2) sum T_k'^2               (kinetic)
      + 1/2 k1 (u1 - u2)^2 + 1/2 s k2 dz^2 + 1/2 (b L/2) sum H_k T_k^2             (elastic)
      - m1 g u1 - m2 g u2 - sum rho g b h (2 L / ((2k-1) pi)) T_k                   (gravity)

obeys, within a contact mode::

    dE/dt = - D + P_road + P_actuator + P_patch,

    D          = c1 (u1' - u2')^2 + s c2 dz'^2 + (b L/2) cS sum T_k'^2   (dissipated),
    P_road     = - Q dr_C/dt                                           (work of the road profile),
    P_actuator = - u (u1' - u2'),
    P_patch    = sum (b L/2) mu_k (k2 dz + c2 dz') T_k' - Q w_C'.

P_patch is zero only for a point load with the consistent load width: the tyre deflection is
measured at the patch centre (Eq. 9) while the beam is loaded over the patch (Eq. 22), and the
paper's load width b_L loads the beam b / b_L times harder than the tyre is loaded.
At a switch, E jumps by the tyre's stored energy 1/2 k2 dz^2 (lost at a lift-off with dz > 0).
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.physics.equations import QuarterCarModel


@checked()
def energy_terms(model: QuarterCarModel) -> dict[str, ca.SX]:
    """Symbolic E, D, P_road, P_actuator and P_patch of a model (J and W), in the model's symbols."""
    par = model.par
    m1, k1, c1, m2, k2, c2 = (par[k] for k in ("m1", "k1", "c1", "m2", "k2", "c2"))
    rho, b, h, L, g, cS = (par[k] for k in ("rho", "b", "h", "L", "g", "cS"))
    q, qd, s, N = model.q, model.qd, model.s, model.N
    T, Td = q[2:], qd[2:]
    modal = b * L / 2.0
    k = np.arange(1, N + 1)
    gravity_work = rho * g * b * h * 2.0 * L / ((2 * k - 1) * math.pi) if N else np.zeros(0)
    kinetic = 0.5 * m1 * qd[0] ** 2 + 0.5 * m2 * qd[1] ** 2 + 0.5 * rho * h * modal * ca.sumsqr(Td)
    beam_elastic = 0.5 * modal * ca.dot(model.H, T * T) if N else 0.0
    elastic = 0.5 * k1 * (q[0] - q[1]) ** 2 + 0.5 * s * k2 * model.dz**2 + beam_elastic
    potential = -m1 * g * q[0] - m2 * g * q[1] - (ca.dot(gravity_work, T) if N else 0.0)
    relative = qd[0] - qd[1]
    dissipation = c1 * relative**2 + s * c2 * model.dzd**2 + modal * cS * ca.sumsqr(Td)
    beam_power = modal * ca.dot(model.mu, Td) * model.Q_if_contact if N else ca.SX(0)
    return {
        "energy": kinetic + elastic + potential,
        "dissipation": dissipation,
        "road_power": -model.Q * model.rCd,
        "actuator_power": -model.u * relative,
        "patch_power": beam_power - model.Q * model.wCd,
    }
