"""The linear model in coordinates relative to the road, continuous and sampled, for the linear
controllers (LQR, preview LQR, MPC).

The linear model of :func:`~wheelhop.model.linearise.linearise` (its matrices,
:func:`~wheelhop.model.linearise.linear_matrices`: no python-control here) carries the road height z_r as a
state with a pole at zero: a constant road height only shifts the equilibrium (the car moves up
with the road, u1 and u2 fall by z_r, the beam is unchanged). In the coordinates
x_rel = (x - x0) + z_r [1, 1, 0, ...] that shift is removed, the model is asymptotically stable
and the road enters only through its velocity w:

    x_rel' = A x_rel + B_u u + B_w w,     y = C x_rel + D_u u + D_w w.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache
from wheelhop.model.errors import SolverError
from wheelhop.model.linearise import INPUTS, OUTPUTS, linear_matrices
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.statics import StaticState, static_state


@dataclass(frozen=True)
class RelativeModel:
    """x_rel' = A x_rel + B_u u + B_w w, y = C x_rel + D_u u + D_w w (outputs as in linearise)."""

    A: np.ndarray
    B_u: np.ndarray
    B_w: np.ndarray
    C: np.ndarray
    D_u: np.ndarray
    D_w: np.ndarray
    outputs: tuple[str, ...]
    shift: np.ndarray  # x_rel = x - x0 - z_r shift (the equilibrium moves by z_r shift)
    x0: np.ndarray

    def output(self, name: str) -> tuple[np.ndarray, float, float]:
        """(C row, D_u, D_w) of one output."""
        k = self.outputs.index(name)
        return self.C[k], float(self.D_u[k]), float(self.D_w[k])

    def relative_state(self, x: np.ndarray, road_height: float) -> np.ndarray:
        """x_rel from a state of the nonlinear model and the road height under the wheel [m]."""
        return np.asarray(x) - self.x0 - road_height * self.shift

    def sampled(self, Ts: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Zero-order-hold discretisation at Ts [s]: (Ad, Bd_u, Bd_w)."""
        n = self.A.shape[0]
        M = np.zeros((n + 2, n + 2))
        M[:n, :n] = self.A
        M[:n, n] = self.B_u
        M[:n, n + 1] = self.B_w
        E = scipy.linalg.expm(M * Ts)
        return E[:n, :n], E[:n, n], E[:n, n + 1]


@checked()
def relative_model(
    params: Parameters, structure: Structure | None = None, static: StaticState | None = None, cache: Cache | None = None
) -> RelativeModel:
    """The linear model about the static state in road-relative coordinates (``static``: that
    state, if already solved, as a :class:`~wheelhop.ocp.case.ControlCase` holds it)."""
    A, B, C, D, _ = linear_matrices(params, structure, cache=cache)
    n = A.shape[0] - 1
    shift = np.zeros(n)
    shift[:2] = -1.0  # road up by z: u1 and u2 (positive down) fall by z
    residual = A[:n, :n] @ shift + A[:n, n]
    if np.max(np.abs(residual)) > 1e-8 * np.max(np.abs(A)):
        raise SolverError("the road-height shift is not an equilibrium direction of the linear model", 0.0, "contact")
    iv, iu = INPUTS.index("road_velocity"), INPUTS.index("u")
    return RelativeModel(
        A=A[:n, :n],
        B_u=B[:n, iu],
        B_w=B[:n, iv] - shift,
        C=C[:, :n],
        D_u=D[:, iu],
        D_w=D[:, iv],
        outputs=OUTPUTS,
        shift=shift,
        x0=(static or static_state(params, structure)).x0,
    )
