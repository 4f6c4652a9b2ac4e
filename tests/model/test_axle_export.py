"""The exported M, C, K, F of vehicles with axles: against the half car's matrices typed by hand,
the static state (K x0 = F), the crossing block's accelerations at random states, and the files."""

from __future__ import annotations

import json
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from reference_half_car import CAR, hand_matrices

from wheelhop.model.axle_export import axle_functions, export_axle_vehicle, numeric_matrices
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.crossing import CrossingStructure, build_crossing_model
from wheelhop.model.physics.parameters import Vehicle
from wheelhop.model.physics.roads import Flat
from wheelhop.model.physics.span import Span
from wheelhop.model.physics.vehicle_library import built_in
from wheelhop.model.physics.vehicles import Passage
from wheelhop.model.solvers.crossing import crossing_problem
from wheelhop.model.traffic import Traffic

G = 9.81
EPS = np.finfo(float).eps


def test_the_half_cars_exported_matrices_are_the_hand_typed_ones() -> None:
    M, C, K = hand_matrices()
    d = numeric_matrices(CAR, G)
    np.testing.assert_array_equal(d["M"], M)
    np.testing.assert_allclose(d["C"], C, rtol=4 * EPS)
    np.testing.assert_allclose(d["K"], K, rtol=4 * EPS)
    np.testing.assert_allclose(d["F"], G * np.array([1400.0, 0.0, 40.0, 55.0]), rtol=4 * EPS)
    with pytest.raises(ParameterError, match="vehicle with axles"):
        axle_functions(Vehicle)


@pytest.mark.parametrize("name", ["truck-3", "tractor-semitrailer"])
def test_the_static_state_solves_k_x0_equal_f(name: str) -> None:
    d = numeric_matrices(built_in(name), G)
    assert np.max(np.abs(d["K"] @ d["x0"] - d["F"])) < 1e3 * EPS * np.abs(d["F"]).max()


@pytest.mark.parametrize("name", ["half-car", "tractor-semitrailer"])
def test_the_crossing_block_is_m_inverse_of_f_minus_c_v_minus_k_x(name: str) -> None:
    """At random states, the vehicle in contact off the span on a flat road: the model's
    accelerations against M^-1 (F - C x' - K x) of the exported matrices."""
    v = built_in(name)
    structure = CrossingStructure(N=2).fitted((Passage(v),))
    model, problem = build_crossing_model(structure, Flat()), crossing_problem(structure, Flat())
    base = problem.base_vector((Span(), G), Traffic(passages=(Passage(v, V=20.0, entry=5.0),), approach=200.0))
    f = ca.Function("f", [model.t, model.x, model.s, model.u, model.base], [model.xdot])
    d = numeric_matrices(v, G)
    n = d["M"].shape[0]
    rng = np.random.default_rng(7)
    for _ in range(3):
        x = np.zeros(model.nx)
        y = rng.normal(scale=0.01, size=2 * n)
        x[model.state_offsets[0] :] = y
        acc = np.array(f(0.0, x, np.ones(model.nc), 0.0, base)).ravel()[model.state_offsets[0] + n :]
        ref = np.linalg.solve(d["M"], d["F"] - d["C"] @ y[n:] - d["K"] @ y[:n])
        assert np.max(np.abs(acc - ref)) < 1e3 * EPS * np.max(np.abs(np.linalg.solve(d["M"], d["K"]))) * 0.01 + 1e3 * EPS * G


def test_the_files(tmp_path: Path) -> None:
    v = built_in("tractor-semitrailer")
    d = numeric_matrices(v, G)
    paths = export_axle_vehicle(v, "casadi", tmp_path / "c")
    assert sorted(p.name for p in paths) == ["C.casadi", "F.casadi", "K.casadi", "M.casadi"]
    K = ca.Function.load(str(tmp_path / "c" / "K.casadi"))
    np.testing.assert_array_equal(np.array(K(np.ones(5), d["p"])), d["K"])
    (npz,) = export_axle_vehicle(v, "npz", tmp_path / "n")
    with np.load(npz) as data:
        np.testing.assert_array_equal(data["M"], d["M"])
        assert list(data["states"])[:3] == ["z", "theta", "theta_trailer"]
    (js,) = export_axle_vehicle(v, "json", tmp_path / "j")
    assert np.allclose(json.loads(js.read_text())["F"], d["F"], rtol=0.0, atol=0.0)
    with pytest.raises(ParameterError, match="format"):
        export_axle_vehicle(v, "mat", tmp_path)
