"""A plain scipy ``solve_ivp`` implementation of the same equations: an independent cross-check in
the tests and the speed baseline of the simulation benchmarks.

Everything here is written afresh in numpy from the paper (Eqs. 1, 9, 12, 22-34 with the corrected
first rows of [C]) for the uniform pressure law and the paper's load width; nothing is shared
with wheelhop's CasADi model except the parameter values. Switches use ``solve_ivp``'s terminal
events; integration restarts at switches and at the bump's two kinks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.scenario import Scenario


@dataclass
class BaselineResult:
    """What the baseline reports: switch times and kinds, RMS values, time in flight."""

    switches: list[tuple[float, str]]
    acc_rms: float
    Q_rms: float
    t_lc: float
    nfev: int


class QuarterCarNumpy:
    """Eq. (29) in plain numpy for the uniform law: xdot = f(t, x, s)."""

    def __init__(self, params: Parameters, scenario: Scenario, N: int) -> None:
        r, b = params.road, scenario.bump
        self.p = params
        self.bump = b
        self.N = N
        self.V = scenario.V
        self.x0_bump = self.V * b.t0
        k = np.arange(1, self.N + 1)
        self.sign = np.where(k % 2 == 1, 1.0, -1.0)
        self.beta_per_d = (2 * k - 1) * math.pi / (2 * r.L)
        I = r.b * r.h**3 / 12
        self.H = r.kS + r.E * I * (2 * k - 1) ** 4 * math.pi**4 / (r.b * r.L**4)
        self.gravity = 4 * r.rho * params.g * r.h / ((2 * k - 1) * math.pi)

    def road(self, t: float) -> tuple[float, float]:
        """r_C (positive down) and its rate: the parabolic bump of Fig. 6."""
        b = self.bump
        xi = self.V * t - self.x0_bump
        if 0.0 <= xi <= b.LE:
            e = 2 * xi / b.LE - 1
            return -b.hE * (1 - e * e), 4 * b.hE * e * self.V / b.LE
        return 0.0, 0.0

    def tyre(self, t: float, x: np.ndarray) -> tuple[float, float]:
        n = self.N + 2
        rC, rCd = self.road(t)
        wC = float(self.sign @ x[2:n])
        wCd = float(self.sign @ x[n + 2 : 2 * n])
        return x[1] - wC - rC, x[n + 1] - wCd - rCd

    def rhs(self, t: float, y: np.ndarray, s: float) -> np.ndarray:
        v, r, g = self.p.vehicle, self.p.road, self.p.g
        n = self.N + 2
        x = y[: 2 * n]
        q, qd = x[:n], x[n:]
        dz, dzd = self.tyre(t, x)
        Qraw = v.k2 * dz + v.c2 * dzd
        Fs = v.k1 * (q[0] - q[1]) + v.c1 * (qd[0] - qd[1])
        a1 = (v.m1 * g - Fs) / v.m1
        a2 = (v.m2 * g + Fs - s * Qraw) / v.m2
        d = 2 * math.sqrt(max(2 * v.r0 * dz - dz * dz, 0.0))
        beta = self.beta_per_d * d
        ratio = np.where(beta > 0, np.sin(beta) / np.where(beta > 0, beta, 1.0), 1.0)
        mu = 2 * s * self.sign * ratio / (v.bL * r.L)
        aT = (self.gravity - self.H * q[2:] - r.cS * qd[2:] + mu * Qraw) / (r.rho * r.h)
        return np.concatenate([qd, [a1, a2], aT, [a1 * a1, (s * Qraw) ** 2, 1.0 - s]])

    def static(self) -> np.ndarray:
        v, r, g = self.p.vehicle, self.p.road, self.p.g
        dz0 = (v.m1 + v.m2) * g / v.k2
        d0 = 2 * math.sqrt(2 * v.r0 * dz0 - dz0 * dz0)
        mu = 2 * self.sign * np.sin(self.beta_per_d * d0) / (self.beta_per_d * d0) / (v.bL * r.L)
        T = (self.gravity + mu * (v.m1 + v.m2) * g) / self.H
        u2 = dz0 + float(self.sign @ T)
        u1 = u2 + v.m1 * g / v.k1
        n = self.N + 2
        return np.concatenate([[u1, u2], T, np.zeros(n)])


def simulate_baseline(
    params: Parameters,
    scenario: Scenario | None = None,
    N: int = 5,
    contact: str = "unilateral",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    method: str = "DOP853",
) -> BaselineResult:
    """Integrate the paper's case (the bump of ``scenario.bump``) with ``solve_ivp`` from the static
    state over [0, tmax], uniform law, the paper's load width."""
    scenario = scenario or Scenario()
    model = QuarterCarNumpy(params, scenario, N)
    n = model.N + 2
    tmax = scenario.tmax
    k2 = params.vehicle.k2
    c2 = params.vehicle.c2
    b = scenario.bump
    kinks = sorted(t for t in (b.t0, b.t0 + b.LE / model.V) if 0 < t < tmax)
    y = np.concatenate([model.static(), np.zeros(3)])
    t, s = 0.0, 1.0
    switches: list[tuple[float, str]] = []
    nfev = 0

    def guard(tt: float, yy: np.ndarray) -> float:
        dz, dzd = model.tyre(tt, yy[: 2 * n])
        Qraw = k2 * dz + c2 * dzd
        if s > 0.5:
            return Qraw
        return -Qraw if contact == "paper" else max(-k2 * dz, -Qraw)

    guard.terminal = True  # type: ignore[attr-defined]
    guard.direction = -1  # type: ignore[attr-defined]
    for stop in [*kinks, tmax]:
        while t < stop - 1e-12:
            events = [guard] if contact != "bonded" else None
            sol = solve_ivp(lambda tt, yy, s=s: model.rhs(tt, yy, s), (t, stop), y, method=method,
                            rtol=rtol, atol=atol, events=events)  # fmt: skip
            nfev += sol.nfev
            if sol.status == 1:
                t = float(sol.t_events[0][0])
                y = sol.y_events[0][0]
                switches.append((t, "lift-off" if s > 0.5 else "touch-down"))
                s = 1.0 - s
                # Step off the root so the new mode's guard starts positive.
                t_probe = min(t + 1e-9, stop)
                y = solve_ivp(lambda tt, yy, s=s: model.rhs(tt, yy, s), (t, t_probe), y, method=method,
                              rtol=rtol, atol=atol).y[:, -1]  # fmt: skip
                t = t_probe
            else:
                t, y = stop, sol.y[:, -1]
    acc_sq, Q_sq, flight = y[2 * n :]
    return BaselineResult(switches, math.sqrt(acc_sq / tmax), math.sqrt(Q_sq / tmax), float(flight), nfev)
