"""The static correction of the truncated modes (mode-acceleration method, truncation = "static").

The modes above N are kept by their quasi-static response at the contact point, w_r = g_r +
rho_N(d_C) Q, in series with the tyre. Checked against the uncorrected Galerkin series at a large N
(an independent computation: the modes solved as states, not summed), at rest and in motion.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelhop.model import (
    IDAS,
    CompiledRK4,
    GeneralisedAlpha,
    ISO8608Profile,
    PaperRK4,
    ParameterError,
    Parameters,
    Scenario,
    Structure,
    from_kmh,
    simulate,
)
from wheelhop.model.linearise import linearise
from wheelhop.model.physics.statics import static_state


def test_at_rest_the_corrected_deflection_does_not_depend_on_N(paper: Parameters) -> None:
    """With the correction the static deflection under the patch centre is that of all the modes,
    whatever N: it agrees with the uncorrected series solved with 100 modes as states."""
    reference = static_state(paper, Structure(N=100)).wC0
    for N in (0, 1, 5, 20):
        corrected = static_state(paper, Structure(N=N, truncation="static"))
        assert corrected.wC0 == pytest.approx(reference, rel=2e-6), N
        assert corrected.dz0 == pytest.approx(paper.static_deflection)  # the tyre still carries the weight
        plain = static_state(paper, Structure(N=N))
        assert corrected.q0[0] - corrected.q0[1] == pytest.approx(plain.q0[0] - plain.q0[1])  # suspension unchanged
    assert abs(static_state(paper, Structure(N=5)).wC0 / reference - 1.0) > 0.05  # what the correction adds at N = 5


def test_the_residual_state_is_the_series_spring(paper: Parameters) -> None:
    """In contact the tyre force is the series spring's, (w_r - g_r) / rho_N; in flight w_r stays
    at g_r (no load on the truncated modes)."""
    structure = Structure(N=2, truncation="static")
    result = simulate(paper, Scenario(tmax=1.5), structure=structure)
    w_r = result.columns()["w_r"]
    flight = result.s < 0.5
    assert flight.any() and result.lift_offs >= 1
    g_r = w_r[flight]
    assert np.ptp(g_r) < 1e-15 and abs(g_r[0]) < 1e-4  # constant, the truncated modes' self-weight
    contact = ~flight
    rho = (w_r[contact] - g_r[0]) / result.Q[contact]
    loaded = result.Q[contact] > 1000.0
    assert np.all((rho[loaded] > 0) & (rho[loaded] < 1e-7))  # a flexibility [m/N], positive and small


def test_the_correction_brings_a_few_modes_closer_to_many(paper: Parameters) -> None:
    """N = 5 with the correction is closer to N = 20 (uncorrected) than N = 5 without it: the body
    acceleration's gap shrinks by more than half (measured: 73 %), the tyre force's, which is
    mostly the truncated modes' dynamics, by a little (measured: 12 %)."""
    many = simulate(paper, structure=Structure(N=20))
    few = simulate(paper, structure=Structure(N=5))
    corrected = simulate(paper, structure=Structure(N=5, truncation="static"))
    gap = {key: abs(getattr(corrected, key) - getattr(many, key)) / abs(getattr(few, key) - getattr(many, key)) for key in ("acc_rms", "Q_rms")}
    assert gap["acc_rms"] < 0.5 and gap["Q_rms"] < 0.95, gap


@pytest.mark.parametrize("road", ["bump", "iso8608 C"])
def test_twenty_corrected_modes_stand_for_fifty(paper: Parameters, road: str) -> None:
    """The issue's target: N = 20 with the correction within 1e-3 (body acceleration RMS) and 2e-3
    (tyre force RMS) of N = 50, on the paper's case over the bump and its flight (the first
    second: entry at 0.5 s, lift-off 0.65 s, touch-down 0.88 s) and on a class C road at 30 km/h
    (1 s). Measured: 1.3e-5 and 3e-5 over the bump, 3e-7 and 5e-6 on the rough road (over 5 s: 1.4e-5
    and 5e-6, 2e-7 and 8e-6)."""
    scenario = Scenario(tmax=1.0) if road == "bump" else Scenario(V=from_kmh(30.0), tmax=1.0, road=ISO8608Profile("C", from_kmh(30.0) * 1.0 + 1.0))
    reference = simulate(paper, scenario, structure=Structure(N=50))
    corrected = simulate(paper, scenario, structure=Structure(N=20, truncation="static"))
    assert corrected.acc_rms == pytest.approx(reference.acc_rms, rel=1e-3)
    assert corrected.Q_rms == pytest.approx(reference.Q_rms, rel=2e-3)
    assert corrected.lift_offs == reference.lift_offs


def test_solvers_and_analyses_without_the_correction_refuse_it(paper: Parameters) -> None:
    structure = Structure(N=2, truncation="static")
    for run in (
        lambda: simulate(paper, structure=structure, solver=PaperRK4()),
        lambda: simulate(paper, structure=structure, solver=CompiledRK4()),
        lambda: simulate(paper, structure=structure, solver=GeneralisedAlpha(compile=False)),
        lambda: linearise(paper, structure),
    ):
        with pytest.raises(ParameterError, match="^truncation = 'static': is not supported by"):
            run()
    no_damper = dataclasses.replace(paper, vehicle=dataclasses.replace(paper.vehicle, c2=0.0))
    with pytest.raises(ParameterError, match="^c2 = 0.0: must be > 0 with truncation = 'static'"):
        simulate(no_damper, structure=structure, solver=IDAS())
    with pytest.raises(ParameterError, match="^c2 = 0.0: must be > 0 with truncation = 'static'"):
        simulate(no_damper, structure=structure)  # the default solver too, before it looks at the model
    with pytest.raises(ParameterError, match="truncation = 'clamped': must be one of dropped, static"):
        Structure(truncation="clamped")
