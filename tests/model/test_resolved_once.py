"""A run resolves its derived values once: the static state (section 3.4) is solved once per
simulate, whichever solver the choice takes (the choice's eigenvalues, the initial state and the
exponential integrator's linear part share it)."""

from __future__ import annotations

import pytest

import wheelhop.model.solvers.problem as problem_module
from wheelhop.model import IDAS, Cache, Parameters, Scenario, Structure, from_kmh, simulate


@pytest.mark.parametrize(("N", "solver"), [(2, None), (20, None), (2, IDAS())])
def test_one_simulate_solves_the_static_state_once(N: int, solver: object, monkeypatch: pytest.MonkeyPatch) -> None:
    calls = []
    solve = problem_module.static_state
    monkeypatch.setattr(problem_module, "static_state", lambda params, model: calls.append(params) or solve(params, model))
    result = simulate(Parameters(), Scenario(V=from_kmh(20), tmax=0.3), structure=Structure(N=N), solver=solver, cache=Cache())
    assert len(calls) == 1, result.stats.get("scheme")
    simulate(Parameters().with_values(m1=300.0), Scenario(V=from_kmh(20), tmax=0.3), structure=Structure(N=N), solver=solver, cache=Cache())
    assert len(calls) == 2  # another parameter set: solved again, not taken from the first
