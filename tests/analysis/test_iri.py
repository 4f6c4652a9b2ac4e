"""IRI (ASTM E1926): zero on a constant slope, a sine in closed form, and wheelhop's simulator
driving the golden car."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from reference_iri import five_sines, simulated_iri, sine_iri

from wheelhop.analysis.studies.iri import GoldenCar, golden_car_matrices, iri, iri_of_file, smooth
from wheelhop.model.errors import ParameterError, ProfileError, WheelhopWarning


def test_constant_slope_gives_zero() -> None:
    x = np.arange(0.0, 500.0, 0.25)
    assert iri(x, 0.02 * x - 3.0).iri == pytest.approx(0.0, abs=1e-10)


@pytest.mark.parametrize("wavelength", [1.37, 2.37, 4.13, 12.3])
def test_sine_in_closed_form(wavelength: float) -> None:
    """Steady state: RS = |H_rel(j w)| |slope|; the mean of |cos| is 2/pi, so
    IRI = 1000 (2/pi) |H_rel| A k sinc^2(k dx / 2) - the sinc^2 is the secant slope of the sampled
    sine held over each interval (the profile is linear between samples). The wavelengths are not
    multiples of dx: RS is sampled once per interval, and a commensurate wavelength would sample
    |cos| at the same few phases (2 m at 0.25 m gives 5 % less than 2/pi)."""
    A, dx = 0.005, 0.25
    x = np.arange(0.0, 4000.0 + dx / 2, dx)
    result = iri(x, A * np.sin(2 * math.pi * x / wavelength))
    assert result.iri == pytest.approx(sine_iri(GoldenCar(), A, wavelength, dx), rel=4e-3)


def test_against_wheelhop_simulator() -> None:
    """The golden car as a wheelhop quarter car (m1 = 250 kg; rigid road; bonded; no tyre damping)
    over the same smoothed profile gives the same IRI: integral |u1' - u2'| dt / length."""
    x, z = five_sines()
    assert simulated_iri(x, z) == pytest.approx(iri(x, z).iri, rel=5e-3)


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
