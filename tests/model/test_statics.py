"""Static equilibrium, Eqs. (35)-(37)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from wheelhop.model.physics.equations import QuarterCarModel, Structure
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.statics import static_state


@pytest.mark.parametrize("N", [0, 1, 5, 20])
@pytest.mark.parametrize("law", ["uniform", "cosine2"])
def test_static_equilibrium(paper: Parameters, N: int, law: str) -> None:
    params = paper
    model = QuarterCarModel(Structure(N=N, pressure_law=law))
    st = static_state(params, model)
    p = model.parameter_vector(params)
    # K0 q0 = F0, evaluated afresh at the solution (mu_k follows the state).
    K = np.array(model.matrices["K"](st.q0, 1.0, 0.0, p))
    F = np.array(model.matrices["F"](st.q0, 1.0, 0.0, 0.0, 0.0, p)).ravel()
    np.testing.assert_allclose(K @ st.q0, F, rtol=1e-12, atol=1e-9 * np.abs(F).max())
    # At rest the tyre carries the whole weight.
    v = params.vehicle
    assert st.q0[1] - st.wC0 == pytest.approx((v.m1 + v.m2) * params.g / v.k2, rel=1e-12)
    assert st.q0[0] - st.q0[1] == pytest.approx(v.m1 * params.g / v.k1, rel=1e-12)
    # The state is an equilibrium of the right-hand side.
    xdot = np.array(model.rhs(st.x0, 1.0, 0.0, 0.0, 0.0, p)).ravel()
    assert np.abs(xdot).max() < 1e-9
    if N:
        assert st.w0(np.array([params.road.L / 2]))[0] == pytest.approx(st.wC0, rel=1e-13)
        assert st.w0(np.array([0.0, params.road.L])) == pytest.approx([0.0, 0.0], abs=1e-18)


def test_paper_static_values(paper: Parameters) -> None:
    st = static_state(paper)
    assert st.dz0 == pytest.approx(0.024525, rel=1e-12)
    assert st.dC0 == pytest.approx(0.2931, abs=5e-5)
    assert st.I0 == pytest.approx(st.dC0)
    assert st.Q0 == pytest.approx(19620.0)


@pytest.mark.parametrize("N", [1, 5, 12])
def test_beam_frequencies_in_flight_are_exact(paper: Parameters, N: int) -> None:
    """With s = 0 the beam decouples: its modal frequencies equal sqrt(H_k / (rho h))."""
    params = paper
    model = QuarterCarModel(Structure(N=N))
    p = model.parameter_vector(params)
    st = static_state(params, model)
    M = np.array(model.matrices["M"](p))
    K = np.array(model.matrices["K"](st.q0, 0.0, 0.0, p))
    omega2 = np.sort(scipy.linalg.eigh(K[2:, 2:], M[2:, 2:], eigvals_only=True))
    r = params.road
    I = r.b * r.h**3 / 12
    H = np.array([r.kS + r.E * I * (2 * k - 1) ** 4 * math.pi**4 / (r.b * r.L**4) for k in range(1, N + 1)])
    np.testing.assert_allclose(np.sqrt(omega2), np.sqrt(np.sort(H) / (r.rho * r.h)), rtol=1e-13)
