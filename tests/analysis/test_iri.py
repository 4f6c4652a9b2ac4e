"""IRI (ASTM E1926): zero on a constant slope, a sine in closed form, and wheelhop's simulator
driving the golden car."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from wheelhop.analysis.studies.iri import GoldenCar, golden_car_matrices, iri, iri_of_file, smooth
from wheelhop.model import Bonded, Parameters, Scenario, Structure, simulate
from wheelhop.model.errors import ParameterError, ProfileError, WheelhopWarning
from wheelhop.model.physics.roads import TabularProfile


def test_constant_slope_gives_zero() -> None:
    x = np.arange(0.0, 500.0, 0.25)
    assert iri(x, 0.02 * x - 3.0).iri == pytest.approx(0.0, abs=1e-10)


def relative_response(car: GoldenCar, omega: float) -> complex:
    """(z_s - z_u) / y for the golden car at omega, from its two equations by hand."""
    k1, k2, mu, c = car.kt, car.ks, car.mu, car.cs
    s = 1j * omega
    # s^2 zs + (c s + k2)(zs - zu) = 0 ;  mu s^2 zu - (c s + k2)(zs - zu) + k1 (zu - y) = 0
    M = np.array([[s**2 + c * s + k2, -(c * s + k2)], [-(c * s + k2), mu * s**2 + c * s + k2 + k1]])
    zs, zu = np.linalg.solve(M, np.array([0.0, k1]))
    return complex(zs - zu)


@pytest.mark.parametrize("wavelength", [1.37, 2.37, 4.13, 12.3])
def test_sine_in_closed_form(wavelength: float) -> None:
    """Steady state: RS = |H_rel(j w)| |slope|; the mean of |cos| is 2/pi, so
    IRI = 1000 (2/pi) |H_rel| A k sinc^2(k dx / 2) - the sinc^2 is the secant slope of the sampled
    sine held over each interval (the profile is linear between samples). The wavelengths are not
    multiples of dx: RS is sampled once per interval, and a commensurate wavelength would sample
    |cos| at the same few phases (2 m at 0.25 m gives 5 % less than 2/pi)."""
    car = GoldenCar()
    A, dx = 0.005, 0.25
    x = np.arange(0.0, 4000.0 + dx / 2, dx)
    k = 2 * math.pi / wavelength
    result = iri(x, A * np.sin(k * x))
    sinc = math.sin(k * dx / 2) / (k * dx / 2)
    expected = 1e3 * (2 / math.pi) * abs(relative_response(car, k * car.iri_speed)) * A * k * sinc**2
    assert result.iri == pytest.approx(expected, rel=4e-3)


def test_against_wheelhop_simulator() -> None:
    """The golden car as a wheelhop quarter car (m1 = 250 kg; rigid road; bonded; no tyre damping)
    over the same smoothed profile gives the same IRI: integral |u1' - u2'| dt / length."""
    car = GoldenCar()
    dx = 0.05
    x = np.arange(0.0, 300.0 + dx / 2, dx)
    rng = np.random.default_rng(3)
    z = np.zeros_like(x)
    for lam in (3.0, 5.0, 8.0, 13.0, 21.0):
        z += 0.004 * np.sin(2 * math.pi * x / lam + rng.uniform(0, 2 * math.pi))
    z *= np.clip((x - 20.0) / 10.0, 0.0, 1.0)  # flat start: the car starts on a zero slope
    reference = iri(x, z).iri
    p = smooth(z, dx, car.base)
    m1 = 250.0
    params = Parameters().with_values(m1=m1, k1=car.ks * m1, c1=car.cs * m1, m2=car.mu * m1, k2=car.kt * m1, c2=0.0)
    scenario = Scenario(V=car.iri_speed, tmax=(p.size - 1) * dx / car.iri_speed, dt=2e-4, road=TabularProfile(x[: p.size], p))
    result = simulate(params, scenario, structure=Structure(N=0), contact=Bonded())
    rel = np.abs(result.qd[:, 0] - result.qd[:, 1])
    simulated = 1e3 * np.trapezoid(rel, result.t) / ((p.size - 1) * dx)
    assert simulated == pytest.approx(reference, rel=5e-3)


def test_smoothing_and_segments() -> None:
    np.testing.assert_allclose(smooth(np.arange(10.0), 0.05, 0.25), np.arange(2.0, 8.0))
    x = np.arange(0.0, 300.0, 0.25)
    z = 0.003 * np.sin(x)
    result = iri(x, z, segment=100.0)
    assert [s["start_m"] for s in result.segments] == [0.0, 100.0, 200.0]
    assert np.mean([s["iri"] for s in result.segments]) == pytest.approx(result.iri, rel=0.01)


def test_matrices_are_the_standards() -> None:
    A, B = golden_car_matrices()
    assert A[1].tolist() == [-63.3, -6.0, 63.3, 6.0]
    assert A[3].tolist() == pytest.approx([63.3 / 0.15, 6.0 / 0.15, -(653 + 63.3) / 0.15, -6.0 / 0.15])
    assert B.tolist() == pytest.approx([0, 0, 0, 653 / 0.15])


@pytest.mark.parametrize(
    "x,z,message",
    [
        (np.array([0.0, 0.25, 0.6, 0.85] + [1.0 + 0.25 * k for k in range(100)]), None, "sample interval must be constant"),
        (np.arange(0.0, 5.0, 0.25), None, "the standard needs at least 11.0 m"),
        (np.array([0.0, 0.25, 0.25, 0.5]), None, "distance must increase strictly"),
    ],
)
def test_bad_profiles(x: np.ndarray, z, message: str) -> None:
    with pytest.raises(ProfileError, match=message):
        iri(x, np.zeros_like(x) if z is None else z)


def test_bad_segment() -> None:
    x = np.arange(0.0, 50.0, 0.25)
    with pytest.raises(ParameterError, match="^segment = -5.0: must be a length > 0"):
        iri(x, np.zeros_like(x), segment=-5.0)


@pytest.mark.parametrize(
    ("spacing", "scale", "extra", "message"),
    [
        (0.25, 1e3, "", "are the heights in millimetres"),
        (10.0, 1.0, "", "samples 10 m apart"),
        (0.25, 1.0, ",lane", "columns after distance_m,height_m are ignored: lane"),
    ],
)
def test_profiles_outside_the_standards_conditions_warn(tmp_path, spacing: float, scale: float, extra: str, message: str) -> None:
    """Heights in mm (IRI in the thousands), a 10 m sample spacing (IRI 1.04 for 8.66) and extra
    columns: the IRI is computed, and the condition it breaks is said."""
    x = np.arange(0.0, 300.0, spacing)
    z = scale * (0.004 * np.sin(2 * math.pi * x / 7.3) + 0.002 * np.sin(2 * math.pi * x / 2.9 + 1.0))
    rows = "".join(f"{a},{b}{',1' if extra else ''}\n" for a, b in zip(x, z))
    (tmp_path / "p.csv").write_text(f"distance_m,height_m{extra}\n{rows}")
    with pytest.warns(WheelhopWarning, match=message):
        iri_of_file(str(tmp_path / "p.csv"))


def test_a_profile_within_the_conditions_does_not_warn() -> None:
    x = np.arange(0.0, 300.0, 0.25)
    with warnings.catch_warnings():
        warnings.simplefilter("error", WheelhopWarning)
        iri(x, 0.004 * np.sin(2 * math.pi * x / 7.3))
