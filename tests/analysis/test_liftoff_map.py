"""Lift-off maps: the onset found by bisection brackets the first lift-off to the tolerance."""

from __future__ import annotations

import pytest

from wheelhop.analysis.liftoff_map import liftoff_map, onset
from wheelhop.model.parameters import Parameters, from_kmh
from wheelhop.model.simulate import simulate

FAST = Parameters().with_values(N=0, tmax=2.0)


@pytest.mark.parametrize("kmh", [10.0, 25.0])
def test_onset_is_bracketed_to_1_mm(kmh: float) -> None:
    found = onset(FAST, kmh, "hE", 0.01, 0.2, 1e-3)
    h = found["onset"]
    assert h is not None and found["evaluations"] <= 2 + 8
    below = simulate(FAST.with_values(V=from_kmh(kmh), hE=h - 1e-3))
    above = simulate(FAST.with_values(V=from_kmh(kmh), hE=h + 1e-3))
    assert below.lift_offs == 0 and above.lift_offs >= 1


def test_onset_outside_the_range_is_reported() -> None:
    assert onset(FAST, 15.0, "hE", 0.001, 0.005, 1e-3)["note"] == "no lift-off in the range"


def test_map_over_speed_and_tyre_damping() -> None:
    found = liftoff_map(FAST, [10.0, 20.0], "c2", [5000.0, 30000.0, 62000.0], tol=500.0, workers=2)
    assert len(found["t_lc"]) == 3 and len(found["t_lc"][0]) == 2
    assert all(x is not None for row in found["lift_offs"] for x in row)
    # each cell is the run it names
    direct = simulate(FAST.with_values(V=from_kmh(20.0), c2=30000.0))
    assert found["t_lc"][1][1] == pytest.approx(direct.t_lc, abs=1e-12)
    assert found["lift_offs"][1][1] == direct.lift_offs
    assert len(found["onset"]) == 2 and not found["failures"]
