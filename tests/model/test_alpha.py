"""The generalised-alpha step: its published stability property, its convergence order on the
hybrid problem, and its agreement with IDAS."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from wheelhop.model import IDAS, Parameters, Scenario, Structure, simulate
from wheelhop.model.solvers.alpha import GeneralisedAlpha, alpha_coefficients

REFERENCE = IDAS(rtol=1e-10, atol=1e-12)


def amplification(rho_inf: float, h_omega: float) -> np.ndarray:
    """The one-step matrix of the method on q'' = -omega^2 q, derived here from the update formulas
    of Chung & Hulbert (1993) in the state (q, h v, h^2 a), independently of the solver's code."""
    am, af, gamma, beta = alpha_coefficients(rho_inf)
    w2 = h_omega**2
    # Unknowns y1 = (q1, hv1, h^2 a1) from y0 = (q0, hv0, h^2 a0):
    #   q1 = q0 + hv0 + (1/2 - beta) h^2a0 + beta h^2a1
    #   hv1 = hv0 + (1 - gamma) h^2a0 + gamma h^2a1
    #   (1 - am) h^2a1 + am h^2a0 = -w2 ((1 - af) q1 + af q0)
    lhs = np.array([[1.0, 0.0, -beta], [0.0, 1.0, -gamma], [w2 * (1.0 - af), 0.0, 1.0 - am]])
    rhs = np.array([[1.0, 1.0, 0.5 - beta], [0.0, 1.0, 1.0 - gamma], [-w2 * af, 0.0, -am]])
    return np.linalg.solve(lhs, rhs)


@pytest.mark.parametrize("rho_inf", [0.0, 0.5, 0.9, 1.0])
def test_the_spectral_radius_is_rho_inf_at_high_frequency_and_one_at_low(rho_inf: float) -> None:
    radius = lambda hw: float(np.max(np.abs(np.linalg.eigvals(amplification(rho_inf, hw)))))  # noqa: E731
    assert radius(1e8) == pytest.approx(rho_inf, abs=1e-5)
    assert radius(1e-3) == pytest.approx(1.0, abs=1e-6)
    assert all(radius(hw) <= 1.0 + 1e-12 for hw in np.logspace(-2, 4, 60))  # unconditionally stable
    am, af, gamma, beta = alpha_coefficients(rho_inf)
    assert gamma == pytest.approx(0.5 - am + af) and beta == pytest.approx(0.25 * (1.0 - am + af) ** 2)


def test_second_order_convergence_on_the_papers_case(paper: Parameters) -> None:
    """Halving the step quarters the error of Q RMS against IDAS at rtol 1e-10 (measured: 6.5, 1.6,
    0.41 N for 1, 2, 4 steps per output step)."""
    reference = simulate(paper, structure=Structure(N=5), solver=REFERENCE)
    errors = []
    for substeps in (1, 2, 4):
        run = simulate(paper, structure=Structure(N=5), solver=GeneralisedAlpha(substeps=substeps, compile=False))
        assert run.lift_offs == reference.lift_offs
        errors.append(abs(run.Q_rms - reference.Q_rms))
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert all(1.8 < p < 2.2 for p in orders), (errors, orders)


def test_agreement_with_idas_at_twenty_modes(paper: Parameters) -> None:
    """At 16 steps per output step (h omega_max = 0.28 at N = 20) the integrals of the squared
    acceleration and tyre force agree with IDAS to 1e-5 of their values over 5 s and the switch
    times to 0.2 ms (the short first flight is the most sensitive: the modes' phase errors shift
    it). The run stops at 1 s, after the bump and the last touch-down (0.88 s): the integrals'
    errors are made there, so the same absolute error is 5e-5 of the RMS over 1 s (measured over
    5 s: 4.3e-6 and 1.6e-6; over 1 s: 7.1e-6 and 1.1e-5)."""
    scenario = Scenario(tmax=1.0)
    reference = simulate(paper, scenario, structure=Structure(N=20), solver=REFERENCE)
    run = simulate(paper, scenario, structure=Structure(N=20), solver=GeneralisedAlpha(substeps=16, compile=False))
    rel = 1e-5 * 5.0 / scenario.tmax
    assert run.acc_rms == pytest.approx(reference.acc_rms, rel=rel)
    assert run.Q_rms == pytest.approx(reference.Q_rms, rel=rel)
    assert len(run.switches) == len(reference.switches) == 4
    assert max(abs(a.t - b.t) for a, b in zip(run.switches, reference.switches)) < 2e-4


def test_the_compiled_step_is_the_generated_one(paper: Parameters) -> None:
    """Compiled C and CasADi's virtual machine run the same step: the results agree to rounding."""
    compiled = simulate(paper, structure=Structure(N=3), solver=GeneralisedAlpha(substeps=2))
    plain = simulate(paper, structure=Structure(N=3), solver=GeneralisedAlpha(substeps=2, compile=False))
    assert compiled.method == "generalised-alpha"
    np.testing.assert_allclose(compiled.x, plain.x, rtol=0, atol=1e-11)


def test_the_compiled_path_picks_its_scheme_by_the_fastest_eigenvalue(paper: Parameters) -> None:
    """RK4 while it needs at most max_rk4_substeps steps per output step (the paper's case: 2; N = 20:
    32), the implicit step beyond (here N = 20 with the limit at 16); the choice and its reason are
    in the stats."""
    from wheelhop.model import Compiled, CompiledRK4
    from wheelhop.model.solvers.problem import problem_for

    road = Scenario().profile
    for N, limit, kind, steps in ((5, 256, CompiledRK4, "2 steps"), (20, 256, CompiledRK4, "32 steps"), (20, 16, GeneralisedAlpha, "32 steps")):
        problem = problem_for(Structure(N=N)).driven(road)
        chosen, why = Compiled(max_rk4_substeps=limit).choose(problem, paper, 1e-3)
        assert isinstance(chosen, kind) and f"RK4 needs {steps} per output step" in why, why
        # the fastest eigenvalue is the highest beam mode's: sqrt(H_N / (rho h)), Eq. (29) in flight
        r = paper.road
        H = r.kS + r.E * r.h**3 / 12.0 * ((2 * N - 1) * math.pi / r.L) ** 4
        stated = float(why.split("|lambda|max = ")[1].split(" 1/s")[0])
        assert stated == pytest.approx(math.sqrt(H / (r.rho * r.h)), rel=0.02)
    assert json.loads(json.dumps(Compiled().describe()))["alpha"]["name"] == "generalised-alpha"  # settings as JSON
    run = simulate(paper, Scenario(tmax=1.0), structure=Structure(N=2), solver=Compiled())
    assert run.method == "compiled-rk4" and run.stats["scheme"].startswith("compiled RK4")
