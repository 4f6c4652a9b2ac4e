"""The compiled fast path: the same results as the plain IDAS path, and a disk cache."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from wheelhop.model import IDAS, Cache, CompiledRK4, Parameters, Scenario, Structure, from_kmh, simulate

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None, reason="no C compiler")
SCALE = 1e3  # global error allowed, in units of IDAS's rtol


@pytest.mark.parametrize("kmh,contact,N", [(15, "unilateral", 5), (25, "paper", 1), (20, "bonded", 0)])
def test_compiled_equals_plain(paper: Parameters, kmh: float, contact: str, N: int) -> None:
    scenario, structure = Scenario(V=from_kmh(kmh)), Structure(N=N)
    plain = simulate(paper, scenario, structure=structure, contact=contact, solver=IDAS())
    fast = simulate(paper, scenario, structure=structure, contact=contact, solver=CompiledRK4())
    rtol = IDAS().rtol
    assert fast.method == "compiled-rk4" and plain.method == "idas"
    assert fast.acc_rms == pytest.approx(plain.acc_rms, rel=SCALE * rtol)
    assert fast.Q_rms == pytest.approx(plain.Q_rms, rel=SCALE * rtol)
    assert fast.t_lc == pytest.approx(plain.t_lc, abs=1e-6 * max(1, len(plain.switches)))  # 1 us per switch
    assert [e.name for e in fast.switches] == [e.name for e in plain.switches]
    np.testing.assert_allclose([e.t for e in fast.switches], [e.t for e in plain.switches], atol=1e-6)
    assert fast.t.shape == plain.t.shape
    np.testing.assert_allclose(fast.q[:, :2], plain.q[:, :2], atol=1e-6)  # displacements [m]


def test_libraries_are_cached_by_model(paper: Parameters, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("WHEELHOP_CACHE", str(tmp_path / "cache"))
    folder = tmp_path / "cache"
    structure = Structure(N=1)
    simulate(paper, structure=structure, solver=CompiledRK4(), cache=Cache())
    libraries = sorted(folder.glob("*.so"))
    assert len(libraries) == 1
    stamp = libraries[0].stat().st_mtime_ns
    # Another speed and bump height, in a fresh in-process cache: the same model, so the same
    # library from disk, never compiled again.
    simulate(paper, Scenario(V=from_kmh(25)).with_values(hE=0.1), structure=structure, solver=CompiledRK4(), cache=Cache())
    assert sorted(folder.glob("*.so")) == libraries and libraries[0].stat().st_mtime_ns == stamp
    # Another structure: another library.
    simulate(paper, structure=Structure(N=2), solver=CompiledRK4(), cache=Cache())
    assert len(list(folder.glob("*.so"))) == 2


def test_substeps_follow_the_fastest_eigenvalue(paper: Parameters) -> None:
    """h |lambda|_max <= 0.25 with a power of two: 2 steps per ms for the paper's case."""
    from wheelhop.model.linearise import linearise, mechanical_part
    from wheelhop.model.solvers.problem import problem_for
    from wheelhop.model.solvers.rk4 import substeps_for

    for N in (0, 5):
        structure = Structure(N=N)
        fastest = float(np.max(np.abs(np.linalg.eigvals(mechanical_part(linearise(paper, structure))))))
        driven = problem_for(structure).driven(Scenario().profile)
        k = substeps_for(driven, paper, 1e-3)
        assert k & (k - 1) == 0 and 1e-3 / k * fastest <= 0.25 < 2e-3 / k * fastest or k == 1
    assert substeps_for(problem_for(Structure()).driven(Scenario().profile), paper, 1e-3) == 2


def test_compiled_rejects_bad_settings() -> None:
    from wheelhop.model.errors import ParameterError

    with pytest.raises(ParameterError, match="substeps = 0: must be an integer >= 1"):
        CompiledRK4(substeps=0)
    with pytest.raises(ParameterError, match="chunk = 0: must be an integer >= 1"):
        CompiledRK4(chunk=0)


def test_the_generated_code_does_not_grow_with_the_step_count(paper: Parameters, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Steps beyond the unrolled block are repeated by mapaccum: 64 steps per output step make a
    library about as large as 8 (unrolled, 64 had been 8x the code), with the same results to
    the accuracy of the finer steps. Compiled without optimisation (the library's size is then the
    generated code's, and gcc takes a quarter of the time) and with chunks of 8 output steps (fewer
    chunk Functions to generate)."""
    from wheelhop.model.solvers import compiler

    monkeypatch.setenv("WHEELHOP_CACHE", str(tmp_path))
    monkeypatch.setattr(compiler, "OPTIMISATION", ((compiler.MAX_SOURCE_BYTES, "-O0"),))
    structure, scenario = Structure(N=1), Scenario(tmax=1.0)
    coarse = simulate(paper, scenario, structure=structure, solver=CompiledRK4(substeps=8, chunk=8), cache=Cache())
    small = {p.name: p.stat().st_size for p in tmp_path.glob("*.so")}
    fine = simulate(paper, scenario, structure=structure, solver=CompiledRK4(substeps=64, chunk=8), cache=Cache())
    sizes = {p.name: p.stat().st_size for p in tmp_path.glob("*.so")}
    (large,) = (size for name, size in sizes.items() if name not in small)
    assert large < 1.5 * max(small.values())
    assert fine.acc_rms == pytest.approx(coarse.acc_rms, rel=1e-7) and fine.lift_offs == coarse.lift_offs
