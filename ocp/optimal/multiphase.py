"""The multi-phase hybrid OCP: the smooth-contact solution refined on the exact hybrid dynamics.

The smooth contact switch of the hybrid OCP (:mod:`wheelhop.ocp.optimal.preview`) approximates
the unilateral law; its replay on the hybrid simulator can drift by a millimetre after a
touch-down. This refinement takes the mode sequence of the smooth solution and solves one phase
per contact or flight interval, each with the exact dynamics of its mode (s = 1 or s = 0):

- the switch instants are free: each phase's intervals are its duration / K_j (time-scaled
  phases); the road's kinks stay fixed phase boundaries, so that no interval straddles a jump of
  the road's rate;
- at a lift-off the tyre's spring-damper force Q = k2 dz + c2 dz' is zero; during contact it is
  >= 0;
- a flight in which the wheel rises above the road ends where dz = 0 (and contact then presses,
  Q >= 0); a flight in which it never does (dz > 0 throughout, the tyre merely unloaded) ends
  where Q = 0 again. Inside a flight no constraint holds the mode: it starts with Q < 0 and
  dz > 0 and goes on with dz < 0, and the unilateral law's flight condition, not (dz > 0 and
  Q > 0), is not smooth; an early touch-down would show in the replay check;
- the objective, limits and terminal term are the hybrid OCP's, warm started from its solution.

It is solved with IPOPT and the exact Hessian on CasADi Opti; its replay must meet the 1 ms /
1 mm check.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from wheelhop.model.errors import InfeasibleError
from wheelhop.model.native import native_stderr_silenced
from wheelhop.model.physics.contact import ContactState
from wheelhop.ocp.optimal.discretisation import MultipleShooting
from wheelhop.ocp.optimal.optimal_control import OCPSolution
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.settings import ControlLimits, ControlWeights

#: The shortest phase [s].
MIN_PHASE = 5e-4


@dataclass(frozen=True)
class Phase:
    """One phase: its contact state, whether its start and end are free switch instants, how a
    flight is held (``"dz"``: the wheel above the road; ``"Q"``: the tyre unloaded), and its
    number of intervals."""

    state: ContactState
    start: float
    end: float
    free_start: bool
    free_end: bool
    flight_kind: str
    intervals: int


def phases_of(sol: OCPSolution, plant: Plant, eps: float, kinks: list[float], dt: float) -> list[Phase]:
    """The phases of a smooth hybrid solution: its switches (sign changes of min(k2 dz, Q)) and
    the road's kinks split the horizon; each phase gets about duration / dt intervals."""
    U = np.append(sol.U[0], sol.U[0, -1])
    out = plant.evaluate(sol.X, U, sol.t, eps)
    k2 = plant.params.vehicle.k2
    g = np.minimum(k2 * out["dz"], out["Q_if_contact"])
    switches = []
    for k in range(g.size - 1):
        if (g[k] > 0) != (g[k + 1] > 0):
            switches.append(float(sol.t[k] + (sol.t[k + 1] - sol.t[k]) * g[k] / (g[k] - g[k + 1])))
    fixed = [t for t in kinks if sol.t[0] < t < sol.t[-1] and all(abs(t - s) > 2 * MIN_PHASE for s in switches)]
    marks = sorted([(t, True) for t in switches] + [(t, False) for t in fixed])
    bounds = [(float(sol.t[0]), False), *marks, (float(sol.t[-1]), False)]
    phases = []
    for (a, free_a), (b, free_b) in zip(bounds[:-1], bounds[1:]):
        inside = (sol.t > a) & (sol.t < b)
        mid = 0.5 * (a + b)
        state = ContactState.CONTACT if np.interp(mid, sol.t, g) > 0 else ContactState.FLIGHT
        kind = "dz" if not inside.any() or np.median(out["dz"][inside]) <= 0 else "Q"
        phases.append(Phase(state, a, b, free_a, free_b, kind, max(2, int(round((b - a) / dt)))))
    return phases


