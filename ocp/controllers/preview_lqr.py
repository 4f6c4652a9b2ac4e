"""A preview LQR with wheelbase preview for a vehicle with axles (an actuator at each axle).

The linear model is the vehicle's on the rigid road, every tyre in contact,
M y'' + C y' + K y = B_g g + B_gd g' + B_u u (:meth:`~wheelhop.model.physics.axles.BodiesOnAxles.matrices`,
y = (q, u_1..u_n) from the static state, down positive), g_i the ground under axle i (down
positive: minus the road's height), u_i the actuator force between the body and axle i (positive
pushing them apart: -C_i on the bodies, +1 on the axle). As for the quarter car's linear
controllers (:mod:`wheelhop.ocp.controllers.linear_model`) the state is taken relative to the
static shift of the ground, X_rel = (y - S g, y') with S = K^-1 B_g (K is invertible for a vehicle
on two axles or more), so that the ground enters only through its velocities w = g':

    X_rel' = A X_rel + B_u u + B_w w,   B_w = [-S; M^-1 B_gd].

The cost per axle is the OCP's: the body's acceleration above the axle, w_u u_i^2 and w_Q times
the tyre's dynamic force k_t,i (y_u,i - (S g)_i) + c_t,i (y_u,i' - w_i) (with the static shift's
own load change, zero on two axles, left out).

**Wheelbase preview.** Axle i meets the road the front axle met d_i / V earlier (D_i = d_i / (V Ts)
samples): the state is augmented with a chain of the front axle's mean ground velocities over the
samples from ceil(D_max) samples in the past to ``preview`` ahead, and axle i's ground velocity is
read from it, D_i samples back (linearly between the two samples around a fractional delay). The
rear axles' preview is thus the front axle's road, known exactly once the front has passed it;
the chain shifts each sample and the newest previewed value enters at its end (Tomizuka's preview
control). The gains solve the discrete algebraic Riccati equation of the augmented system
(``scipy.linalg.solve_discrete_are``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.axles import BodiesOnAxles
from wheelhop.model.physics.contact import ContactState
from wheelhop.model.physics.vehicle_kind import StaticDeck
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.axle_base import AxleController
from wheelhop.ocp.controllers.base import CONTROLLERS, _samples
from wheelhop.ocp.settings import ControlWeights


@dataclass(frozen=True)
class AxleLinearModel:
    """X_rel' = A X_rel + B_u u + B_w w of a vehicle with axles (see the module docstring), with the
    cost rows z = Cz X_rel + Dz u + Ez w (per axle: the body's acceleration above it, then
    sqrt(w_Q) times its dynamic tyre force) and the static shift S (dof, n)."""

    A: np.ndarray
    B_u: np.ndarray
    B_w: np.ndarray
    Cz: np.ndarray
    Dz: np.ndarray
    Ez: np.ndarray
    S: np.ndarray

    def sampled(self, Ts: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Zero-order-hold discretisation at Ts [s]: (Ad, Bd_u, Bd_w)."""
        n, m, p = self.A.shape[0], self.B_u.shape[1], self.B_w.shape[1]
        Mx = np.zeros((n + m + p, n + m + p))
        Mx[:n, :n], Mx[:n, n : n + m], Mx[:n, n + m :] = self.A, self.B_u, self.B_w
        E = scipy.linalg.expm(Mx * Ts)
        return E[:n, :n], E[:n, n : n + m], E[:n, n + m :]


@checked()
def axle_linear_model(vehicle: BodiesOnAxles, weights: ControlWeights) -> AxleLinearModel:
    """The road-relative linear model of a vehicle with axles and its cost rows (module docstring)."""
    M, C, K = vehicle.matrices()
    axles = vehicle.all_axles()
    n, dof = vehicle.n_axles, M.shape[0]
    nq = dof - n
    if np.linalg.matrix_rank(K) < dof:
        raise ParameterError("vehicle", f"{n} axle(s)", "the wheelbase preview LQR needs a vehicle whose bodies are held by two axles or more")
    Cb = np.array([[float(c) for c in row] for row in type(vehicle).bodies(vehicle.values())[3]])
    kt, ct = np.array([a.k_tyre for a in axles]), np.array([a.c_tyre for a in axles])
    Bg, Bgd, Bu = np.zeros((dof, n)), np.zeros((dof, n)), np.zeros((dof, n))
    for i in range(n):
        Bg[nq + i, i], Bgd[nq + i, i] = kt[i], ct[i]
        Bu[:nq, i], Bu[nq + i, i] = -Cb[i], 1.0
    S = np.linalg.solve(K, Bg)
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((dof, dof)), np.eye(dof)], [-Minv @ K, -Minv @ C]])
    B_u = np.vstack([np.zeros((dof, n)), Minv @ Bu])
    B_w = np.vstack([-S, Minv @ Bgd])
    rows = slice(dof, dof + nq)  # the bodies' accelerations
    r = math.sqrt(weights.w_Q)
    tyre_x = np.zeros((n, 2 * dof))
    for i in range(n):
        tyre_x[i, nq + i], tyre_x[i, dof + nq + i] = kt[i], ct[i]
    Cz = np.vstack([Cb @ A[rows], r * tyre_x])
    Dz = np.vstack([Cb @ B_u[rows], np.zeros((n, n))])
    Ez = np.vstack([Cb @ B_w[rows], -r * np.diag(ct)])
    return AxleLinearModel(A, B_u, B_w, Cz, Dz, Ez, S)


