"""The symbolic matrices of Eqs. (31)-(34) against matrices written out by hand in numpy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.equations import MODEL_PARAMETERS, QuarterCarModel, Structure, beam_deflection
from wheelhop.model.physics.parameters import Parameters


def mu_by_quadrature(params: Parameters, dz: float, s: float, N: int, width: float) -> np.ndarray:
    """mu_k = 2 s I_k / (I_0 w L) (Eq. 27) with I_k from quadrature of Eq. (22), uniform law."""
    L, r0 = params.road.L, params.vehicle.r0
    d = 2 * math.sqrt(r0**2 - (r0 - dz) ** 2)
    out = []
    for k in range(1, N + 1):
        Ik, _ = quad(lambda x, k=k: math.sin((2 * k - 1) * math.pi * x / L), (L - d) / 2, (L + d) / 2, epsabs=1e-15)
        out.append(2 * s * Ik / (d * width * L))
    return np.array(out)


def hand_matrices(params: Parameters, q: np.ndarray, s: float, rC: float, rCd: float, width: float):
    """Eqs. (30)-(34) for N = 3, typed in from the paper (C's first rows corrected as in the notes)."""
    v, r, g = params.vehicle, params.road, params.g
    m1, k1, c1, m2, k2, c2 = v.m1, v.k1, v.c1, v.m2, v.k2, v.c2
    wC = q[2] - q[3] + q[4]
    dz = q[1] - wC - rC
    mu1, mu2, mu3 = mu_by_quadrature(params, dz, s, 3, width)
    I = r.b * r.h**3 / 12
    H1, H2, H3 = (r.kS + r.E * I * (2 * k - 1) ** 4 * math.pi**4 / (r.b * r.L**4) for k in (1, 2, 3))
    rh, cS = r.rho * r.h, r.cS
    M = np.diag([m1, m2, rh, rh, rh])
    C = np.array(
        [
            [c1, -c1, 0, 0, 0],
            [-c1, c1 + s * c2, -s * c2, s * c2, -s * c2],
            [0, -mu1 * c2, cS + mu1 * c2, -mu1 * c2, mu1 * c2],
            [0, -mu2 * c2, mu2 * c2, cS - mu2 * c2, mu2 * c2],
            [0, -mu3 * c2, mu3 * c2, -mu3 * c2, cS + mu3 * c2],
        ]
    )
    K = np.array(
        [
            [k1, -k1, 0, 0, 0],
            [-k1, k1 + s * k2, -s * k2, s * k2, -s * k2],
            [0, -mu1 * k2, H1 + mu1 * k2, -mu1 * k2, mu1 * k2],
            [0, -mu2 * k2, mu2 * k2, H2 - mu2 * k2, mu2 * k2],
            [0, -mu3 * k2, mu3 * k2, -mu3 * k2, H3 + mu3 * k2],
        ]
    )
    e = k2 * rC + c2 * rCd
    rgh = r.rho * g * r.h
    F = np.array([m1 * g, m2 * g + s * e, 4 * rgh / math.pi - mu1 * e, 4 * rgh / (3 * math.pi) - mu2 * e, 4 * rgh / (5 * math.pi) - mu3 * e])
    return M, C, K, F


STATE = np.array([0.081, 0.0262, 4.1e-4, -6.3e-5, 1.7e-4])
RATES = np.array([0.31, -0.52, 0.011, -0.004, 0.0021])


@pytest.mark.parametrize("s", [0.0, 1.0])
@pytest.mark.parametrize("load_width", ["paper", "consistent"])
def test_matrices_match_hand_written_eqs_31_to_34(paper: Parameters, s: float, load_width: str) -> None:
    params = paper
    model = QuarterCarModel(Structure(N=3, load_width=load_width))
    p = model.parameter_vector(params)
    rC, rCd = -0.012, 0.8
    width = params.vehicle.bL if load_width == "paper" else params.road.b
    M, C, K, F = hand_matrices(params, STATE, s, rC, rCd, width)
    f = model.matrices
    np.testing.assert_allclose(np.array(f["M"](p)), M, rtol=1e-14)
    np.testing.assert_allclose(np.array(f["C"](STATE, s, rC, p)), C, rtol=1e-11, atol=1e-9)
    np.testing.assert_allclose(np.array(f["K"](STATE, s, rC, p)), K, rtol=1e-11, atol=1e-6)
    np.testing.assert_allclose(np.array(f["F"](STATE, s, rC, rCd, 0.0, p)).ravel(), F, rtol=1e-11)


@pytest.mark.parametrize("N", [0, 1, 3, 8])
@pytest.mark.parametrize("s", [0.0, 1.0])
def test_rhs_equals_matrix_form(paper: Parameters, N: int, s: float) -> None:
    """The structured right-hand side equals M^-1 (F + B_u u - C qd - K q)."""
    params = paper
    model = QuarterCarModel(Structure(N=N, pressure_law="parabola"))
    p = model.parameter_vector(params)
    rng = np.random.default_rng(N)
    q = np.concatenate([[0.08, 0.027], 1e-4 * rng.standard_normal(N)])
    qd = rng.standard_normal(N + 2) * 0.1
    rC, rCd, u = -0.01, 0.4, 350.0
    f = model.matrices
    M = np.array(f["M"](p))
    C = np.array(f["C"](q, s, rC, p))
    K = np.array(f["K"](q, s, rC, p))
    F = np.array(f["F"](q, s, rC, rCd, u, p)).ravel()
    qdd = np.linalg.solve(M, F - C @ qd - K @ q)
    xdot = np.array(model.rhs(np.concatenate([q, qd]), s, rC, rCd, u, p)).ravel()
    np.testing.assert_allclose(xdot[: N + 2], qd, rtol=0, atol=0)
    np.testing.assert_allclose(xdot[N + 2 :], qdd, rtol=1e-10, atol=1e-9)


def test_beam_modes_in_flight_follow_damped_oscillator(paper: Parameters) -> None:
    """With s = 0 each beam mode obeys rho h T'' + cS T' + H_k T = 4 rho g h / ((2k-1) pi): the
    right-hand side evaluated on the closed-form solution equals its time derivative."""
    params = paper
    model = QuarterCarModel(Structure(N=2))
    p = model.parameter_vector(params)
    r, g = params.road, params.g
    I = r.b * r.h**3 / 12
    for k in (1, 2):
        H = r.kS + r.E * I * (2 * k - 1) ** 4 * math.pi**4 / (r.b * r.L**4)
        m, c = r.rho * r.h, r.cS
        T_static = 4 * r.rho * g * r.h / ((2 * k - 1) * math.pi) / H
        wn, zeta = math.sqrt(H / m), c / (2 * math.sqrt(H * m))
        wd = wn * math.sqrt(1 - zeta**2)
        A = 1e-3
        for t in (0.0, 0.013, 0.05):
            e = math.exp(-zeta * wn * t)
            T = T_static + A * e * math.cos(wd * t)
            Td = A * e * (-zeta * wn * math.cos(wd * t) - wd * math.sin(wd * t))
            Tdd = A * e * ((zeta * wn) ** 2 * math.cos(wd * t) + 2 * zeta * wn * wd * math.sin(wd * t) - wd**2 * math.cos(wd * t))
            q = np.zeros(4)
            qd = np.zeros(4)
            q[1 + k], qd[1 + k] = T, Td
            xdot = np.array(model.rhs(np.concatenate([q, qd]), 0.0, 0.0, 0.0, 0.0, p)).ravel()
            assert xdot[4 + 1 + k] == pytest.approx(Tdd, rel=1e-9, abs=1e-12 * abs(Tdd) + 1e-9)


def test_tyre_force_and_deflection_expressions(paper: Parameters) -> None:
    """Eq. (9) and Eq. (3): dz = u2 - w_C - r_C and Q = s (k2 dz + c2 dz')."""
    params = paper
    model = QuarterCarModel(Structure(N=3))
    p = model.parameter_vector(params)
    rC, rCd = -0.02, 0.3
    out = dict(zip(model.signals, model.outputs(np.concatenate([STATE, RATES]), 1.0, rC, rCd, 0.0, p)))
    wC = STATE[2] - STATE[3] + STATE[4]
    wCd = RATES[2] - RATES[3] + RATES[4]
    dz, dzd = STATE[1] - wC - rC, RATES[1] - wCd - rCd
    v = params.vehicle
    assert float(out["dz"]) == pytest.approx(dz, rel=1e-15)
    assert float(out["dzd"]) == pytest.approx(dzd, rel=1e-15)
    assert float(out["Q"]) == pytest.approx(v.k2 * dz + v.c2 * dzd, rel=1e-14)
    assert float(out["wC"]) == pytest.approx(wC, rel=1e-15)
    assert float(out["travel"]) == pytest.approx(STATE[0] - STATE[1], rel=1e-15)
    flight = dict(zip(model.signals, model.outputs(np.concatenate([STATE, RATES]), 0.0, rC, rCd, 0.0, p)))
    assert float(flight["Q"]) == 0.0
    assert float(flight["Q_if_contact"]) == pytest.approx(v.k2 * dz + v.c2 * dzd, rel=1e-14)


def test_beam_deflection_eq18() -> None:
    T = np.array([1e-3, -2e-4, 5e-5])
    x = np.array([0.0, 5.0, 10.0, 20.0])
    w = beam_deflection(T, x, 20.0)
    expected = [sum(T[l] * math.sin((2 * l + 1) * math.pi * xx / 20.0) for l in range(3)) for xx in x]
    np.testing.assert_allclose(w, expected, atol=1e-18)
    assert w[2] == pytest.approx(T[0] - T[1] + T[2])  # w_C, Eq. (24)


def test_parameter_vector_order(paper: Parameters) -> None:
    model = QuarterCarModel(Structure())
    vec = model.parameter_vector(paper)
    assert [paper.get(n) for n in MODEL_PARAMETERS] == list(vec)
    assert [str(model.p[i]) for i in range(len(MODEL_PARAMETERS))] == list(MODEL_PARAMETERS)


def test_bad_structure_is_rejected() -> None:
    with pytest.raises(ParameterError, match="N = -1: must be an integer >= 0"):
        Structure(N=-1)
    with pytest.raises(ParameterError, match="pressure_law = 'flat'"):
        Structure(pressure_law="flat")
    with pytest.raises(ParameterError, match="load_width = 'wide': must be one of paper, consistent"):
        Structure(load_width="wide")
