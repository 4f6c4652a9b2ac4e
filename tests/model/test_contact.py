"""Contact geometry and pressure laws against numerical quadrature of Eqs. (6) and (22)."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import quad

from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.pressure import PRESSURE_LAWS, PressureLaw, load_ratio, patch_length, patch_length_squared, pressure_law

LAW_NAMES = PRESSURE_LAWS.names()

L_BEAM = 20.0
# Patch lengths from a near point load to patches so long (against L / (2k - 1)) that beta_k passes
# the removable singularities of the cosine (pi/2) and squared-cosine (pi) closed forms.
CASES = [(1e-4, 1), (0.05, 1), (0.2931, 1), (0.2931, 5), (0.6, 3), (0.6, 20), (0.9, 33), (1.2, 40), (0.7, 60)]

U = {
    "uniform": lambda xi, d: 1.0,
    "parabola": lambda xi, d: 1.0 - (2.0 * xi / d) ** 2,
    "cosine": lambda xi, d: math.cos(math.pi * xi / d),
    "cosine2": lambda xi, d: math.cos(math.pi * xi / d) ** 2,
}


def quad_Ik(law: str, k: int, d: float, L: float) -> float:
    """Eq. (22) by adaptive quadrature, in the beam coordinate x (patch centred at L/2)."""
    f = lambda x: U[law](x - L / 2, d) * math.sin((2 * k - 1) * math.pi * x / L)  # noqa: E731
    value, _ = quad(f, (L - d) / 2, (L + d) / 2, epsabs=1e-14 * d, epsrel=1e-12, limit=500)
    return value


def quad_I0(law: str, d: float) -> float:
    value, _ = quad(lambda xi: U[law](xi, d), -d / 2, d / 2, epsabs=1e-15, epsrel=1e-13)
    return value


def test_law_table_follows_the_structure_choices(registered) -> None:  # type: ignore[no-untyped-def]
    from wheelhop.model.physics.crossing import CrossingStructure
    from wheelhop.model.physics.equations import Structure

    assert tuple(Structure.__dataclass_fields__["pressure_law"].metadata["choices"]) == LAW_NAMES == ("uniform", "parabola", "cosine", "cosine2")
    with pytest.raises(ParameterError, match="pressure_law = 'flat-top'"):
        Structure(pressure_law="flat-top")
    # A law registered after import is a valid choice at once, for both structures.
    flat_top = PressureLaw("flat-top", 1.0, pressure_law("uniform").shape_ratio, pressure_law("uniform").shape)
    registered(PRESSURE_LAWS, "flat-top", flat_top)
    assert Structure(pressure_law="flat-top").pressure_law == CrossingStructure(pressure_law="flat-top").pressure_law == "flat-top"
    assert pressure_law("flat-top") is flat_top


@pytest.mark.parametrize("law", LAW_NAMES)
@pytest.mark.parametrize("d,k", CASES)
def test_closed_form_Ik_matches_quadrature(law: str, d: float, k: int) -> None:
    reference = quad_Ik(law, k, d, L_BEAM) / quad_I0(law, d)
    closed = float(pressure_law(law).Ik(k, d, L_BEAM) / pressure_law(law).I0(d))
    assert closed == pytest.approx(reference, rel=1e-10, abs=1e-12)


@pytest.mark.parametrize("law,factor", [("uniform", 1.0), ("parabola", 2.0 / 3.0), ("cosine", 2.0 / math.pi), ("cosine2", 0.5)])
@pytest.mark.parametrize("d", [0.01, 0.2931, 0.8])
def test_I0_matches_eq6(law: str, factor: float, d: float) -> None:
    assert float(pressure_law(law).I0(d)) == pytest.approx(factor * d, rel=1e-14)
    assert quad_I0(law, d) == pytest.approx(factor * d, rel=1e-12)


@pytest.mark.parametrize("law", LAW_NAMES)
@pytest.mark.parametrize("k", [1, 2, 7])
def test_point_load_limit(law: str, k: int) -> None:
    """As d_C -> 0, I_k / I_0 -> (-1)^(k+1) (the notes' point-load limit)."""
    ratio = float(pressure_law(law).Ik(k, 1e-9, L_BEAM) / pressure_law(law).I0(1e-9))
    assert ratio == pytest.approx((-1) ** (k + 1), abs=1e-15)


def test_patch_length_eq1() -> None:
    r0 = 0.45
    dz0 = 2000 * 9.81 / 800000
    assert float(patch_length(dz0, r0)) == pytest.approx(2 * math.sqrt(r0**2 - (r0 - dz0) ** 2), rel=1e-15)
    assert float(patch_length(dz0, r0)) == pytest.approx(0.2931, abs=5e-5)  # the notes' d_C^0
    assert float(patch_length(-0.01, r0)) == 0.0
    with pytest.raises(ParameterError, match="dz = 1.0: tyre deflection must be <= 2 r0 = 0.9 m"):
        patch_length(1.0, r0)


@pytest.mark.parametrize("law", LAW_NAMES)
def test_load_coefficients_smooth_through_zero_deflection(law: str) -> None:
    """mu_k is written through d_C^2, so its derivative in dz stays finite (no NaN) at and below
    dz = 0, where d_C itself has an infinite slope; for dz > 0 it matches a central difference."""
    dz = ca.SX.sym("dz")
    ratio = load_ratio(pressure_law(law), 3, patch_length_squared(dz, 0.45), L_BEAM)
    f = ca.Function("f", [dz], [ratio, ca.jacobian(ratio, dz)])
    for z in (-0.01, 0.0, 1e-12, 1e-6):
        value, slope = (float(v) for v in f(z))
        assert math.isfinite(value) and math.isfinite(slope)
    for z in (1e-3, 0.024525, 0.1):
        h = 1e-5
        fd = (float(f(z + h)[0]) - float(f(z - h)[0])) / (2 * h)
        assert float(f(z)[1]) == pytest.approx(fd, rel=1e-6, abs=1e-9)


def test_unknown_law_is_rejected() -> None:
    with pytest.raises(ParameterError, match="pressure_law = 'triangle': must be one of uniform, parabola, cosine, cosine2"):
        pressure_law("triangle")


def test_shapes_are_the_papers() -> None:
    xi = np.linspace(-0.1, 0.1, 7)
    for law in LAW_NAMES:
        np.testing.assert_allclose(pressure_law(law).shape(xi, 0.2), [U[law](v, 0.2) for v in xi], rtol=1e-14)
