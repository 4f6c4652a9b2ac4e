"""Export round trips: serialised Functions, generated C compiled with gcc, numeric matrices."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import scipy.io

from wheelhop.model.errors import ParameterError
from wheelhop.model.export import C_BASENAME, export_model, model_functions, static_matrices
from wheelhop.model.physics.equations import QuarterCarModel, Structure
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.statics import static_state


def sample_inputs(fn: ca.Function, seed: int = 0) -> list[np.ndarray]:
    """Random inputs of the right shapes, with a tyre deflection where the patch is open."""
    rng = np.random.default_rng(seed)
    params = Parameters()
    p = QuarterCarModel(Structure(N=3)).parameter_vector(params)
    values = []
    for i in range(fn.n_in()):
        name, shape = fn.name_in(i), fn.size_in(i)
        if name == "p":
            values.append(p)
        elif name == "s":
            values.append(np.array(1.0))
        else:
            v = rng.uniform(-0.01, 0.01, shape)
            if name in ("q", "x"):
                v[1] = 0.03
            values.append(v)
    return values


@pytest.fixture(scope="module")
def model() -> QuarterCarModel:
    return QuarterCarModel(Structure(N=3))


def test_casadi_files_load_back(model: QuarterCarModel, tmp_path: Path) -> None:
    paths = export_model(Parameters(), "casadi", tmp_path, Structure(N=3))
    assert {p.name for p in paths} == {f"{n}.casadi" for n in model_functions(model)}
    for name, fn in model_functions(model).items():
        loaded = ca.Function.load(str(tmp_path / f"{name}.casadi"))
        args = sample_inputs(fn)
        for a, b in zip(fn(*args) if fn.n_out() > 1 else [fn(*args)], loaded(*args) if fn.n_out() > 1 else [loaded(*args)]):
            np.testing.assert_array_equal(np.array(a), np.array(b))


@pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc is not installed")
def test_generated_c_compiles_and_matches(model: QuarterCarModel, tmp_path: Path) -> None:
    paths = export_model(Parameters(), "c", tmp_path, Structure(N=3))
    assert {p.name for p in paths} == {f"{C_BASENAME}.c", f"{C_BASENAME}.h"}
    lib = tmp_path / "libwheelhop_model.so"
    subprocess.run(["gcc", "-O2", "-shared", "-fPIC", "-o", str(lib), str(tmp_path / f"{C_BASENAME}.c"), "-lm"], check=True)
    for name, fn in model_functions(model).items():
        compiled = ca.external(name, str(lib))
        for seed in range(3):
            args = sample_inputs(fn, seed)
            ref = fn.call(args)
            got = compiled.call(args)
            for a, b in zip(ref, got):
                a, b = np.array(a), np.array(b)
                np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(a).max()))


def test_numeric_formats_load_back(tmp_path: Path) -> None:
    params, structure = Parameters(), Structure(N=4)
    ref = static_matrices(params, structure)
    st = static_state(params, structure)
    np.testing.assert_allclose(ref["K"] @ st.q0, ref["F"], rtol=1e-12, atol=1e-8)
    for fmt in ("npz", "mat", "json"):
        export_model(params, fmt, tmp_path, structure)
    with np.load(tmp_path / "static_matrices.npz") as npz:
        for key, value in ref.items():
            np.testing.assert_array_equal(npz[key], value)
        assert list(npz["state_names"]) == ["u1", "u2", "T1", "T2", "T3", "T4"]
    mat = scipy.io.loadmat(tmp_path / "static_matrices.mat")
    for key, value in ref.items():
        np.testing.assert_array_equal(mat[key].reshape(value.shape), value)
    data = json.loads((tmp_path / "static_matrices.json").read_text())
    for key, value in ref.items():
        np.testing.assert_array_equal(np.array(data[key]), value)
    assert data["structure"]["N"] == 4 and data["parameters"]["m1"] == 1500.0


def test_text_rendering_shows_paper_notation(tmp_path: Path) -> None:
    (path,) = export_model(Parameters(), "txt", tmp_path, Structure(N=2))
    text = path.read_text()
    assert "K[u2, u2] = (k1+(s*k2))" in text
    assert "C[u1, u2] = (-c1)" in text  # the corrected first row of Eq. (33)
    assert "K[T2, T2] = (H_2-(mu_2*k2))" in text
    assert "mu_k = 2 s I_k / (I_0 b_L L)" in text


def test_export_rejects_bad_format(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="format = 'xls': must be one of casadi, c, npz, mat, json, txt"):
        export_model(Parameters(), "xls", tmp_path)
    afile = tmp_path / "file"
    afile.write_text("x")
    with pytest.raises(ParameterError, match="must be a directory"):
        export_model(Parameters(), "txt", afile)