def solve_multiphase(
    plant: Plant, phases: list[Phase], X_guess: np.ndarray, t_guess: np.ndarray, U_guess: np.ndarray,
    limits: ControlLimits, weights: ControlWeights, substeps: int = 3,
) -> tuple[OCPSolution, list[tuple[float, str]]]:  # fmt: skip
    """Solve the multi-phase OCP (see the module docstring); returns the solution on the nodes of
    all phases (the nodes where phases meet appear once) and its switches (time, name).

    Raises
    ------
    InfeasibleError
        If IPOPT does not succeed.
    """
    opti = ca.Opti()
    q = plant.q
    nx = plant.nx
    dynamics = {s: plant.in_state(s) for s in ContactState}
    disc = MultipleShooting(substeps)
    x, u, t, h, qs = ca.SX.sym("x", nx), ca.SX.sym("u"), ca.SX.sym("t"), ca.SX.sym("h"), ca.SX.sym("q", q.size)
    steps = {}
    for s, (f, outputs) in dynamics.items():
        interval = disc.interval(f, x, u, ca.SX(0, 1), t, h, qs)
        points = [(x, t)] + interval.interior
        values = []
        for xi, ti in points:
            acc, Q, Q_raw, travel, dz, _ = outputs(xi, u, ti, qs)
            values.append(ca.vertcat(travel - plant.static_travel(qs), Q_raw, dz))
        acc, Q, _, _, _, _ = outputs(x, u, t, qs)
        r = ca.vertcat(acc, np.sqrt(weights.w_u) * u, np.sqrt(weights.w_Q) * (Q - plant.static_load(qs)))
        steps[s] = ca.Function(f"step_{s.label}", [x, u, t, h, qs], [interval.x_end, ca.horzcat(*values), ca.sumsqr(r)])
    guards = dynamics[ContactState.CONTACT][1]
    times: list[ca.MX] = []
    for j, ph in enumerate(phases):
        if j == 0:
            times.append(ca.MX(ph.start))
        times.append(opti.variable() if ph.free_end else ca.MX(ph.end))
        if ph.free_end:
            opti.set_initial(times[-1], ph.end)
    x_start = opti.variable(nx)
    opti.subject_to(x_start == plant.x0)
    opti.set_initial(x_start, plant.x0)
    cost = 0
    node_X, node_U, node_t = [x_start], [], [times[0]]
    switches: list[tuple[ca.MX, str]] = []
    x_k = x_start
    for j, ph in enumerate(phases):
        T0, T1 = times[j], times[j + 1]
        if ph.free_start or ph.free_end:
            opti.subject_to(T1 - T0 >= MIN_PHASE)
        K = ph.intervals
        hj = (T1 - T0) / K
        Xj = opti.variable(nx, K)
        Vj = opti.variable(1, K)
        tg = np.linspace(ph.start, ph.end, K + 1)
        opti.set_initial(Xj, np.array([np.interp(tg[1:], t_guess, X_guess[i]) for i in range(nx)]))
        opti.set_initial(Vj, np.interp(tg[:-1], t_guess[:-1], U_guess) / limits.u_max)
        opti.subject_to(opti.bounded(-1.0, Vj, 1.0))
        tk = T0 + hj * ca.DM(np.arange(K)).T
        x_prev = ca.horzcat(x_k, Xj[:, :-1])
        x_end, values, L = steps[ph.state].map(K)(x_prev, limits.u_max * Vj, tk, hj, q)
        opti.subject_to(x_end == Xj)
        cost = cost + hj * ca.sum2(L)
        travel = values[0, :]
        opti.subject_to(opti.bounded(-limits.travel_max, travel, limits.travel_max))
        # Within the phase its mode holds (the interior points; the ends are the switch rows).
        Q_rows = values[1, :]
        inner = list(range(1, Q_rows.size2())) if j else list(range(Q_rows.size2()))
        if ph.state is ContactState.CONTACT:
            opti.subject_to(Q_rows[:, inner] / plant.Q0 >= 0.0)
        if ph.free_end:
            _, Q_end, Q_raw_end, _, dz_end, _ = guards(Xj[:, -1], limits.u_max * Vj[:, -1], T1, q)
            if ph.state is ContactState.CONTACT:
                opti.subject_to(Q_raw_end / plant.Q0 == 0.0)
                switches.append((T1, "lift-off"))
            else:
                opti.subject_to((dz_end if ph.flight_kind == "dz" else Q_raw_end / plant.Q0) == 0.0)
                switches.append((T1, "touch-down"))
        node_X.append(Xj)
        node_U.append(Vj)
        node_t.append(tk[:, 1:] if K > 1 else ca.MX(1, 0))
        node_t.append(T1)
        x_k = Xj[:, -1]
    x_last = x_k
    cost = cost + weights.w_T * (plant.energy(x_last) - plant.E0)
    opti.minimize(cost)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": 1e-8, "max_iter": 500, "mu_strategy": "adaptive"})
    started = time.perf_counter()
    try:
        with native_stderr_silenced(stdout=True):
            sol = opti.solve()
    except RuntimeError:
        raise InfeasibleError(f"the multi-phase OCP did not converge: {opti.stats().get('return_status')}") from None
    stats = sol.stats()
    X = np.column_stack([np.atleast_2d(sol.value(v)).reshape(nx, -1) for v in node_X])
    U = np.concatenate([np.atleast_1d(sol.value(v)).ravel() for v in node_U]) * limits.u_max
    t_nodes = np.concatenate([np.atleast_1d(sol.value(v)).ravel() for v in node_t])
    events = [(float(sol.value(tt)), name) for tt, name in switches]
    solution = OCPSolution(
        t=t_nodes, X=X, U=U[None, :], cost=float(sol.value(cost)), status=str(stats.get("return_status")),
        iterations=int(stats.get("iter_count", -1)), solve_time=time.perf_counter() - started, max_violation=0.0,
        discretisation=f"multi-phase {disc.name}",
    )  # fmt: skip
    return solution, events
