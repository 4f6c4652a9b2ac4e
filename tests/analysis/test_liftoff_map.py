"""Lift-off maps: the onset found by bisection brackets the first lift-off to the tolerance."""

from __future__ import annotations

import pytest

from wheelhop.analysis.studies.config import Config
from wheelhop.analysis.studies.liftoff_map import liftoff_map, onset
from wheelhop.analysis.studies.parallel import RunSetup
from wheelhop.model import Scenario, Structure, from_kmh, simulate
from wheelhop.model.errors import ParameterError

FAST = RunSetup(Config().with_values(N=0, tmax=2.0))
RIGID = Structure(N=0)


def run(kmh: float, **values: float):
    return simulate(FAST.config.params.with_values(**{k: v for k, v in values.items() if k != "hE"}),
                    Scenario(V=from_kmh(kmh), tmax=2.0).with_values(**{k: v for k, v in values.items() if k == "hE"}),
                    structure=RIGID)  # fmt: skip


@pytest.mark.parametrize("kmh", [10.0, 25.0])
def test_onset_is_bracketed_to_1_mm(kmh: float) -> None:
    found = onset(FAST, kmh, "hE", 0.01, 0.2, 1e-3)
    h = found["onset"]
    assert h is not None and found["evaluations"] <= 2 + 8
    assert run(kmh, hE=h - 1e-3).lift_offs == 0 and run(kmh, hE=h + 1e-3).lift_offs >= 1


def test_onset_outside_the_range_is_reported() -> None:
    assert onset(FAST, 15.0, "hE", 0.001, 0.005, 1e-3)["note"] == "no lift-off in the range"


def test_map_over_speed_and_tyre_damping() -> None:
    found = liftoff_map(FAST, [10.0, 20.0], "c2", [5000.0, 30000.0, 62000.0], tol=500.0, workers=2, show_progress=False)
    assert len(found["t_lc"]) == 3 and len(found["t_lc"][0]) == 2
    assert all(x is not None for row in found["lift_offs"] for x in row)
    # each cell is the run it names
    direct = run(20.0, c2=30000.0)
    assert found["t_lc"][1][1] == pytest.approx(direct.t_lc, abs=1e-12)
    assert found["lift_offs"][1][1] == direct.lift_offs
    assert len(found["onset"]) == 2 and not found["failures"]


def test_bad_ranges_are_refused_before_any_run() -> None:
    with pytest.raises(ParameterError, match="^hE = -0.01: must be > 0$"):
        liftoff_map(FAST, [10.0], "hE", [-0.01, 0.1], show_progress=False)
    with pytest.raises(ParameterError, match="^contact_law = 'xyz'"):
        RunSetup(Config(), contact="xyz")


def test_an_integer_field_is_bisected_over_the_integers(monkeypatch: pytest.MonkeyPatch) -> None:
    """N is bisected over the integers: on a stand-in run where lift-off starts at N = 7, the onset
    is 7 exactly, found in about log2(range) runs, every one at an integer."""
    import wheelhop.analysis.studies.liftoff_map as module

    asked: list[object] = []

    def stand_in(task):
        value = dict(task.values)["N"]
        asked.append(value)
        return {"status": "ok", "lift_offs": int(value >= 7)}

    monkeypatch.setattr(module, "run_task", stand_in)
    found = onset(FAST, 10.0, "N", 0, 40, tol=1e-3, integer=True)
    assert found["onset"] == 7 and all(isinstance(v, int) for v in asked) and found["evaluations"] <= 2 + 6


def test_a_map_over_N_uses_integer_values_and_tolerance() -> None:
    found = liftoff_map(FAST, [30.0], "N", [0, 1, 2], workers=1, show_progress=False)
    assert found["values"] == [0, 1, 2] and found["tolerance"] == 1 and not found["failures"]
    assert found["onset"][0]["note"] == "lift-off across the whole range" and all(row[0] >= 1 for row in found["lift_offs"])