@checked()
def delay_weights(delays: np.ndarray, back: int, length: int) -> np.ndarray:
    """E (n, length): axle i's ground velocity from the chain of the front axle's, whose element
    ``back`` is the present sample (element j: j - back samples ahead), ``delays`` [samples]: the
    sample D_i back, linearly between the two around a fractional delay."""
    E = np.zeros((len(delays), length))
    for i, D in enumerate(delays):
        f = int(math.floor(D + 1e-9))
        alpha = max(float(D - f), 0.0)
        E[i, back - f] += 1.0 - alpha
        if alpha > 1e-9:
            E[i, back - f - 1] += alpha
    return E


@checked()
def wheelbase_preview_gains(
    Ad: np.ndarray, Bu: np.ndarray, Bw: np.ndarray, Cz: np.ndarray, Dz: np.ndarray, Ez: np.ndarray, r: float, E: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Discrete LQR gains (Kx, Kw) of u = -Kx x - Kw chain: the state augmented with the chain
    (shifted each sample, the newest value entering at its end), the axles' disturbances E chain,
    the stage cost |Cz x + Dz u + Ez E chain|^2 + r |u|^2 (``scipy.linalg.solve_discrete_are``)."""
    n, m, L = Ad.shape[0], Bu.shape[1], E.shape[1]
    A = np.zeros((n + L, n + L))
    A[:n, :n], A[:n, n:] = Ad, Bw @ E
    A[n : n + L - 1, n + 1 :] = np.eye(L - 1)
    B = np.vstack([Bu, np.zeros((L, m))])
    Z = np.hstack([Cz, Ez @ E])
    Q, R, Sx = Z.T @ Z, Dz.T @ Dz + r * np.eye(m), Z.T @ Dz
    P = scipy.linalg.solve_discrete_are(A, B, Q, R, s=Sx)
    K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A + Sx.T)
    return K[:, :n], K[:, n:]


@CONTROLLERS.register("wheelbase-lqr")
class WheelbasePreviewLQR(AxleController):
    """The preview LQR with wheelbase preview (module docstring), sampled at the settings'
    ``sample_time``, its preview the settings' ``preview`` (or ``preview`` [s]); each axle's force
    limited to its u_max,i."""

    name = "wheelbase-lqr"

    def __init__(self, case: ControlCase, *, cache: Cache | None = None, preview: float | None = None) -> None:
        super().__init__(case, cache=cache)
        preview = case.settings.preview if preview is None else preview
        if preview < 0:
            raise ParameterError("preview", preview, "must be >= 0 s")
        self.Ts = case.settings.sample_time
        self.model = axle_linear_model(self.vehicle, case.weights)
        self.V = case.scenario.V
        self.offsets = np.array(self.vehicle.offsets())
        delays = self.offsets / (self.V * self.Ts)
        self.back = int(math.ceil(float(np.max(delays)) - 1e-9))
        self.ahead = max(1, int(round(preview / self.Ts)))
        self.E = delay_weights(delays, self.back, self.back + self.ahead)
        Ad, Bu, Bw = self.model.sampled(self.Ts)
        self.Kx, self.Kw = wheelbase_preview_gains(Ad, Bu, Bw, self.model.Cz, self.model.Dz, self.model.Ez, case.weights.w_u, self.E)
        dof = self.model.S.shape[0]
        self.y0 = self.vehicle.static_state(case.params.g, [StaticDeck(0.0, 0.0, 0.0)] * self.vehicle.n_axles)[:dof]
        self.u_max = np.array(case.axles.u_max)  # type: ignore[union-attr]
        self.saturated = 0

    def sample_times(self, tmax: float) -> np.ndarray:
        return _samples(self.Ts, tmax)

    def ground(self, t: float | np.ndarray, behind: float = 0.0) -> np.ndarray:
        """The ground under a point ``behind`` [m] the front axle (down positive: minus the road's height) [m]."""
        return -self.case.scenario.profile.height_at(self.V * np.asarray(t, dtype=float) - behind)

    def chain(self, t: float) -> np.ndarray:
        """The front axle's mean ground velocities over the samples from ``back`` samples ago to
        ``ahead`` samples ahead [m/s]."""
        edges = t + self.Ts * np.arange(-self.back, self.ahead + 1)
        return np.diff(self.ground(edges)) / self.Ts

    def force(self, t: float, x: np.ndarray, state: ContactState) -> np.ndarray:
        dof = self.y0.size
        y = np.asarray(x)[-2 * dof :]
        g = np.array([float(self.ground(t, d)) for d in self.offsets])
        x_rel = np.concatenate([y[:dof] - self.y0 - self.model.S @ g, y[dof:]])
        u = -(self.Kx @ x_rel) - self.Kw @ self.chain(t)
        self.saturated += int(np.any(np.abs(u) > self.u_max))
        return np.clip(u, -self.u_max, self.u_max)

    def report(self) -> dict[str, object]:
        return {"preview_s": self.ahead * self.Ts, "wheelbase_samples": self.back, "saturated_samples": self.saturated}
