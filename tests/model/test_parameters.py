"""Parameter groups, the structure and the scenario: defaults, every rule and its message, TOML."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters, from_kmh, to_kmh
from wheelhop.model.physics.roads import ParabolicBump, Pothole
from wheelhop.model.scenario import Bump, Scenario

POSITIVE = ["m1", "k1", "m2", "k2", "r0", "bL", "E", "L", "b", "h", "rho", "g"]
NONNEGATIVE = ["c1", "c2", "cS", "kS"]


def test_defaults_are_section_4(paper: Parameters) -> None:
    expected = dict(m1=1500, k1=246000, c1=1500, m2=500, k2=800000, c2=62000, bL=0.25, r0=0.45, kS=48e6,
                    cS=30000, E=1.6e9, L=20, b=0.45, h=0.5, rho=2400, g=9.81)  # fmt: skip
    for name, value in expected.items():
        assert paper.get(name) == value, name
    assert paper.road.I == pytest.approx(0.45 * 0.5**3 / 12)
    assert Structure() == Structure(N=5, pressure_law="uniform", load_width="paper")
    s = Scenario()
    assert (s.V, s.tmax, s.dt, s.bump) == (pytest.approx(15 / 3.6), 5.0, 1e-3, Bump(0.8, 0.15, 0.5))


def test_parameters_hold_physical_values_only(paper: Parameters) -> None:
    assert set(paper.names()) == set(POSITIVE + NONNEGATIVE)
    for name in ("N", "V", "tmax", "hE", "law"):
        with pytest.raises(ParameterError, match=f"^{name}: unknown parameter"):
            paper.with_values(**{name: 1})


@pytest.mark.parametrize("name", POSITIVE)
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_positive_fields(paper: Parameters, name: str, value: float) -> None:
    with pytest.raises(ParameterError, match=rf"^{name} = {value!r}: must be > 0$"):
        paper.with_values(**{name: value})


@pytest.mark.parametrize("name", NONNEGATIVE)
def test_nonnegative_fields(paper: Parameters, name: str) -> None:
    with pytest.raises(ParameterError, match=rf"^{name} = -0.5: must be >= 0$"):
        paper.with_values(**{name: -0.5})
    assert paper.with_values(**{name: 0.0}).get(name) == 0.0


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_values(paper: Parameters, bad: float) -> None:
    with pytest.raises(ParameterError, match=r"^m1 = (nan|inf): must be finite$"):
        paper.with_values(m1=bad)


def test_non_numbers(paper: Parameters) -> None:
    with pytest.raises(ParameterError, match=r"^k2 = 'stiff': must be a real number$"):
        paper.with_values(k2="stiff")
    with pytest.raises(ParameterError, match=r"^c1 = True: must be a real number$"):
        paper.with_values(c1=True)
    assert paper.with_values(m1=np.float64(1200.0)).vehicle.m1 == 1200.0


def test_static_deflection_must_be_below_radius(paper: Parameters) -> None:
    with pytest.raises(ParameterError, match=r"^\(m1\+m2\)g/k2 = 0.4905: static tyre deflection must be < r0 = 0.45 m$"):
        paper.with_values(k2=40000.0)


def test_static_patch_must_fit_on_beam(paper: Parameters) -> None:
    with pytest.raises(ParameterError, match=r"^dC0 = 0.29\d+: static patch length must be < L = 0.25 m$"):
        paper.with_values(L=0.25)


def test_structure_rules() -> None:
    assert Structure(N=0).N == 0
    assert Structure(N=np.int64(3)).N == 3 and isinstance(Structure(N=np.int64(3)).N, int)
    for bad in (-1, 2.5, True, "3"):
        with pytest.raises(ParameterError, match=r"^N = .*: must be an integer >= 0$"):
            Structure(N=bad)
    with pytest.raises(ParameterError, match=r"^pressure_law = 'flat': must be one of uniform, parabola, cosine, cosine2$"):
        Structure(pressure_law="flat")
    with pytest.raises(ParameterError, match=r"^load_width = 'b': must be one of paper, consistent$"):
        Structure(load_width="b")


def test_scenario_rules() -> None:
    with pytest.raises(ParameterError, match=r"^dt = 10.0: must be <= tmax = 5.0$"):
        Scenario(dt=10.0)
    with pytest.raises(ParameterError, match=r"^V = -1.0: must be > 0$"):
        Scenario(V=-1.0)
    with pytest.raises(ParameterError, match=r"^dt = 1e-09: must be >= 1e-05 s"):
        Scenario(dt=1e-9)
    with pytest.raises(ParameterError, match=r"^road = 'str': must be a RoadProfile"):
        Scenario(road="bump")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"^hE = 0.0: must be > 0$"):
        Scenario().with_values(hE=0.0)


def test_the_default_road_is_the_papers_bump_at_t0() -> None:
    """Whatever the speed, the wheel reaches the bump at t0 (Table 1's convention)."""
    for kmh in (5.0, 30.0):
        s = Scenario(V=from_kmh(kmh))
        assert s.profile == ParabolicBump(0.8, 0.15, from_kmh(kmh) * 0.5)
        assert s.kink_times() == pytest.approx([0.5, 0.5 + 0.8 / from_kmh(kmh)])
    pothole = Pothole(0.05, 0.6, 0.05, start=3.0)
    assert Scenario(road=pothole).profile is pothole


def test_flat_names_route_to_their_groups() -> None:
    s = Scenario().with_values(V=10.0, hE=0.1, tmax=2.0)
    assert (s.V, s.bump.hE, s.tmax, s.get("t0")) == (10.0, 0.1, 2.0, 0.5)
    with pytest.raises(ParameterError, match=r"^mass: unknown parameter; valid names are V, tmax, dt, LE, hE, t0$"):
        Scenario().with_values(mass=1.0)


def test_assignments_like_the_cli(paper: Parameters) -> None:
    p = paper.with_assignments(["m1=1200", " c2 = 0 "])
    assert (p.vehicle.m1, p.vehicle.c2) == (1200.0, 0.0)
    with pytest.raises(ParameterError, match=r"^assignment = 'm1': must have the form NAME=VALUE$"):
        paper.with_assignments(["m1"])
    with pytest.raises(ParameterError, match=r"^m1 = 'heavy': must be a number$"):
        paper.with_assignments(["m1=heavy"])
    with pytest.raises(ParameterError, match="unknown parameter"):
        paper.with_assignments(["m3=1"])
    with pytest.raises(ParameterError, match=r"^assignment = 'm1=2': sets m1 a second time$"):
        paper.with_assignments(["m1=1", "m1=2"])


def test_frozen(paper: Parameters) -> None:
    with pytest.raises(AttributeError):
        paper.vehicle.m1 = 1.0  # type: ignore[misc]


def test_toml_round_trip_is_exact(paper: Parameters, tmp_path: Path) -> None:
    odd = paper.with_values(m1=1234.5678901234567, kS=4.8e7 + 1e-3, g=9.80665)
    path = tmp_path / "p.toml"
    odd.save(path)
    assert Parameters.load(path) == odd
    assert Parameters.from_toml(odd.to_toml()).as_dict() == odd.as_dict()


def test_toml_partial_and_integer_values() -> None:
    p = Parameters.from_toml("[vehicle]\nm1 = 1200\n")
    assert p.vehicle.m1 == 1200.0 and isinstance(p.vehicle.m1, float)
    assert p.road == Parameters().road


def test_toml_errors(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match=r"^parameter file \[tyre\]: unknown section; valid sections are vehicle, road$"):
        Parameters.from_toml("[tyre]\nk = 1\n")
    with pytest.raises(ParameterError, match=r"^vehicle.m3 = 1: unknown field; valid fields are .*m1.*$"):
        Parameters.from_toml("[vehicle]\nm3 = 1\n")
    broken = tmp_path / "broken.toml"
    broken.write_text("[vehicle\nm1 = 'a secret the message must not quote'\n")
    with pytest.raises(ParameterError, match=rf"^{broken}: is not valid TOML \(.*line 1.*\)$") as info:
        Parameters.load(broken)
    assert "secret" not in str(info.value)
    with pytest.raises(ParameterError, match=r"^E = -1.0: must be > 0$"):
        Parameters.from_toml("[road]\nE = -1.0\n")
    with pytest.raises(ParameterError, match="cannot be read"):
        Parameters.load(tmp_path / "missing.toml")


def test_speed_conversions_round_trip() -> None:
    for kmh in (5.0, 15.0, 60.0, 97.3):
        assert to_kmh(from_kmh(kmh)) == kmh
