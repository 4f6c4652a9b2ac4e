"""The solver protocol: the registry of solvers by name, capabilities and the one refusal, solvers
defined outside the package running through ``simulate``, the one selection policy."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca
import numpy as np
import pytest

from wheelhop.model import IDAS, ParameterError, Parameters, Scenario, Structure, simulate
from wheelhop.model.solvers.base import SOLVERS, Capability, Run, SchemeFacts, Stepper
from wheelhop.model.solvers.choose import EXPONENTIAL_DT, Auto, select
from wheelhop.model.solvers.compiled import CompiledStepper
from wheelhop.model.solvers.hybrid import HybridSolver

NAMES = ("auto", "idas", "cvodes", "exponential", "compiled", "compiled-rk4", "generalised-alpha", "paper-rk4")


def test_every_solver_is_registered_under_its_name() -> None:
    assert SOLVERS.names()[: len(NAMES)] == NAMES
    for name in NAMES:
        cls = SOLVERS.get(name)
        assert cls.name == name and SOLVERS.name_of(cls()) == name
    assert SOLVERS.get("idas")(rtol=1e-6) == IDAS(rtol=1e-6)
    with pytest.raises(ParameterError, match="^method = 'euler': must be one of auto, idas, cvodes"):
        SOLVERS.get("euler")


@dataclass(frozen=True)
class LooseIDAS(HybridSolver):
    """A thin solver of a user's: IDAS at looser tolerances, switches by the output-grid check."""

    name: ClassVar[str] = "loose-idas"

    def stepper(self, run: Run) -> Stepper:
        return IDAS(rtol=1e-6, atol=1e-8, chunk=self.chunk).stepper(run)


class MidpointStepper(CompiledStepper):
    """The explicit midpoint rule, ``substeps`` steps per output step, in CasADi's virtual machine."""

    def __init__(self, problem: object, dt: float, substeps: int, chunk: int) -> None:
        super().__init__(problem, dt)
        P, xdot, _, quad = self.interval
        nx, nq, nP = self.nx, quad.numel(), P.numel()
        f = ca.Function("rate", [problem.x, problem.t, P], [xdot, quad])  # type: ignore[attr-defined]
        xq, Ph = ca.MX.sym("xq", nx + nq + 1), ca.MX.sym("ph", nP + 1)
        h, xk, tk = Ph[nP], xq[:nx], xq[nx + nq]
        k1, _ = f(xk, tk, Ph[:nP])
        k2, j2 = f(xk + 0.5 * h * k1, tk + 0.5 * h, Ph[:nP])
        steps = ca.Function("midpoint", [xq, Ph], [ca.vertcat(xk + h * k2, xq[nx : nx + nq] + h * j2, tk + h)]).mapaccum("steps", substeps)
        x0, Pm, xm, PH = ca.MX.sym("x0", nx), ca.MX.sym("p", nP), ca.MX.sym("xm", nx + nq + 1), ca.MX.sym("pH", nP + 1)
        advance = ca.Function("advance", [xm, Pm], [steps(xm, ca.vertcat(Pm, dt / substeps))[:, -1]])
        end = steps(ca.vertcat(x0, ca.MX.zeros(nq), PH[nP - 2]), ca.vertcat(PH[:nP], PH[nP] / substeps))[:, -1]
        step_h = ca.Function("step_h", [x0, PH], [end[:nx], end[nx : nx + nq]], ["x0", "p"], ["xf", "qf"])
        self.build(advance, step_h, ca.vertcat(x0, ca.MX.zeros(nq), Pm[nP - 2]), x0, Pm, 0, chunk, "midpoint", compile=False)


@dataclass(frozen=True)
class Midpoint(HybridSolver):
    """A fixed-step explicit scheme of a user's, second order."""

    name: ClassVar[str] = "midpoint"
    substeps: int = 4

    def stepper(self, run: Run) -> Stepper:
        return run.cache.get(("midpoint", *run.problem.key, run.dt, self), lambda: MidpointStepper(run.problem, run.dt, self.substeps, self.chunk))


