"""The paper's own solution procedure (section 3.5, steps 1-11), as a second, independent solver.

Fixed steps of length dt with the classical fourth-order Runge-Kutta method. As in steps 7 and 10,
the contact state s and the patch length (hence I_0, I_k and mu_k) are evaluated at the start of a
step and held during it; the road input is evaluated at each Runge-Kutta stage. After each step
the contact law's guard is evaluated at the new state (step 10) and s is flipped if it is not
positive. No switch is located inside a step and the integration does not stop at the road's
kinks, so the procedure is first-order accurate where either matters; it converges to the IDAS
solution as dt -> 0 (see the tests).

The paper leaves open whether the excitation F_i of step 7 is also held over the step; holding
it would make the method first-order everywhere, so the road is evaluated at the stage times.
"""

from __future__ import annotations

import functools
import math
import time

import casadi as ca
import numpy as np

from wheelhop.model.errors import SolverError
from wheelhop.model.events import SWITCH_NAMES, Event, EventKind
from wheelhop.model.parameters import Parameters
from wheelhop.model.problem import Problem, base_vector, problem_for
from wheelhop.model.result import SimulationResult
from wheelhop.model.roads import ParabolicBump, RoadProfile
from wheelhop.model.statics import static_state

# A displacement beyond this [m] means the explicit scheme has gone unstable.
_DIVERGED = 1e3


@functools.lru_cache(maxsize=16)
def _step_function(problem: Problem) -> ca.Function:
    """One RK4 step: ``z_next = step(z, t, base, u, h)`` with z = [x; integrals; s]."""
    nx = problem.x.numel()
    frozen = ca.SX.sym("dC2")
    xdot, quad = problem.frozen_patch_dynamics(problem.t, frozen)
    rate = ca.Function("rate", [problem.t, problem.x, problem.s, problem.u, problem.base, frozen], [xdot, quad])
    patch = ca.Function("patch", [problem.t, problem.x, problem.s, problem.u, problem.base], [problem.patch_squared(problem.t)])
    guard = problem.guard_function()
    nq = quad.numel()
    z = ca.SX.sym("z", nx + nq + 1)
    t, h, u = ca.SX.sym("t"), ca.SX.sym("h"), ca.SX.sym("u")
    base = ca.SX.sym("base", problem.n_base)
    x, q, s = z[:nx], z[nx : nx + nq], z[nx + nq]
    dC2 = patch(t, x, s, u, base)
    k1, j1 = rate(t, x, s, u, base, dC2)
    k2, j2 = rate(t + h / 2, x + h / 2 * k1, s, u, base, dC2)
    k3, j3 = rate(t + h / 2, x + h / 2 * k2, s, u, base, dC2)
    k4, j4 = rate(t + h, x + h * k3, s, u, base, dC2)
    x_next = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    q_next = q + h / 6 * (j1 + 2 * j2 + 2 * j3 + j4)
    if problem.law.switching:
        s_next = ca.if_else(guard(t + h, x_next, s, base) <= 0.0, 1.0 - s, s)
    else:
        s_next = s
    return ca.Function("rk4_step", [z, t, base, u, h], [ca.vertcat(x_next, q_next, s_next)])


def simulate_paper_rk4(params: Parameters, road: RoadProfile | None = None, contact: str = "paper") -> SimulationResult:
    """Run the paper's procedure with step ``params.run.dt`` (also the output step).

    Parameters
    ----------
    params : Parameters
        Parameters; ``params.run.dt`` is the Runge-Kutta step [s].
    road : RoadProfile, optional
        Road profile; default the paper's parabolic bump.
    contact : {"paper", "unilateral", "bonded"}
        Contact law whose guard is checked after each step.

    Raises
    ------
    SolverError
        If the explicit scheme diverges (dt too large for the beam's highest mode).
    """
    started = time.perf_counter()
    road = road or ParabolicBump.from_parameters(params)
    run = params.run
    road.check_covers(run.V * run.tmax)
    problem = problem_for(params, road, contact)
    model = problem.model
    base = base_vector(params, road, model)
    step = _step_function(problem)
    nx = problem.x.numel()
    n_full = int(math.floor(run.tmax / run.dt * (1.0 + 1e-12)))
    times = run.dt * np.arange(n_full + 1)
    nq = step.size1_in(0) - nx - 1
    z0 = np.concatenate([static_state(params, model).x0, np.zeros(nq), [1.0]])
    Z = np.array(step.mapaccum("paper_rk4", n_full)(z0, times[None, :-1], base, 0.0, run.dt))
    Z = np.column_stack([z0, Z])
    if times[-1] < run.tmax * (1.0 - 1e-12):
        last = np.array(step(Z[:, -1], times[-1], base, 0.0, run.tmax - times[-1])).ravel()
        Z = np.column_stack([Z, last])
        times = np.append(times, run.tmax)
    finite = np.isfinite(Z).all(axis=0) & (np.abs(Z[:nx]).max(axis=0) < _DIVERGED)
    if not finite.all():
        k = int(np.argmax(~finite))
        raise SolverError(
            f"the paper's RK4 procedure diverged with dt = {run.dt} s; the beam's highest mode needs a smaller step",
            float(times[k]),
            "contact" if Z[-1, max(k - 1, 0)] > 0.5 else "flight",
        )
    # Output points: every step; at a switch the state appears with the old and the new mode.
    s_seq = Z[-1]
    t_out, cols, events = [], [], []
    for k in range(times.size):
        if k > 0 and s_seq[k] != s_seq[k - 1]:
            t_out.append(times[k])
            cols.append(np.append(Z[:-1, k], s_seq[k - 1]))
            events.append(Event(float(times[k]), EventKind.SWITCH, SWITCH_NAMES[int(s_seq[k - 1] > 0.5)]))
        t_out.append(times[k])
        cols.append(Z[:, k])
    out = np.array(cols)
    t = np.array(t_out)
    X, cumulative, s = out[:, :nx], out[:, nx : nx + nq], out[:, -1]
    return problem.result(
        t,
        X,
        s,
        np.zeros(t.size),
        cumulative,
        base,
        events=events,
        params=params,
        contact=contact,
        method="paper-rk4",
        stats={"dt": run.dt, "steps": int(times.size - 1), "wall_time": time.perf_counter() - started},
        road=road.describe(),
    )
