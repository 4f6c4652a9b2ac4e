"""Linear analysis of a vehicle with axles on a rigid road: its modes with labels and the
frequency responses from the road's height to the body's accelerations and the tyre forces, with
the wheelbase delay exact, and the random-road RMS with the axles' correlated inputs.

With the road's height H(omega) under the front axle, axle i meets it d_i / V later (d_i its
distance behind the front axle): its input is H e^{-j omega d_i / V}, exactly (no Pade
approximation). From M x'' + C x' + K x = F (every tyre in contact,
:meth:`~wheelhop.model.physics.axles.BodiesOnAxles.symbolic_matrices`; the ground under axle i,
down positive, is -height):

    (K - omega^2 M + j omega C) X = -(k_t,i + j omega c_t,i) e^{-j omega d_i / V} at the axles' rows,

per unit height. Accelerations are down positive (as everywhere in wheelhop), the pitch nose down,
the dynamic tyre force R_i = (k_t,i + j omega c_t,i)(X_u,i + e^{-j omega d_i / V}).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wheelhop.model.arguments import FREQUENCIES, checked, integer_in, real
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.axles import BodiesOnAxles
from wheelhop.model.scenario import SPEED


@dataclass(frozen=True)
class AxleResponse:
    """Frequency responses per unit road height at the frequencies ``f`` [Hz].

    Attributes
    ----------
    f : (n,) [Hz]; X : (n, dof) the coordinates [m/m, rad/m]; body_acc : (n,) the first body's
    centre of gravity [m/s^2 / m]; pitch_acc : (n,) [rad/s^2 / m]; Q : (n, axles) the dynamic tyre
    forces [N/m]; delays : (axles,) d_i / V [s].
    """

    f: np.ndarray
    X: np.ndarray
    body_acc: np.ndarray
    pitch_acc: np.ndarray
    Q: np.ndarray
    delays: np.ndarray

    def point_acc(self, x: float) -> np.ndarray:
        """The first body's acceleration at ``x`` from its centre of gravity (forward positive)
        [m/s^2 / m]: -omega^2 (X_z + x X_theta)."""
        w = 2.0 * math.pi * self.f
        return -(w**2) * (self.X[:, 0] + x * self.X[:, 1])


@checked(f=FREQUENCIES, V=SPEED)
def frequency_response(vehicle: BodiesOnAxles, f: np.ndarray, V: float) -> AxleResponse:
    """The responses of ``vehicle`` at speed ``V`` [m/s] (see the module docstring)."""
    if not isinstance(vehicle, BodiesOnAxles):
        raise ParameterError("vehicle", type(vehicle).__name__, "must be a vehicle with axles")
    if not (isinstance(V, (int, float)) and V > 0.0):
        raise ParameterError("V", V, "must be > 0")
    f = np.atleast_1d(np.asarray(f, dtype=float))
    M, C, K = vehicle.matrices()
    axles = vehicle.all_axles()
    n, dof = len(axles), M.shape[0]
    nq = dof - n
    delays = np.array(vehicle.offsets()) / V
    kt, ct = np.array([a.k_tyre for a in axles]), np.array([a.c_tyre for a in axles])
    X = np.zeros((f.size, dof), dtype=complex)
    Q = np.zeros((f.size, n), dtype=complex)
    for k, fk in enumerate(f):
        w = 2.0 * math.pi * fk
        delay = np.exp(-1j * w * delays)
        tyre = kt + 1j * w * ct
        rhs = np.zeros(dof, dtype=complex)
        rhs[nq:] = -tyre * delay
        X[k] = np.linalg.solve(K - w**2 * M + 1j * w * C, rhs)
        Q[k] = tyre * (X[k, nq:] + delay)
    w2 = (2.0 * math.pi * f) ** 2
    return AxleResponse(f=f, X=X, body_acc=-w2 * X[:, 0], pitch_acc=-w2 * X[:, 1], Q=Q, delays=delays)


@checked()
def modes(vehicle: BodiesOnAxles) -> list[tuple[float, str]]:
    """The undamped modes on a rigid road, lowest first: (frequency [Hz], label), labelled by the
    coordinate with the largest share of the mode's kinetic energy (``bounce``, ``pitch``,
    ``trailer pitch``, ``axle i hop``)."""
    M, _, K = vehicle.matrices()
    n = vehicle.n_axles
    names = ["bounce", "pitch", "trailer pitch"][: M.shape[0] - n] + [f"axle {i + 1} hop" for i in range(n)]
    w2, vectors = np.linalg.eig(np.linalg.solve(M, K))
    out = []
    for lam, v in zip(w2.real, vectors.T.real):
        share = v * (M @ v)
        out.append((math.sqrt(max(lam, 0.0)) / (2.0 * math.pi), names[int(np.argmax(np.abs(share)))]))
    return sorted(out)


@checked(V=SPEED, Gd0=real("> 0", "m^3"), f_min=real("> 0", "Hz"), f_max=real("> 0", "Hz"), points=integer_in(2))
def random_road_rms(vehicle: BodiesOnAxles, V: float, Gd0: float, f_min: float = 0.5, f_max: float = 30.0, points: int = 4000) -> dict[str, float]:
    """RMS body acceleration [m/s^2], pitch acceleration [rad/s^2] and dynamic tyre forces [N] on
    an ISO 8608 road Gd(n) = Gd0 (n / 0.1)^-2 [m^3] (Gd0 at n0 = 0.1 cycle/m) between f_min and
    f_max [Hz], with the axles' inputs the same road delayed (correlated): the temporal PSD
    Gd(f / V) / V times |H(f)|^2, integrated by the trapezoid rule over ``points`` frequencies."""
    f = np.linspace(f_min, f_max, points)
    r = frequency_response(vehicle, f, V)
    S = Gd0 * (f / V / 0.1) ** -2 / V
    rms = lambda H: float(np.sqrt(np.trapezoid(np.abs(H) ** 2 * S, f)))  # noqa: E731
    return {"body_acc": rms(r.body_acc), "pitch_acc": rms(r.pitch_acc), **{f"Q_{i + 1}": rms(r.Q[:, i]) for i in range(r.Q.shape[1])}}
