"""Frequency responses against the steady state of time simulations with a sinusoidal road."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelhop.analysis.studies.frequency import frequency_response, peaks
from wheelhop.model import Parameters, Scenario, simulate, static_state
from wheelhop.model.linearise import linearise
from wheelhop.model.physics.roads import Sine

AMPLITUDE = 1e-3  # [m]: small enough for the linear regime


@pytest.mark.parametrize("f_hz", [1.0, 1.85, 6.0, 31.0])
def test_response_equals_simulated_steady_state(paper: Parameters, f_hz: float) -> None:
    """Bonded simulation over a sine road; least-squares fit of the steady-state sinusoid; the
    complex amplitude per metre of road equals H(j 2 pi f) within 0.5 %."""
    params = paper
    V = Scenario().V
    result = simulate(params, Scenario(tmax=16.0, road=Sine(AMPLITUDE, V / f_hz, 0.0)), contact="bonded")
    st = static_state(params)
    H = frequency_response(linearise(params), np.array([f_hz]))
    signals = {
        "body_acc": result.body_acc,
        "Q_dyn": result.Q - st.Q0,
        "travel": result.q[:, 0] - result.q[:, 1] - (st.q0[0] - st.q0[1]),
        "tyre_deflection": result.dz - st.dz0,
    }
    keep = result.t > 10.0  # the body mode (decay rate 1.25 1/s) has settled
    w = 2 * math.pi * f_hz
    basis = np.column_stack([np.sin(w * result.t[keep]), np.cos(w * result.t[keep]), np.ones(keep.sum())])
    for name, y in signals.items():
        (a, b, _), *_ = np.linalg.lstsq(basis, y[keep], rcond=None)
        # road height A sin(wt) -> output Im(H A e^{iwt}) = A (Re H sin + Im H cos)
        simulated = complex(a, b) / AMPLITUDE
        assert abs(simulated - H[name][0]) <= 5e-3 * abs(H[name][0]), name


def test_low_frequency_limits(paper: Parameters) -> None:
    """Far below the body mode the car follows the road: travel and tyre deflection vanish like
    omega^2, the body acceleration tends to omega^2 z (down positive, road up positive: in phase)."""
    H = frequency_response(linearise(paper), np.array([0.01]))
    w = 2 * math.pi * 0.01
    assert H["body_acc"][0] == pytest.approx(w**2, rel=1e-3)
    assert abs(H["travel"][0]) < 1e-3 and abs(H["tyre_deflection"][0]) < 1e-3


def test_peaks_are_interior_maxima() -> None:
    f = np.linspace(1.0, 10.0, 91)
    resonance = 1.0 / np.abs(4.0**2 - f**2 + 0.5j * f)  # one peak near 4 Hz
    found = peaks(f, resonance)
    assert len(found) == 1 and found[0][0] == pytest.approx(4.0, abs=0.1)
    assert peaks(f, f) == [] and peaks(f, 1.0 / f) == []  # monotone: the maximum is at an end
