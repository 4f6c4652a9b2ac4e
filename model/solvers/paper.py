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

import math
import time
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError, SolverError
from wheelhop.model.physics.contact import ContactState
from wheelhop.model.solvers.base import Capability, Run, Solver
from wheelhop.model.solvers.events import Event, EventKind
from wheelhop.model.solvers.problem import DrivenProblem
from wheelhop.model.solvers.result import SimulationResult, assemble_result
from wheelhop.model.solvers.rk4 import rk4

# A displacement beyond this [m] means the explicit scheme has gone unstable.
_DIVERGED = 1e3


def _step_function(problem: DrivenProblem) -> ca.Function:
    """One step of the procedure: ``z_next = step(z, t, base, u, h)`` with z = [x; integrals; s]."""
    nx = problem.x.numel()
    frozen = ca.SX.sym("dC2")
    xdot, quad = problem.frozen_patch_dynamics(problem.t, frozen)
    rate = ca.Function("rate", [problem.t, problem.x, problem.s, problem.u, problem.base, frozen], [xdot, quad])
    patch = ca.Function("patch", [problem.t, problem.x, problem.s, problem.u, problem.base], problem.signals_at(["dC2"], problem.t))
    guard = problem.guard_function()
    nq = quad.numel()
    z = ca.SX.sym("z", nx + nq + 1)
    t, h, u = ca.SX.sym("t"), ca.SX.sym("h"), ca.SX.sym("u")
    base = ca.SX.sym("base", problem.n_base)
    x, q, s = z[:nx], z[nx : nx + nq], z[nx + nq]
    dC2 = patch(t, x, s, u, base)
    states, dq = rk4(lambda xk, tk: rate(tk, xk, s, u, base, dC2), x, t, h)
    x_next = states[-1]
    s_next = ca.if_else(guard(t + h, x_next, s, base) <= 0.0, 1.0 - s, s) if problem.contact_law.switching else s
    return ca.Function("paper_step", [z, t, base, u, h], [ca.vertcat(x_next, q + dq, s_next)])


@dataclass(frozen=True)
class PaperRK4(Solver):
    """The paper's fixed-step procedure (see the module docstring).

    Parameters
    ----------
    dt : float, optional
        Runge-Kutta step [s], also the output step; default the scenario's output step.
    """

    name: ClassVar[str] = "paper-rk4"
    capabilities: ClassVar[frozenset[Capability]] = frozenset()
    lacks = {
        Capability.STATIC_CORRECTION: "its fixed step is unstable on the residual state",
        Capability.ACTUATOR: "the paper's procedure has no actuator",
        Capability.CROSSINGS: "the quarter car's own procedure",
    }

    dt: float | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.dt is not None and (isinstance(self.dt, bool) or not isinstance(self.dt, (int, float)) or not self.dt > 0):
            raise ParameterError("dt", self.dt, "must be a number > 0 [s]")

    @checked()
    def integrate(self, run: Run) -> SimulationResult:
        """Run the procedure with step ``dt`` over [0, scenario.tmax] (in one call:
        ``run.progress`` is not called).

        Raises
        ------
        SolverError
            If the explicit scheme diverges (dt too large for the beam's highest mode).
        """
        problem: DrivenProblem = run.problem
        params, scenario = run.params, run.scenario
        started = time.perf_counter()
        dt = self.dt or scenario.dt
        key = ("paper-step", *problem.key)
        step = run.cache.get(key, lambda: _step_function(problem))
        base = problem.base_vector(params, scenario)
        nx = problem.x.numel()
        n_full = int(math.floor(scenario.tmax / dt * (1.0 + 1e-12)))
        times = dt * np.arange(n_full + 1)
        nq = step.size1_in(0) - nx - 1
        z0 = np.concatenate([problem.initial_state(params, scenario, base), np.zeros(nq), [float(ContactState.CONTACT)]])
        Z = np.array(step.mapaccum("paper_rk4", n_full)(z0, times[None, :-1], base, 0.0, dt))
        Z = np.column_stack([z0, Z])
        if times[-1] < scenario.tmax * (1.0 - 1e-12):
            last = np.array(step(Z[:, -1], times[-1], base, 0.0, scenario.tmax - times[-1])).ravel()
            Z = np.column_stack([Z, last])
            times = np.append(times, scenario.tmax)
        finite = np.isfinite(Z).all(axis=0) & (np.abs(Z[:nx]).max(axis=0) < _DIVERGED)
        if not finite.all():
            k = int(np.argmax(~finite))
            raise SolverError(
                f"the paper's RK4 procedure diverged with dt = {dt} s; the beam's highest mode needs a smaller step",
                float(times[k]),
                ContactState.of(Z[-1, max(k - 1, 0)]).label,
            )
        # Output points: every step; at a switch the state appears with the old and the new state.
        states = [ContactState.of(v) for v in Z[-1]]
        t_out, cols, events = [], [], []
        for k in range(times.size):
            if k > 0 and states[k] is not states[k - 1]:
                t_out.append(times[k])
                cols.append(np.append(Z[:-1, k], float(states[k - 1])))
                events.append(Event(float(times[k]), EventKind.SWITCH, states[k - 1].ending))
            t_out.append(times[k])
            cols.append(np.append(Z[:-1, k], float(states[k])))
        out = np.array(cols)
        t = np.array(t_out)
        return assemble_result(
            problem,
            problem.signal_function,
            t=t,
            X=out[:, :nx],
            s=out[:, -1],
            u=np.zeros(t.size),
            cumulative=out[:, nx : nx + nq],
            base=base,
            events=events,
            params=params,
            scenario=scenario,
            solver=self,
            stats={"dt": dt, "steps": int(times.size - 1), "wall_time": time.perf_counter() - started},
        )
