"""Closed-loop controllers of the active suspension, run against the hybrid simulator.

Each implements the simulator's :class:`~wheelhop.model.hybrid.Actuator` protocol: a force held
between samples, computed from the state at each sample. The force is limited to +-u_max.

- :class:`Skyhook`: u = c_sky * body velocity (a damper to the sky).
- :class:`LQR`: continuous-time ``control.lqr`` on the road-relative linear model, sampled at the
  output step.
- :class:`PreviewLQR`: discrete LQR with the road preview as a delay chain of future road
  velocities in the state (Tomizuka's preview control).
- :class:`MPC`: receding-horizon linear MPC with road preview, a condensed QP solved by CasADi's
  qpOASES interface each sample, with the tyre-force and travel constraints (softened by slacks
  so that a sample never fails; the slacks are reported).

All share the cost of the OCP, acc^2 + w_u u^2 + w_Q (Q - Q0)^2, on the linear model.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import control
import numpy as np
import scipy.linalg

from wheelhop.model.errors import ParameterError, SolverError
from wheelhop.model.parameters import ControlLimits, ControllerSettings, ControlWeights, Parameters
from wheelhop.model.quiet import native_stderr_silenced
from wheelhop.model.roads import ParabolicBump, RoadProfile
from wheelhop.ocp.linear import RelativeModel, relative_model


def _samples(Ts: float, tmax: float) -> np.ndarray:
    return Ts * np.arange(1, int(math.floor(tmax / Ts * (1 + 1e-12))) + 1)


class _Controller:
    """Common parts: sampling, saturation, the road under the wheel, the linear model."""

    name = "controller"

    def __init__(self, params: Parameters, road: RoadProfile | None, limits: ControlLimits | None, Ts: float) -> None:
        if not Ts > 0:
            raise ParameterError("sample_time", Ts, "must be > 0 s")
        self.params = params
        self.road = road or ParabolicBump.from_parameters(params)
        self.limits = limits or ControlLimits()
        self.Ts = Ts
        self.model: RelativeModel = relative_model(params)
        self.saturated = 0

    def sample_times(self, tmax: float) -> np.ndarray:
        return _samples(self.Ts, tmax)

    def road_height(self, t: float | np.ndarray) -> np.ndarray:
        return self.road.height_at(self.params.run.V * np.asarray(t, dtype=float))

    def clip(self, u: float) -> float:
        if abs(u) > self.limits.u_max:
            self.saturated += 1
        return float(np.clip(u, -self.limits.u_max, self.limits.u_max))

    def x_rel(self, t: float, x: np.ndarray) -> np.ndarray:
        return self.model.relative_state(x, float(self.road_height(t)))


class Skyhook(_Controller):
    """u = c_sky u1' with c_sky = 2 zeta sqrt(k1 m1): the body sees a damper fixed to the sky."""

    name = "skyhook"

    def __init__(self, params: Parameters, road: RoadProfile | None = None, limits: ControlLimits | None = None,
                 settings: ControllerSettings | None = None) -> None:  # fmt: skip
        settings = settings or ControllerSettings()
        super().__init__(params, road, limits, params.run.dt)
        v = params.vehicle
        self.c_sky = 2.0 * settings.skyhook_zeta * math.sqrt(v.k1 * v.m1)

    def force(self, t: float, x: np.ndarray, s: float) -> float:
        n = self.model.A.shape[0] // 2
        return self.clip(self.c_sky * x[n])  # body moving down (u1' > 0): push it up


