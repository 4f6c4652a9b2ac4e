"""Baseline controllers of the active suspension: skyhook, LQR and preview LQR.

- :class:`Skyhook`: u = c_sky * body velocity (a damper to the sky).
- :class:`LQR`: continuous-time LQR on the road-relative linear model (SciPy's Riccati solver, as
  ``control.lqr`` without slycot), sampled at the output step.
- :class:`PreviewLQR`: discrete LQR with the road preview as a delay chain of future road
  velocities in the state (Tomizuka's preview control).

All share the cost of the OCP, acc^2 + w_u u^2 + w_Q (Q - Q0)^2, on the linear model, and the
controllers' constructor shape ``cls(case, *, cache=None)`` (:mod:`wheelhop.ocp.controllers.base`).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.contact import ContactState
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.base import CONTROLLERS, SampledController
from wheelhop.ocp.controllers.linear_model import RelativeModel
from wheelhop.ocp.settings import ControlWeights


@CONTROLLERS.register("skyhook")
class Skyhook(SampledController):
    """u = c_sky u1' with c_sky = 2 zeta sqrt(k1 m1): the body sees a damper fixed to the sky;
    sampled at the output step."""

    name = "skyhook"

    def __init__(self, case: ControlCase, *, cache: Cache | None = None) -> None:
        super().__init__(case, cache=cache)
        v = case.params.vehicle
        self.c_sky = 2.0 * case.settings.skyhook_zeta * math.sqrt(v.k1 * v.m1)

    def sample_time(self, case: ControlCase) -> float:
        return case.scenario.dt

    def force(self, t: float, x: np.ndarray, state: ContactState) -> float:
        n = self.model.A.shape[0] // 2
        return self.clip(self.c_sky * x[n])  # body moving down (u1' > 0): push it up


@checked()
def output_cost(model: RelativeModel, weights: ControlWeights) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows z = Cz x + Dz u + Ew w whose squares make the cost acc^2 + w_Q Q_dyn^2 (+ w_u u^2)."""
    ca_, da, ea = model.output("body_acc")
    cq, dq, eq = model.output("Q_dyn")
    r = math.sqrt(weights.w_Q)
    Cz = np.vstack([ca_, r * cq])
    Dz = np.array([da, r * dq])
    Ez = np.array([ea, r * eq])
    return Cz, Dz, Ez


@CONTROLLERS.register("lqr")
class LQR(SampledController):
    """Continuous-time LQR on the road-relative linear model; no preview; sampled at the output
    step. The gain as ``control.lqr(A, B, Q, R, N)`` computes it without slycot (SciPy's
    generalised Riccati solver), without importing python-control (a second at start)."""

    name = "lqr"

    def __init__(self, case: ControlCase, *, cache: Cache | None = None) -> None:
        super().__init__(case, cache=cache)
        weights = case.weights
        Cz, Dz, _ = output_cost(self.model, weights)
        Q = Cz.T @ Cz
        R = np.array([[Dz @ Dz + weights.w_u]])
        N = (Cz.T @ Dz)[:, None]
        A, B, E = self.model.A, self.model.B_u[:, None], np.eye(self.model.A.shape[0])
        P = scipy.linalg.solve_continuous_are(A, B, Q, R, s=N, e=E)
        K = np.linalg.solve(R, B.T @ P @ E + N.T)
        self.poles = scipy.linalg.eig(A - B @ K, E)[0]
        self.K = K.ravel()

    def sample_time(self, case: ControlCase) -> float:
        return case.scenario.dt

    def force(self, t: float, x: np.ndarray, state: ContactState) -> float:
        return self.clip(-float(self.K @ self.x_rel(t, x)))


@checked()
def preview_gains(
    Ad: np.ndarray, Bu: np.ndarray, Bw: np.ndarray, Cz: np.ndarray, Dz: np.ndarray, Ez: np.ndarray, r: float, steps: int
) -> tuple[np.ndarray, np.ndarray]:
    """Discrete LQR gains with a preview of ``steps`` future disturbances (Tomizuka).

    The state is augmented with the chain [w_k, ..., w_{k+steps-1}] (each step the chain shifts and
    a new previewed value enters at the end); the stage cost is |Cz x + Dz u + Ez w_k|^2 + r u^2.
    Solved with ``scipy.linalg.solve_discrete_are``.

    Returns
    -------
    Kx : ndarray (n,)
        Gain on the state.
    Kw : ndarray (steps,)
        Gains on the previewed road velocities, nearest first.
    """
    n = Ad.shape[0]
    m = n + steps
    A = np.zeros((m, m))
    A[:n, :n] = Ad
    E_row = np.zeros((Cz.shape[0], m))
    E_row[:, :n] = Cz
    if steps:
        A[:n, n] = Bw
        A[n : m - 1, n + 1 : m] = np.eye(steps - 1)
        E_row[:, n] = Ez
    B = np.concatenate([Bu, np.zeros(steps)])[:, None]
    Q = E_row.T @ E_row
    R = np.array([[Dz @ Dz + r]])
    S = (E_row.T @ Dz)[:, None]
    P = scipy.linalg.solve_discrete_are(A, B, Q, R, s=S)
    K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A + S.T).ravel()
    return K[:n], K[n:]


@CONTROLLERS.register("preview-lqr")
class PreviewLQR(SampledController):
    """Discrete LQR with road preview as a delay-chain state (Tomizuka), sampled at Ts.

    ``preview`` [s] overrides the settings' ``preview``.
    """

    name = "preview-lqr"

    def __init__(self, case: ControlCase, *, cache: Cache | None = None, preview: float | None = None) -> None:
        super().__init__(case, cache=cache)
        weights = case.weights
        preview = case.settings.preview if preview is None else preview
        if preview < 0:
            raise ParameterError("preview", preview, "must be >= 0 s")
        self.steps = int(round(preview / self.Ts))
        Ad, Bu, Bw = self.model.sampled(self.Ts)
        Cz, Dz, Ez = output_cost(self.model, weights)
        self.Kx, self.Kw = preview_gains(Ad, Bu, Bw, Cz, Dz, Ez, weights.w_u, self.steps)

    def previewed_velocities(self, t: float, steps: int) -> np.ndarray:
        """Mean road velocity over each of the next ``steps`` samples [m/s]."""
        heights = self.road_height(t + self.Ts * np.arange(steps + 1))
        return np.diff(heights) / self.Ts

    def force(self, t: float, x: np.ndarray, state: ContactState) -> float:
        u = -float(self.Kx @ self.x_rel(t, x))
        if self.steps:
            u -= float(self.Kw @ self.previewed_velocities(t, self.steps))
        return self.clip(u)
