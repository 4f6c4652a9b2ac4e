"""Road profiles: shapes, exact slopes, kinks, measured data and ISO 8608 spectra."""

from __future__ import annotations

import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.signal import welch

from wheelhop.model.errors import ParameterError, ProfileError
from wheelhop.model.physics.iso8608 import ISO8608, ISO8608Profile
from wheelhop.model.physics.roads import (
    CosineBump,
    ParabolicBump,
    Pothole,
    RampedStep,
    Sine,
    TabularProfile,
    symbolic_road_input,
)
from wheelhop.model.scenario import Scenario

PROFILES = [
    ParabolicBump(0.8, 0.15, 2.0),
    CosineBump(1.0, 0.05, 1.0),
    RampedStep(0.04, 0.3, 1.5),
    RampedStep(-0.04, 0.3, 1.5),
    Pothole(0.05, 0.6, 0.1, 2.0),
    Sine(0.01, 3.0, 0.5),
]


def test_parabolic_bump_is_fig6() -> None:
    scenario = Scenario()
    bump = scenario.profile
    x0 = scenario.V * scenario.bump.t0
    xi = x0 + np.linspace(0.0, 0.8, 9)
    np.testing.assert_allclose(bump.height_at(xi), 0.15 * (1 - (2 * (xi - x0) / 0.8 - 1) ** 2), atol=1e-15)
    assert bump.height_at(x0 + 0.4) == pytest.approx(0.15)
    # The slope jumps to +-4 hE / LE at both ends.
    assert bump.slope_at(x0 + 1e-9) == pytest.approx(4 * 0.15 / 0.8, rel=1e-6)
    assert bump.slope_at(x0 + 0.8 - 1e-9) == pytest.approx(-4 * 0.15 / 0.8, rel=1e-6)
    assert bump.slope_at(x0 - 1e-9) == 0.0 and bump.slope_at(x0 + 0.8 + 1e-9) == 0.0
    assert bump.kinks == pytest.approx((x0, x0 + 0.8))


@pytest.mark.parametrize("profile", PROFILES, ids=lambda p: p.name)
def test_slope_is_the_exact_derivative(profile) -> None:
    """The slope (automatic differentiation) matches a central difference away from the kinks."""
    xi = np.linspace(0.0, 4.0, 4001)
    kinks = np.array(profile.kinks)
    xi = xi[np.min(np.abs(xi[:, None] - kinks[None, :]), axis=1) > 1e-3]
    h = 1e-6
    fd = (profile.height_at(xi + h) - profile.height_at(xi - h)) / (2 * h)
    np.testing.assert_allclose(profile.slope_at(xi), fd, atol=1e-7)


@pytest.mark.parametrize("profile", PROFILES, ids=lambda p: p.name)
def test_kinks_are_where_the_slope_or_curvature_jumps(profile) -> None:
    h = 1e-7
    for k in profile.kinks:
        left, right = profile.slope_at(k - h), profile.slope_at(k + h)
        curvature_left = (profile.slope_at(k - h) - profile.slope_at(k - 2 * h)) / h
        curvature_right = (profile.slope_at(k + 2 * h) - profile.slope_at(k + h)) / h
        assert abs(right - left) > 1e-3 or abs(curvature_right - curvature_left) > 1e-3


def test_road_input_sign_and_speed() -> None:
    """r_C = -height (positive down) and dr_C/dt = -V slope."""
    bump = ParabolicBump(0.8, 0.15, 1.0)
    t = (1.0 + 0.2) / 5.0
    rC, rCd = (float(v) for v in symbolic_road_input(bump, ca.DM(t), ca.DM(5.0), ca.DM(bump.theta)))
    assert rC == pytest.approx(-float(bump.height_at(1.2)))
    assert rCd == pytest.approx(-5.0 * float(bump.slope_at(1.2)))


def test_shape_parameters_enter_symbolically() -> None:
    a, b = ParabolicBump(0.8, 0.15, 1.0), ParabolicBump(0.5, 0.1, 3.0)
    assert a.key == b.key and list(a.theta) == [0.8, 0.15, 1.0]
    assert a.describe() == {"road": "parabolic-bump", "length": 0.8, "height": 0.15, "start": 1.0}


@pytest.mark.parametrize(
    "make,message",
    [
        (lambda: ParabolicBump(-1.0, 0.1), "bump length = -1.0: must be > 0"),
        (lambda: ParabolicBump(0.8, 0.0), "bump height = 0.0: must be > 0"),
        (lambda: ParabolicBump(0.8, "tall"), "bump height = 'tall': must be a real number"),
        (lambda: Pothole(0.05, 0.6, 0.4), "pothole edge = 0.4: must be <= half the pothole length"),
        (lambda: RampedStep(0.0, 0.2), "step height = 0.0: must be a finite, nonzero number"),
        (lambda: Sine(0.01, math.nan), "sine wavelength = nan: must be finite"),
    ],
)
def test_bad_shapes_are_rejected(make, message: str) -> None:
    with pytest.raises(ParameterError, match=message.replace("(", r"\(")):
        make()


def test_tabular_profile_is_a_not_a_knot_cubic_spline() -> None:
    d = np.linspace(10.0, 30.0, 41) ** 1.05
    z = 0.02 * np.sin(d) + 0.001 * d
    profile = TabularProfile(d, z)
    xi = np.linspace(0.0, d[-1] - d[0], 997)
    spline = CubicSpline(d - d[0], z, bc_type="not-a-knot")
    np.testing.assert_allclose(profile.height_at(xi), spline(xi), atol=1e-13)
    np.testing.assert_allclose(profile.slope_at(xi), spline(xi, 1), atol=1e-11)
    assert profile.extent == pytest.approx(d[-1] - d[0])