def test_solvers_defined_here_run_through_simulate(paper: Parameters, registered) -> None:  # type: ignore[no-untyped-def]
    """Registered as a built-in one is, each runs through ``simulate``: the thin IDAS as IDAS with
    its settings does (the same integrators and loop: bit for bit), the midpoint rule converging
    at its second order to IDAS at a tight tolerance (rigid road, the bump and its flight)."""
    registered(SOLVERS, LooseIDAS.name, LooseIDAS)  # for this test only
    registered(SOLVERS, Midpoint.name, Midpoint)
    scenario, structure = Scenario(tmax=1.0), Structure(N=0)
    mine = simulate(paper, scenario, structure=structure, solver=SOLVERS.get("loose-idas")())
    theirs = simulate(paper, scenario, structure=structure, solver=IDAS(rtol=1e-6, atol=1e-8, events="chunked"))
    assert mine.method == "loose-idas" and mine.solver["name"] == "loose-idas" and np.array_equal(mine.x, theirs.x)
    reference = simulate(paper, scenario, structure=structure, solver=IDAS(rtol=1e-12, atol=1e-14))
    errors = []
    for substeps in (4, 8):
        run = simulate(paper, scenario, structure=structure, solver=SOLVERS.get("midpoint")(substeps=substeps))
        assert run.method == "midpoint" and run.lift_offs == reference.lift_offs >= 1
        errors.append(abs(run.Q_rms - reference.Q_rms))
    assert 1.7 < math.log2(errors[0] / errors[1]) < 2.3, errors
    # What a user's solver lacks is refused by the one check, which lists the solvers that can.
    with pytest.raises(
        ParameterError, match="^truncation = 'static': is not supported by Midpoint: use Auto, IDAS or CVODES, or truncation = 'dropped'$"
    ):
        simulate(paper, scenario, structure=Structure(N=1, truncation="static"), solver=Midpoint())


def test_the_capabilities_and_their_refusals(paper: Parameters) -> None:
    from wheelhop.model import CompiledRK4, Exponential, GeneralisedAlpha, PaperRK4, Span, Traffic, simulate_crossing

    assert Capability.STATIC_CORRECTION in IDAS.capabilities and Capability.STATIC_CORRECTION not in Exponential.capabilities
    assert Capability.COMPILED in CompiledRK4.capabilities and Capability.CROSSINGS in Auto.capabilities
    assert PaperRK4.capabilities == frozenset() and Capability.LINEAR_PART in Exponential.capabilities
    assert PaperRK4().describe()["locates_switches"] is False and GeneralisedAlpha().describe()["compiled"] is True
    static = Structure(N=2, truncation="static")
    for solver, why in ((Exponential(), "its residual state has no linear model of its own"), (PaperRK4(), "its fixed step is unstable")):
        with pytest.raises(ParameterError, match=f"^truncation = 'static': is not supported by {type(solver).__name__} \\({why}"):
            simulate(paper, Scenario(tmax=0.1), structure=static, solver=solver)
    with pytest.raises(ParameterError, match="^solver = 'paper-rk4': is not supported by PaperRK4 .*: use Auto, IDAS, CVODES or Exponential$"):
        simulate_crossing(Span(), Traffic(), solver=PaperRK4())


def test_one_policy_for_the_quarter_car_and_the_crossing() -> None:
    """The rules of :func:`select`: stiff -> IDAS; fast modes (more than 2 rad per output step),
    output step up to 1 ms and a linear part that serves -> exponential; Adams otherwise. A
    crossing's modes count as fast, so it takes the exponential integrator but for a moving mass
    or above 1 ms."""
    settings = Auto(rtol=1e-7)
    crossing = SchemeFacts(0.0, math.inf, "the span's modes exact")
    cases = [
        (SchemeFacts(2e5, 4e3, "stiff"), 1e-3, "idas", "IDAS, BDF (stiff"),
        (SchemeFacts(100.0, 4e3, "fast"), 1e-3, "exponential", "exponential, ETDRK4, 2 steps per output step (fast modes"),
        (SchemeFacts(100.0, 1e3, "slow"), 1e-3, "cvodes", "CVODES, Adams with functional iteration (oscillatory"),
        (SchemeFacts(100.0, 4e3, "fast", "no linear part"), 1e-3, "cvodes", "CVODES, Adams (no linear part"),
        (crossing, 1e-3, "exponential", "exponential"),
        (crossing, 2 * EXPONENTIAL_DT, "cvodes", "CVODES, Adams (output step 0.002 s above 0.001 s"),
        (SchemeFacts(0.0, math.inf, "", "a moving mass couples the modes' inertia"), 1e-3, "cvodes", "CVODES, Adams (a moving mass"),
    ]
    for facts, dt, name, why in cases:
        solver, reason = select(facts, dt, settings)
        assert solver.name == name and reason.startswith(why), (facts, reason)
        if name != "exponential":
            assert solver.rtol == 1e-7  # the settings are passed on
    assert select(crossing, 1e-3, settings)[0].chunk == settings.chunk


def test_a_run_holds_the_blas_to_one_thread_and_gives_it_back(paper: Parameters) -> None:
    """Inside a run (seen from its progress callback) every BLAS runs one thread; after it, the
    caller's setting is back."""
    from threadpoolctl import threadpool_info, threadpool_limits

    with threadpool_limits(limits=2, user_api="blas"):
        before = [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]
        seen: list[int] = []
        simulate(
            paper,
            Scenario(tmax=0.05),
            structure=Structure(N=14),
            progress=lambda t: seen.extend(i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"),
        )
        after = [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]
    assert seen and set(seen) == {1}
    assert after == before
