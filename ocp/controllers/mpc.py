"""Receding-horizon linear MPC with road preview: a condensed QP solved by CasADi's qpOASES
interface each sample, with the tyre-force and travel constraints softened by slacks (so that a
sample never fails; the slacks are reported).

Where no constraint is active the QP needs no solver: the unconstrained minimiser (the slacks at
zero, the forces from the Cholesky factor of the force Hessian, factorised once) satisfies every
bound and constraint, and is then the strictly convex QP's unique optimum. qpOASES (hot-started
from its last active set) runs at the other samples, where a limit binds."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import scipy.linalg

from wheelhop.model.cache import Cache
from wheelhop.model.errors import ParameterError, SolverError
from wheelhop.model.native import interruptible, native_stderr_silenced
from wheelhop.model.physics.contact import ContactState
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.base import CONTROLLERS
from wheelhop.ocp.controllers.baselines import PreviewLQR, output_cost
from wheelhop.ocp.settings import ControlWeights


@dataclass
class MPCStats:
    """Per-sample statistics of the MPC: solve times [s] (the unconstrained check included), the
    largest slack (relative to travel_max or Q0) [-], solver failures, samples solved by qpOASES."""

    solve_times: list[float] = field(default_factory=list)
    max_slack: float = 0.0
    failures: int = 0
    qp_solves: int = 0  # samples where a constraint was active and qpOASES ran


@CONTROLLERS.register("mpc")
class MPC(PreviewLQR):
    """Receding-horizon linear MPC with road preview (condensed QP, CasADi's qpOASES).

    Decision variables: the forces over the horizon and one slack per predicted output constraint
    (travel and tyre force), with an exact L1 penalty, so that the QP is always feasible while the
    hard limits hold whenever they can. Terminal cost: the Riccati matrix of the plant.
    """

    name = "mpc"
    SLACK_PENALTY = 1e3

    def __init__(self, case: ControlCase, *, cache: Cache | None = None) -> None:
        super().__init__(case, cache=cache, preview=0.0)
        settings, weights = case.settings, case.weights
        self.horizon = int(round(settings.mpc_horizon / self.Ts))
        if self.horizon < 1:
            raise ParameterError("mpc_horizon", settings.mpc_horizon, f"must be at least one sample ({self.Ts} s)")
        self.stats = MPCStats()
        self._build(weights)

    def _build(self, weights: ControlWeights) -> None:
        Ad, Bu, Bw = self.model.sampled(self.Ts)
        n, H = Ad.shape[0], self.horizon
        Cz, Dz, Ez = output_cost(self.model, weights)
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
        # The road velocity enters an output directly (the tyre damper: Q has c2 (z_r' - z2')) at
        # its value at t_j, not the interval mean that drives the state: with c2 = 62 kN s/m, the
        # mean over the next 10 ms put Q 10 kN low on the bump's crest, a phantom active constraint.
        rows = []
        for name in ("travel", "Q_dyn"):
            c, du, dw = self.model.output(name)
            Yx = np.concatenate([c @ Phi[j][None, :] for j in range(1, H + 1)])
            Yu = np.concatenate([(c @ Gu[j])[None, :] + du * eye[min(j, H - 1)][None, :] for j in range(1, H + 1)])
            Yw = np.concatenate([(c @ Gw[j])[None, :] for j in range(1, H + 1)])
            rows.append((Yx, Yu, Yw, dw))
        self._rows = rows
        # The QP works on scaled variables: forces / u_max, travel slacks / travel_max, tyre-force
        # slacks / Q0 (unscaled, qpOASES failed on a TQ factorisation at a 0.3 s horizon).
        lim = self.limits
        self._Q0 = self.params.static_load
        scale = np.concatenate([np.full(H, lim.u_max), np.full(H, lim.travel_max), np.full(H, self._Q0)])
        self._scale = scale
        nv = 3 * H  # forces, travel slacks, tyre-force slacks
        Hfull = np.zeros((nv, nv))
        Hfull[:H, :H] = Hu * lim.u_max**2
        Hfull[H:, H:] = 1e-9 * np.trace(Hfull[:H, :H]) / H * np.eye(2 * H)  # keeps the QP strictly convex
        (Tx, Tu, Tw, _), (Fx, Fu, Fw, _) = rows
        # (travel - s_t <= tmax ; -travel - s_t <= tmax) / tmax ; (Q_dyn + s_q >= Q_min - Q0) / Q0
        A = np.zeros((3 * H, nv))
        A[:H, :H], A[:H, H : 2 * H] = Tu * lim.u_max / lim.travel_max, -np.eye(H)
        A[H : 2 * H, :H], A[H : 2 * H, H : 2 * H] = -Tu * lim.u_max / lim.travel_max, -np.eye(H)
        A[2 * H :, :H], A[2 * H :, 2 * H :] = Fu * lim.u_max / self._Q0, np.eye(H)
        # The QP's matrices are the same at every sample (a time-invariant model): converted to
        # CasADi once (converting the two 150 x 150 arrays per call was half the MPC's time), with
        # their structural zeros dropped; qpOASES hot-starts from the previous sample's active set.
        self._H, self._A = ca.sparsify(ca.DM(Hfull)), ca.sparsify(ca.DM(A))
        self._A_dense, self._force_factor = A, scipy.linalg.cho_factor(Hfull[:H, :H])
        with native_stderr_silenced(stdout=True):  # qpOASES prints a banner
            self._solver = interruptible(ca.conic, "mpc", "qpoases", {"h": self._H.sparsity(), "a": self._A.sparsity()},
                                         {"printLevel": "none", "error_on_fail": False})  # fmt: skip

    def report(self) -> dict[str, float]:
        """The median solve time of a sample [s] (the unconstrained check, and qpOASES where a
        constraint is active) and the largest slack [-] over the run."""
        times = np.array(self.stats.solve_times) if self.stats.solve_times else np.zeros(1)
        return {"mpc_step_median_s": float(np.median(times)), "mpc_max_slack": self.stats.max_slack}

    def force(self, t: float, x: np.ndarray, state: ContactState) -> float:
        H = self.horizon
        xr = self.x_rel(t, x)
        w = self.previewed_velocities(t, H)
        lim, scale = self.limits, self._scale
        g = scale * np.concatenate([self._lin_x @ xr + self._lin_w @ w, self.SLACK_PENALTY * np.ones(2 * H)])
        (Tx, _, Tw, tw), (Fx, _, Fw, fw) = self._rows
        ahead = self.road_velocity(t + self.Ts * np.arange(1, H + 1))
        travel_free = (Tx @ xr + Tw @ w + tw * ahead) / lim.travel_max
        force_free = (Fx @ xr + Fw @ w + fw * ahead) / self._Q0
        uba = np.concatenate([1.0 - travel_free, 1.0 + travel_free, np.full(H, np.inf)])
        lba = np.concatenate([np.full(2 * H, -np.inf), (lim.Q_min - self._Q0) / self._Q0 - force_free])
        lbx = np.concatenate([np.full(H, -1.0), np.zeros(2 * H)])
        ubx = np.concatenate([np.full(H, 1.0), np.full(2 * H, np.inf)])
        started = time.perf_counter()
        v = self._unconstrained(g, lba, uba, lbx, ubx)
        if v is None:
            v = self._qp(t, state, g, lba, uba, lbx, ubx)
        self.stats.solve_times.append(time.perf_counter() - started)
        v = v * scale
        self.stats.max_slack = max(self.stats.max_slack, float((v[H:] / scale[H:]).max()))
        return self.clip(float(v[0]))

    def _unconstrained(self, g: np.ndarray, lba: np.ndarray, uba: np.ndarray, lbx: np.ndarray, ubx: np.ndarray) -> np.ndarray | None:
        """The QP's optimum where no constraint is active (the module docstring), else None."""
        H = self.horizon
        v = np.concatenate([-scipy.linalg.cho_solve(self._force_factor, g[:H]), np.zeros(2 * H)])
        Av = self._A_dense @ v
        if np.all(v >= lbx) and np.all(v <= ubx) and np.all(Av >= lba) and np.all(Av <= uba):
            return v
        return None

    def _qp(self, t: float, state: ContactState, g: np.ndarray, lba: np.ndarray, uba: np.ndarray, lbx: np.ndarray, ubx: np.ndarray) -> np.ndarray:
        """The QP solved by qpOASES."""
        if self.stats.qp_solves:
            sol = self._solver(h=self._H, g=g, a=self._A, lba=lba, uba=uba, lbx=lbx, ubx=ubx)
        else:
            with native_stderr_silenced(stdout=True):  # qpOASES's banner on its first solve
                sol = self._solver(h=self._H, g=g, a=self._A, lba=lba, uba=uba, lbx=lbx, ubx=ubx)
        self.stats.qp_solves += 1
        if not self._solver.stats()["success"]:
            self.stats.failures += 1
            raise SolverError(f"MPC QP failed: {self._solver.stats().get('return_status')}", t, state.label)
        return np.array(sol["x"]).ravel()