def _output_cost(model: RelativeModel, weights: ControlWeights) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows z = Cz x + Dz u + Ew w whose squares make the cost acc^2 + w_Q Q_dyn^2 (+ w_u u^2)."""
    ca_, da, ea = model.output("body_acc")
    cq, dq, eq = model.output("Q_dyn")
    r = math.sqrt(weights.w_Q)
    Cz = np.vstack([ca_, r * cq])
    Dz = np.array([da, r * dq])
    Ez = np.array([ea, r * eq])
    return Cz, Dz, Ez


class LQR(_Controller):
    """Continuous-time LQR (``control.lqr``) on the road-relative linear model; no preview."""

    name = "lqr"

    def __init__(self, params: Parameters, road: RoadProfile | None = None, limits: ControlLimits | None = None,
                 weights: ControlWeights | None = None) -> None:  # fmt: skip
        super().__init__(params, road, limits, params.run.dt)
        weights = weights or ControlWeights()
        Cz, Dz, _ = _output_cost(self.model, weights)
        Q = Cz.T @ Cz
        R = np.array([[Dz @ Dz + weights.w_u]])
        N = (Cz.T @ Dz)[:, None]
        K, _, self.poles = control.lqr(self.model.A, self.model.B_u[:, None], Q, R, N)
        self.K = np.asarray(K).ravel()

    def force(self, t: float, x: np.ndarray, s: float) -> float:
        return self.clip(-float(self.K @ self.x_rel(t, x)))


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


class PreviewLQR(_Controller):
    """Discrete LQR with road preview as a delay-chain state (Tomizuka), sampled at Ts."""

    name = "preview-lqr"

    def __init__(self, params: Parameters, road: RoadProfile | None = None, limits: ControlLimits | None = None,
                 weights: ControlWeights | None = None, settings: ControllerSettings | None = None,
                 preview: float | None = None) -> None:  # fmt: skip
        settings = settings or ControllerSettings()
        weights = weights or ControlWeights()
        super().__init__(params, road, limits, settings.sample_time)
        preview = settings.preview if preview is None else preview
        if preview < 0:
            raise ParameterError("preview", preview, "must be >= 0 s")
        self.steps = int(round(preview / self.Ts))
        Ad, Bu, Bw = self.model.sampled(self.Ts)
        Cz, Dz, Ez = _output_cost(self.model, weights)
        self.Kx, self.Kw = preview_gains(Ad, Bu, Bw, Cz, Dz, Ez, weights.w_u, self.steps)

    def previewed_velocities(self, t: float, steps: int) -> np.ndarray:
        """Mean road velocity over each of the next ``steps`` samples [m/s]."""
        heights = self.road_height(t + self.Ts * np.arange(steps + 1))
        return np.diff(heights) / self.Ts

    def force(self, t: float, x: np.ndarray, s: float) -> float:
        u = -float(self.Kx @ self.x_rel(t, x))
        if self.steps:
            u -= float(self.Kw @ self.previewed_velocities(t, self.steps))
        return self.clip(u)


@dataclass
class MPCStats:
    """Per-sample statistics of the MPC: solve times [s], slack use [-], solver failures."""

    solve_times: list[float] = field(default_factory=list)
    max_slack: float = 0.0
    failures: int = 0


class MPC(PreviewLQR):
    """Receding-horizon linear MPC with road preview (condensed QP, CasADi's qpOASES).

    Decision variables: the forces over the horizon and one slack per predicted output constraint
    (travel and tyre force), with an exact L1 penalty, so that the QP is always feasible while the
    hard limits hold whenever they can. Terminal cost: the Riccati matrix of the plant.
    """

    name = "mpc"
    SLACK_PENALTY = 1e3

    def __init__(self, params: Parameters, road: RoadProfile | None = None, limits: ControlLimits | None = None,
                 weights: ControlWeights | None = None, settings: ControllerSettings | None = None) -> None:  # fmt: skip
        settings = settings or ControllerSettings()
        weights = weights or ControlWeights()
        super().__init__(params, road, limits, weights, settings, preview=0.0)
        self.horizon = int(round(settings.mpc_horizon / self.Ts))
        if self.horizon < 1:
            raise ParameterError("mpc_horizon", settings.mpc_horizon, f"must be at least one sample ({self.Ts} s)")
        self.stats = MPCStats()
        self._build(weights)

    def _build(self, weights: ControlWeights) -> None:
        Ad, Bu, Bw = self.model.sampled(self.Ts)
        n, H = Ad.shape[0], self.horizon
        Cz, Dz, Ez = _output_cost(self.model, weights)
        # Prediction x_j = Phi_j x0 + sum_i G_{j,i} u_i + sum_i W_{j,i} w_i, j = 0..H.
        Phi = np.zeros((H + 1, n, n))
        Gu = np.zeros((H + 1, n, H))
        Gw = np.zeros((H + 1, n, H))
        Phi[0] = np.eye(n)
        for j in range(1, H + 1):
            Phi[j] = Ad @ Phi[j - 1]
            Gu[j] = Ad @ Gu[j - 1]
            Gw[j] = Ad @ Gw[j - 1]
            Gu[j][:, j - 1] = Bu
            Gw[j][:, j - 1] = Bw
        self._Phi, self._Gu, self._Gw = Phi, Gu, Gw
        # Stage outputs z_j = Cz x_j + Dz u_j + Ez w_j for j = 0..H-1, stacked.
        eye = np.eye(H)
        Zx = np.concatenate([Cz @ Phi[j] for j in range(H)])
        Zu = np.concatenate([Cz @ Gu[j] + np.outer(Dz, eye[j]) for j in range(H)])
        Zw = np.concatenate([Cz @ Gw[j] + np.outer(Ez, eye[j]) for j in range(H)])
        Q = Cz.T @ Cz
        R = np.array([[Dz @ Dz + weights.w_u]])
        S = (Cz.T @ Dz)[:, None]
        P = scipy.linalg.solve_discrete_are(Ad, Bu[:, None], Q, R, s=S)
        Hu = 2.0 * (Zu.T @ Zu + weights.w_u * eye + Gu[H].T @ P @ Gu[H])
        self._lin_x = 2.0 * (Zu.T @ Zx + Gu[H].T @ P @ Phi[H])
        self._lin_w = 2.0 * (Zu.T @ Zw + Gu[H].T @ P @ Gw[H])
        # Constraints on travel and tyre force at j = 1..H (x_j, the force u_j held, u_H = u_{H-1}).
        rows = []
        for name in ("travel", "Q_dyn"):
            c, du, dw = self.model.output(name)
            Yx = np.concatenate([c @ Phi[j][None, :] for j in range(1, H + 1)])
            Yu = np.concatenate([(c @ Gu[j])[None, :] + du * eye[min(j, H - 1)][None, :] for j in range(1, H + 1)])
            Yw = np.concatenate([(c @ Gw[j])[None, :] + dw * eye[min(j, H - 1)][None, :] for j in range(1, H + 1)])
            rows.append((Yx, Yu, Yw))
        self._rows = rows
        nv = 3 * H  # forces, travel slacks, tyre-force slacks
        Hfull = np.zeros((nv, nv))
        Hfull[:H, :H] = Hu
        Hfull[H:, H:] = 1e-6 * np.eye(2 * H)  # keeps the QP strictly convex
        (Tx, Tu, Tw), (Fx, Fu, Fw) = rows
        # travel - s_t <= tmax ; -travel - s_t <= tmax ; Q_dyn + s_q >= Q_min - Q0
        A = np.zeros((3 * H, nv))
        A[:H, :H], A[:H, H : 2 * H] = Tu, -np.eye(H)
        A[H : 2 * H, :H], A[H : 2 * H, H : 2 * H] = -Tu, -np.eye(H)
        A[2 * H :, :H], A[2 * H :, 2 * H :] = Fu, np.eye(H)
        self._H, self._A = Hfull, A
        with native_stderr_silenced(stdout=True):  # qpOASES prints a banner
            self._solver = ca.conic("mpc", "qpoases", {"h": ca.DM(Hfull).sparsity(), "a": ca.DM(A).sparsity()},
                                    {"printLevel": "none", "error_on_fail": False})  # fmt: skip
        self._Q0 = float(self.params.vehicle.m1 + self.params.vehicle.m2) * self.params.g

    def force(self, t: float, x: np.ndarray, s: float) -> float:
        H = self.horizon
        xr = self.x_rel(t, x)
        w = self.previewed_velocities(t, H)
        g = np.concatenate([self._lin_x @ xr + self._lin_w @ w, self.SLACK_PENALTY * np.ones(2 * H)])
        (Tx, _, Tw), (Fx, _, Fw) = self._rows
        travel_free = Tx @ xr + Tw @ w
        force_free = Fx @ xr + Fw @ w
        lim = self.limits
        uba = np.concatenate([lim.travel_max - travel_free, lim.travel_max + travel_free, np.full(H, np.inf)])
        lba = np.concatenate([np.full(2 * H, -np.inf), lim.Q_min - self._Q0 - force_free])
        lbx = np.concatenate([np.full(H, -lim.u_max), np.zeros(2 * H)])
        ubx = np.concatenate([np.full(H, lim.u_max), np.full(2 * H, np.inf)])
        started = time.perf_counter()
        if self.stats.solve_times:
            sol = self._solver(h=self._H, g=g, a=self._A, lba=lba, uba=uba, lbx=lbx, ubx=ubx)
        else:
            with native_stderr_silenced(stdout=True):  # qpOASES's banner on its first solve
                sol = self._solver(h=self._H, g=g, a=self._A, lba=lba, uba=uba, lbx=lbx, ubx=ubx)
        self.stats.solve_times.append(time.perf_counter() - started)
        if not self._solver.stats()["success"]:
            self.stats.failures += 1
            raise SolverError(f"MPC QP failed: {self._solver.stats().get('return_status')}", t, "contact" if s > 0.5 else "flight")
        v = np.array(sol["x"]).ravel()
        self.stats.max_slack = max(self.stats.max_slack, float(v[H:].max()))
        return self.clip(float(v[0]))


CONTROLLERS = ("passive", "skyhook", "lqr", "preview-lqr", "mpc", "ocp")
