"""Static equilibrium of the vehicle-road system: Eqs. (35)-(37) of section 3.4.

At rest the tyre carries the whole weight, so its deflection is exactly dz0 = (m1 + m2) g / k2.
That fixes the patch length d_C^0 (Eq. 35), hence I_0^0, I_k^0 and mu_k^0, after which Eq. (36)
is linear: q0 = K0^-1 F0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.equations import QuarterCarModel, Structure, beam_deflection, build_model, mode_signs
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.pressure import patch_length


@dataclass(frozen=True)
class StaticState:
    """The static state of section 3.4 (all lengths in m, forces in N).

    Attributes
    ----------
    q0 : ndarray, shape (N+2,)
        Static generalised coordinates [u1, u2, T_1..T_N] (Eq. 36).
    dz0, dC0 : float
        Static tyre deflection and patch length (Eq. 35).
    I0 : float
        I_0 at d_C^0 [m].
    Ik : ndarray, shape (N,)
        I_k at d_C^0 [m] (Eq. 22).
    wC0 : float
        Static beam deflection under the patch centre (with the static correction, the modes
        above N included).
    Q0 : float
        Static tyre force, (m1 + m2) g.
    K0 : ndarray, shape (N+2, N+2)
        Stiffness matrix at the static state.
    F0 : ndarray, shape (N+2,)
        Load vector at the static state (r_C = 0).
    L : float
        Beam length, for :meth:`w0`.
    w_r0 : float or None
        With ``truncation = "static"``: the static deflection of the modes above N under the patch
        centre, g_r + rho_N(d_C^0) Q0 [m] (u1 and u2 are lower by it); None otherwise.
    """

    q0: np.ndarray
    dz0: float
    dC0: float
    I0: float
    Ik: np.ndarray
    wC0: float
    Q0: float
    K0: np.ndarray
    F0: np.ndarray
    L: float
    w_r0: float | None = None

    @property
    def x0(self) -> np.ndarray:
        """First-order initial state [q0; 0], and w_r0 with the static correction."""
        rest = [] if self.w_r0 is None else [self.w_r0]
        return np.concatenate([self.q0, np.zeros_like(self.q0), rest])

    @property
    def T0(self) -> np.ndarray:
        """Static modal amplitudes T_l^0 [m]."""
        return self.q0[2:]

    @checked()
    def w0(self, x: np.ndarray) -> np.ndarray:
        """Static beam shape w0(x) of Eq. (37) [m] at positions ``x`` [m]."""
        return beam_deflection(self.T0, x, self.L)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary: u1, u2, T, dz0, dC0, wC0, I0, Ik, Q0 (m and N)."""
        return {
            "u1": float(self.q0[0]),
            "u2": float(self.q0[1]),
            "T": [float(v) for v in self.T0],
            "dz0": self.dz0,
            "dC0": self.dC0,
            "wC0": self.wC0,
            "I0": self.I0,
            "Ik": [float(v) for v in self.Ik],
            "Q0": self.Q0,
        }


@checked()
def static_state(params: Parameters, structure: Structure | QuarterCarModel | None = None) -> StaticState:
    """Solve Eqs. (35)-(37) for a parameter set.

    Parameters
    ----------
    params : Parameters
        Physical parameters.
    structure : Structure or QuarterCarModel, optional
        Number of beam modes, pressure law and load width (default :class:`Structure`), or a
        model already built for them.

    Returns
    -------
    StaticState
    """
    if not isinstance(params, Parameters):
        raise ParameterError("params", type(params).__name__, "must be a Parameters")
    model = structure if isinstance(structure, QuarterCarModel) else build_model(structure)
    p = model.parameter_vector(params)
    v = params.vehicle
    dz0 = params.static_deflection
    dC0 = float(patch_length(dz0, v.r0))
    # K and F depend on q only through the tyre deflection, known exactly at rest: evaluate them at
    # any q with that deflection.
    probe = np.zeros(model.n)
    probe[1] = dz0
    K0 = np.array(model.matrices["K"](probe, 1.0, 0.0, p))
    F0 = np.array(model.matrices["F"](probe, 1.0, 0.0, 0.0, 0.0, p)).ravel()
    q0 = np.linalg.solve(K0, F0)
    law = model.pressure
    I0 = float(law.I0(dC0))
    Ik = np.array([float(law.Ik(k, dC0, params.road.L)) for k in range(1, model.N + 1)])
    w_r0 = None
    if model.static_correction:  # the modes above N deflect too; the tyre's deflection is the same
        g_r, rho = model.residual(probe, 0.0, 0.0, p)  # at the static patch length (dz = dz0 at the probe)
        w_r0 = float(g_r + rho * (v.m1 + v.m2) * params.g)
        q0[:2] += w_r0
    wC0 = float(mode_signs(model.N) @ q0[2:]) + (w_r0 or 0.0)
    return StaticState(
        q0=q0,
        dz0=dz0,
        dC0=dC0,
        I0=I0,
        Ik=Ik,
        wC0=wC0,
        Q0=(v.m1 + v.m2) * params.g,
        K0=K0,
        F0=F0,
        L=params.road.L,
        w_r0=w_r0,
    )
