"""The default solver: CVODES's Adams method for an oscillatory model, the exponential integrator
where its modes are fast, IDAS's BDF for a stiff one, chosen from the linear model's eigenvalues,
and (Adams) as accurate as IDAS against a tight reference (the exponential's accuracy:
tests/model/test_exponential.py)."""

from __future__ import annotations

import pytest

from wheelhop.model import IDAS, Auto, Parameters, Scenario, Structure, simulate
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.baselines import Skyhook
from wheelhop.ocp.settings import TIGHT_LIMITS

TIGHT = IDAS(rtol=1e-12, atol=1e-14)


def test_the_choice_follows_the_spectrum(paper: Parameters) -> None:
    """The beam modes are oscillatory (Adams); the static correction's residual state decays within
    an output step and faster than any mode (BDF)."""
    plain = simulate(paper, Scenario(tmax=0.5), structure=Structure(N=5))
    assert plain.method == "cvodes" and plain.stats["scheme"].startswith("CVODES, Adams with functional iteration (oscillatory")
    stiff = simulate(paper, Scenario(tmax=0.5), structure=Structure(N=5, truncation="static"), solver=Auto())
    assert stiff.method == "idas" and stiff.stats["scheme"].startswith("IDAS, BDF (stiff: fastest real part")
    # N = 20: the fastest mode turns 4.4 rad per output step; 1.1 at N = 10.
    fast = simulate(paper, Scenario(tmax=0.5), structure=Structure(N=20))
    assert fast.method == "exponential" and fast.stats["scheme"].startswith("exponential, ETDRK4, 2 steps per output step (fast modes")
    assert simulate(paper, Scenario(tmax=0.5), structure=Structure(N=10)).method == "cvodes"


@pytest.mark.parametrize("case", ["paper", "skyhook"])
def test_as_accurate_as_idas_against_a_tight_reference(paper: Parameters, case: str) -> None:
    """Measured: the paper's case, both within 1e-8 of IDAS at rtol 1e-12; a skyhook run (a stop at
    every 10 ms sample), IDAS +3.0e-7 and the Adams method -1.7e-7 in the acceleration RMS."""
    structure = Structure(N=5) if case == "paper" else Structure(N=0)
    scenario = Scenario() if case == "paper" else Scenario(tmax=2.5).with_values(hE=0.03)
    actuator = None if case == "paper" else Skyhook(ControlCase.build(paper, scenario, structure, TIGHT_LIMITS))
    run = lambda solver: simulate(paper, scenario, structure=structure, actuator=actuator, solver=solver)  # noqa: E731
    reference, idas, auto = run(TIGHT), run(IDAS()), run(Auto())
    assert auto.method == "cvodes"
    for key in ("acc_rms", "Q_rms"):
        err_idas = abs(getattr(idas, key) / getattr(reference, key) - 1.0)
        err_auto = abs(getattr(auto, key) / getattr(reference, key) - 1.0)
        assert err_auto < max(2.0 * err_idas, 2e-8), (key, err_auto, err_idas)
    assert [e.t for e in auto.switches] == pytest.approx([e.t for e in reference.switches], abs=1e-6)
