"""Parameter groups: defaults, every validation rule and its message, TOML round trips."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from wheelhop.model.errors import ParameterError
from wheelhop.model.parameters import Parameters

POSITIVE = ["m1", "k1", "m2", "k2", "r0", "bL", "E", "L", "b", "h", "rho", "kS", "LE", "hE", "tmax", "V", "dt", "g"]
NONNEGATIVE = ["c1", "c2", "cS", "t0"]


def test_defaults_are_section_4(paper: Parameters) -> None:
    expected = dict(m1=1500, k1=246000, c1=1500, m2=500, k2=800000, c2=62000, bL=0.25, r0=0.45, kS=48e6,
                    cS=30000, E=1.6e9, L=20, b=0.45, h=0.5, LE=0.8, hE=0.15, t0=0.5, tmax=5, N=5, rho=2400, g=9.81)  # fmt: skip
    for name, value in expected.items():
        assert paper.get(name) == value, name
    assert paper.run.law == "uniform" and paper.run.load_width == "paper"
    assert paper.road.I == pytest.approx(0.45 * 0.5**3 / 12)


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


def test_static_deflection_must_be_below_radius(paper: Parameters) -> None:
    with pytest.raises(ParameterError, match=r"^\(m1\+m2\)g/k2 = 0.4905: static tyre deflection must be < r0 = 0.45 m$"):
        paper.with_values(k2=40000.0)


def test_static_patch_must_fit_on_beam(paper: Parameters) -> None:
    with pytest.raises(ParameterError, match=r"^dC0 = 0.29\d+: static patch length must be < L = 0.25 m$"):
        paper.with_values(L=0.25)


def test_mode_count(paper: Parameters) -> None:
    assert paper.with_values(N=0).run.N == 0
    for bad in (-1, 2.5, True):
        with pytest.raises(ParameterError, match=r"^N = .*: must be an integer >= 0 \(0 means a rigid road\)$"):
            paper.with_values(N=bad)


def test_law_and_load_width(paper: Parameters) -> None:
    with pytest.raises(ParameterError, match=r"^law = 'flat': must be one of uniform, parabola, cosine, cosine2$"):
        paper.with_values(law="flat")
    with pytest.raises(ParameterError, match=r"^load_width = 'b': must be one of paper, consistent$"):
        paper.with_values(load_width="b")


def test_output_step_within_horizon(paper: Parameters) -> None:
    with pytest.raises(ParameterError, match=r"^dt = 10.0: must be <= tmax = 5.0$"):
        paper.with_values(dt=10.0)


def test_unknown_name_lists_valid_ones(paper: Parameters) -> None:
    with pytest.raises(ParameterError, match=r"^mass: unknown parameter; valid names are g, m1, k1, .*law, load_width$"):
        paper.with_values(mass=1.0)


def test_assignments_like_the_cli(paper: Parameters) -> None:
    p = paper.with_assignments(["m1=1200", "N=8", "law=cosine", " c2 = 0 "])
    assert (p.vehicle.m1, p.run.N, p.run.law, p.vehicle.c2) == (1200.0, 8, "cosine", 0.0)
    with pytest.raises(ParameterError, match=r"^--set = 'm1': must have the form NAME=VALUE$"):
        paper.with_assignments(["m1"])
    with pytest.raises(ParameterError, match=r"^m1 = 'heavy': must be a number$"):
        paper.with_assignments(["m1=heavy"])
    with pytest.raises(ParameterError, match=r"^N = '2.5': must be an integer$"):
        paper.with_assignments(["N=2.5"])
    with pytest.raises(ParameterError, match="unknown parameter"):
        paper.with_assignments(["m3=1"])


def test_frozen(paper: Parameters) -> None:
    with pytest.raises(AttributeError):
        paper.vehicle.m1 = 1.0  # type: ignore[misc]


def test_toml_round_trip_is_exact(paper: Parameters, tmp_path: Path) -> None:
    odd = paper.with_values(m1=1234.5678901234567, kS=4.8e7 + 1e-3, N=13, law="cosine2",
                            load_width="consistent", dt=1 / 3000, V=1 / 3.6)  # fmt: skip
    path = tmp_path / "p.toml"
    odd.save(path)
    assert Parameters.load(path) == odd
    assert Parameters.from_toml(odd.to_toml()).as_dict() == odd.as_dict()


def test_toml_partial_and_integer_values() -> None:
    p = Parameters.from_toml("[vehicle]\nm1 = 1200\n[run]\nN = 3\n")
    assert p.vehicle.m1 == 1200.0 and isinstance(p.vehicle.m1, float)
    assert p.run.N == 3 and p.road == Parameters().road


def test_toml_errors(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match=r"^\[tyre\]: unknown section; valid sections are vehicle, road, bump, run$"):
        Parameters.from_toml("[tyre]\nk = 1\n")
    with pytest.raises(ParameterError, match=r"^vehicle.m3 = 1: unknown field; valid fields are .*m1.*$"):
        Parameters.from_toml("[vehicle]\nm3 = 1\n")
    with pytest.raises(ParameterError, match="is not valid TOML"):
        Parameters.from_toml("[vehicle\n")
    with pytest.raises(ParameterError, match=r"^road.E = -1.0: must be > 0$|^E = -1.0: must be > 0$"):
        Parameters.from_toml("[road]\nE = -1.0\n")
    with pytest.raises(ParameterError, match="cannot be read"):
        Parameters.load(tmp_path / "missing.toml")