def write_csv(path: Path, rows: list[str], header: str = "distance_m,height_m") -> Path:
    path.write_text("\n".join([header, *rows]) + "\n")
    return path


def test_csv_profile(tmp_path: Path) -> None:
    rows = [f"{x},{0.01 * math.sin(x)}" for x in np.arange(0.0, 20.0, 0.5)]
    profile = TabularProfile.from_csv(write_csv(tmp_path / "road.csv", rows))
    assert profile.name == "road" and profile.extent == pytest.approx(19.5)
    assert float(profile.height_at(3.0)) == pytest.approx(0.01 * math.sin(3.0), abs=1e-12)


@pytest.mark.parametrize(
    "rows,message",
    [
        (["0,0", "1,0", "2,0"], "has 3 points; at least 4 are needed"),
        (["0,0", "1,0", "1,0.1", "2,0", "3,0"], r"distance must increase strictly, but point 3 \(1.0 m\) follows 1.0 m"),
        (["0,0", "1,nan", "2,0", "3,0"], "point 2 is not a finite number"),
        (["0,0", "1,x", "2,0", "3,0"], "line 3: expected two numbers"),
        ([], "has 0 points"),
    ],
)
def test_bad_csv_is_rejected(tmp_path: Path, rows: list[str], message: str) -> None:
    with pytest.raises(ProfileError, match=message):
        TabularProfile.from_csv(write_csv(tmp_path / "bad.csv", rows))


def test_csv_header_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ProfileError, match="the header must be 'distance_m,height_m'"):
        TabularProfile.from_csv(write_csv(tmp_path / "h.csv", ["0,0"] * 5, header="x,z"))
    with pytest.raises(ProfileError, match="cannot read profile"):
        TabularProfile.from_csv(tmp_path / "none.csv")
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(ProfileError, match="is empty"):
        TabularProfile.from_csv(empty)


def test_profile_shorter_than_run() -> None:
    profile = TabularProfile(np.arange(6.0), np.zeros(6))
    with pytest.raises(ProfileError, match="covers 5.000 m but the run needs 20.833 m"):
        profile.check_covers(20.833)


def test_iso8608_class_table() -> None:
    spec = ISO8608()
    means = [16, 64, 256, 1024, 4096, 16384, 65536, 262144]
    for road_class, mean in zip("ABCDEFGH", means):
        assert spec.gd_n0(road_class) == pytest.approx(mean * 1e-6)
        lo, hi = spec.bounds(road_class)
        assert hi == pytest.approx(2 * mean * 1e-6)
        assert lo == (0.0 if road_class == "A" else pytest.approx(mean * 1e-6 / 2))
    with pytest.raises(ParameterError, match="class = 'Z': must be one of A, B, C, D, E, F, G, H"):
        spec.gd_n0("Z")


@pytest.mark.parametrize("road_class", ["A", "C", "E"])
def test_iso8608_spectrum_matches_class_psd(road_class: str) -> None:
    """Welch's estimate of the generated profile's PSD follows G_d(n) within the band."""
    profile = ISO8608Profile(road_class, 2000.0, seed=7)
    spec = profile.spec
    start = int(spec.lead_in / spec.dx) + 1
    z = profile.samples[start:]
    n, G = welch(z, fs=1.0 / spec.dx, nperseg=8192, detrend=False)
    band = (n >= 0.05) & (n <= 2.0)
    ratio = G[band] / spec.psd(road_class, n[band])
    # Octave-band averages of the ratio stay close to 1 (Welch's variance ~ 1/segments).
    edges = 0.05 * 2.0 ** np.arange(0, 6)
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (n[band] >= lo) & (n[band] < hi)
        assert ratio[sel].mean() == pytest.approx(1.0, rel=0.15), (lo, hi)
    # The variance is the integral of G_d over the band.
    lo, hi = spec.band
    variance = spec.gd_n0(road_class) * spec.n0**2 * (1 / lo - 1 / hi)
    assert np.var(z) == pytest.approx(variance, rel=0.15)


def test_iso8608_seeded_and_faded_in() -> None:
    a, b, c = ISO8608Profile("C", 200, seed=1), ISO8608Profile("C", 200, seed=1), ISO8608Profile("C", 200, seed=2)
    np.testing.assert_array_equal(a.samples, b.samples)
    assert not np.allclose(a.samples, c.samples)
    assert a.samples[0] == 0.0 and abs(a.samples[1]) < 1e-4
    assert a.describe()["class"] == "C" and a.describe()["seed"] == 1


@pytest.mark.parametrize(
    "args,kwargs,message",
    [
        ((3, 100.0), {}, r"^road_class = 3: must be one of A, B"),
        (("C", 100.0), {"seed": -1}, r"^seed = -1: must be an integer >= 0$"),
        (("C", 100.0), {"seed": 1.5}, r"^seed = 1.5: must be an integer >= 0$"),
        (("C", "long"), {}, r"^length = 'long': must be a real number$"),
        (("C", 100.0), {"spec": "standard"}, r"^spec = 'standard': must be an ISO8608 \(got str\)$"),
    ],
)
def test_iso8608_bad_arguments(args, kwargs, message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        ISO8608Profile(*args, **kwargs)
