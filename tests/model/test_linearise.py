"""Linearisation about the static state: Jacobians, closed-form eigenvalues, beam modes in flight."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelhop.model.errors import ParameterError
from wheelhop.model.linearise import INPUTS, OUTPUTS, linearise, mechanical_part
from wheelhop.model.physics.contact import ContactState
from wheelhop.model.physics.equations import Structure, build_model
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.statics import static_state


def test_named_signals(paper: Parameters) -> None:
    sys = linearise(paper)
    assert tuple(sys.input_labels) == INPUTS and tuple(sys.output_labels) == OUTPUTS
    assert sys.state_labels[-1] == "z_r" and sys.state_labels[:2] == ["u1", "u2"]
    assert sys.nstates == 2 * (Structure().N + 2) + 1


@pytest.mark.parametrize("N", [0, 3])
@pytest.mark.parametrize("law", ["uniform", "cosine"])
def test_jacobian_matches_finite_differences(paper: Parameters, N: int, law: str) -> None:
    """A equals a central difference of the nonlinear right-hand side, the patch-length dependence
    of mu_k included (it moves the beam rows by mu_k'(dz) Q0)."""
    structure = Structure(N=N, pressure_law=law)
    model = build_model(structure)
    p = model.parameter_vector(paper)
    x0 = static_state(paper, model).x0
    A = mechanical_part(linearise(paper, structure))
    f = lambda x: np.array(model.rhs(x, 1.0, 0.0, 0.0, 0.0, p)).ravel()  # noqa: E731
    fd = np.zeros_like(A)
    for j in range(x0.size):
        h = 1e-7 * max(1.0, abs(x0[j]))
        e = np.zeros_like(x0)
        e[j] = h
        fd[:, j] = (f(x0 + e) - f(x0 - e)) / (2 * h)
    np.testing.assert_allclose(A, fd, rtol=1e-5, atol=1e-5 * np.abs(A).max())


def test_road_input_enters_as_velocity_and_height(paper: Parameters) -> None:
    """Rigid road: Q_dyn = k2 (u2 - u2_0 + z_r) + c2 (u2' + road velocity) (z_r up +, u2 down +)."""
    sys = linearise(paper, Structure(N=0))
    v = paper.vehicle
    iQ = OUTPUTS.index("Q_dyn")
    C, D = np.asarray(sys.C), np.asarray(sys.D)
    assert C[iQ, 1] == pytest.approx(v.k2) and C[iQ, 3] == pytest.approx(v.c2) and C[iQ, -1] == pytest.approx(v.k2)
    assert D[iQ, 0] == pytest.approx(v.c2) and D[iQ, 1] == 0.0
    ia = OUTPUTS.index("body_acc")
    assert D[ia, 1] == pytest.approx(-1.0 / v.m1)  # u > 0 pushes the body up


def test_rigid_road_eigenvalues_solve_the_characteristic_quartic(paper: Parameters) -> None:
    """det(M s^2 + C s + K) = (m1 s^2 + c1 s + k1)(m2 s^2 + (c1 + c2) s + k1 + k2) - (c1 s + k1)^2."""
    v = paper.vehicle
    quartic = np.polysub(np.polymul([v.m1, v.c1, v.k1], [v.m2, v.c1 + v.c2, v.k1 + v.k2]), np.polymul([v.c1, v.k1], [v.c1, v.k1]))
    expected = np.sort_complex(np.roots(quartic))
    got = np.sort_complex(np.linalg.eigvals(mechanical_part(linearise(paper, Structure(N=0)))))
    np.testing.assert_allclose(got, expected, rtol=1e-10)


@pytest.mark.parametrize("N", [1, 4, 9])
def test_beam_modes_in_flight(paper: Parameters, N: int) -> None:
    """With s = 0 the beam decouples; each mode's |lambda| = sqrt(H_k / (rho h))."""
    eig = np.linalg.eigvals(mechanical_part(linearise(paper, Structure(N=N), ContactState.FLIGHT)))
    r = paper.road
    I = r.b * r.h**3 / 12
    omega = [math.sqrt((r.kS + r.E * I * (2 * k - 1) ** 4 * math.pi**4 / (r.b * r.L**4)) / (r.rho * r.h)) for k in range(1, N + 1)]
    beam = np.sort(np.abs(eig[np.abs(eig.imag) > 100.0]))[::2]
    np.testing.assert_allclose(beam, omega, rtol=1e-10)


def test_bad_arguments(paper: Parameters) -> None:
    with pytest.raises(ParameterError, match=r"^params = None: must be a Parameters \(got NoneType\)$"):
        linearise(None)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="^state = 'contact': must be ContactState"):
        linearise(paper, state="contact")  # type: ignore[arg-type]
