"""The compiled fast path: the same results as the plain IDAS path, and a disk cache."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from wheelhop.model.hybrid import SolverOptions
from wheelhop.model.parameters import Parameters, from_kmh
from wheelhop.model.simulate import simulate

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None, reason="no C compiler")
SCALE = 1e3  # global error allowed, in units of IDAS's rtol


@pytest.fixture()
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("WHEELHOP_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


@pytest.mark.parametrize("kmh,contact,N", [(15, "unilateral", 5), (25, "paper", 5), (20, "bonded", 0)])
def test_compiled_equals_plain(paper: Parameters, cache: Path, kmh: float, contact: str, N: int) -> None:
    params = paper.with_values(V=from_kmh(kmh), N=N)
    plain = simulate(params, contact=contact)
    fast = simulate(params, contact=contact, options=SolverOptions(compiled=True))
    rtol = SolverOptions().rtol
    assert fast.acc_rms == pytest.approx(plain.acc_rms, rel=SCALE * rtol)
    assert fast.Q_rms == pytest.approx(plain.Q_rms, rel=SCALE * rtol)
    assert fast.t_lc == pytest.approx(plain.t_lc, abs=1e-6 * max(1, len(plain.switches)))  # 1 us per switch
    assert [e.name for e in fast.switches] == [e.name for e in plain.switches]
    np.testing.assert_allclose([e.t for e in fast.switches], [e.t for e in plain.switches], atol=1e-6)
    assert fast.t.shape == plain.t.shape
    np.testing.assert_allclose(fast.q[:, :2], plain.q[:, :2], atol=1e-6)  # displacements [m]


def test_libraries_are_cached_by_model(paper: Parameters, cache: Path) -> None:
    simulate(paper.with_values(N=1), options=SolverOptions(compiled=True))
    libraries = sorted(cache.glob("*.so"))
    assert len(libraries) == 1
    stamp = libraries[0].stat().st_mtime_ns
    # Another speed and bump height: the same model, so the same library (from the in-process cache
    # or from disk), never compiled again.
    from wheelhop.model import hybrid

    hybrid._CACHE.clear()
    simulate(paper.with_values(N=1, V=from_kmh(25), hE=0.1), options=SolverOptions(compiled=True))
    assert sorted(cache.glob("*.so")) == libraries and libraries[0].stat().st_mtime_ns == stamp
    # Another structure: another library.
    simulate(paper.with_values(N=2), options=SolverOptions(compiled=True))
    assert len(list(cache.glob("*.so"))) == 2


def test_compiled_rejects_casadi_events() -> None:
    from wheelhop.model.errors import ParameterError

    with pytest.raises(ParameterError, match="the compiled path locates switches itself"):
        SolverOptions(compiled=True, events="casadi")
