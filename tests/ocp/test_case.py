"""The control case resolved once, the controllers' constructor shape and registry, and the preview
study over the registry (a controller registered here runs in it)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from wheelhop.analysis.cli import main
from wheelhop.analysis.studies.preview import format_table, preview_study
from wheelhop.model import Parameters, Scenario, Structure
from wheelhop.model.cache import Cache
from wheelhop.model.errors import ParameterError
from wheelhop.ocp import settings as settings_module
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.base import CONTROLLERS, SampledController
from wheelhop.ocp.controllers.replay import OCPReplay
from wheelhop.ocp.settings import TIGHT_LIMITS, ControllerSettings, ControlLimits

RIGID = Structure(N=0)
PUSH = 1000.0  # [N]
TIMINGS = {"prep": {"median": 1e-3, "p95": 2e-3, "max": 3e-3}, "feedback": {"median": 4e-4, "p95": 5e-4, "max": 6e-4},
           "step": {"median": 1.5e-3, "p95": 2.5e-3, "max": 3.5e-3}}  # fmt: skip


@CONTROLLERS.register("test-push")
class Push(SampledController):
    """A constant force, registered from this module, timing its (pretended) steps."""

    def __init__(self, case: ControlCase, *, cache: Cache | None = None) -> None:
        super().__init__(case, cache=cache)
        self.stats = {"timings": TIMINGS, "method": "constant push"}

    def force(self, t: float, x: np.ndarray, state: object) -> float:
        return self.clip(PUSH)


@pytest.fixture
def counted(monkeypatch: pytest.MonkeyPatch) -> dict[str, int]:
    """Counts of the limits' resolutions and of the road's sampling for travel_max."""
    calls = {"resolved": 0, "road_travel": 0}
    resolved, road_travel = ControlLimits.resolved, settings_module.road_travel

    def counting_resolved(self: ControlLimits, *args: object) -> ControlLimits:
        calls["resolved"] += 1
        return resolved(self, *args)

    def counting_road_travel(*args: object) -> float:
        calls["road_travel"] += 1
        return road_travel(*args)

    monkeypatch.setattr(ControlLimits, "resolved", counting_resolved)
    monkeypatch.setattr(settings_module, "road_travel", counting_road_travel)
    return calls


def test_the_case_holds_the_derived_values(paper: Parameters) -> None:
    case = ControlCase.build(paper, Scenario(), RIGID)
    assert case.limits.u_max == pytest.approx(paper.vehicle.m1 * paper.g) and case.limits.travel_max == pytest.approx(0.15)
    assert case.configured == ControlLimits()
    assert case.static.Q0 == pytest.approx((paper.vehicle.m1 + paper.vehicle.m2) * paper.g)
    assert 0.0 < case.patch < 2 * paper.vehicle.r0
    with pytest.raises(ParameterError, match="truncation"):
        ControlCase.build(paper, structure=Structure(N=2, truncation="static"))


def test_one_preview_study_resolves_the_limits_once(paper: Parameters, counted: dict[str, int]) -> None:
    """Every controller of the default comparison, the OCP included, on one case: the limits are
    resolved once and the road sampled once for travel_max, when the case is built."""
    case = ControlCase.build(paper, Scenario(tmax=1.0), RIGID, settings=ControllerSettings(ocp_lead=0.2, ocp_horizon=0.5))
    assert counted == {"resolved": 1, "road_travel": 1}
    rows, runs = preview_study(case, cache=Cache(), show_progress=False)
    assert counted == {"resolved": 1, "road_travel": 1}
    quarter_car = [name for name, cls in CONTROLLERS.items() if cls.applies(case)]  # the vehicles with axles have their own
    assert "passive-axles" in CONTROLLERS and "passive-axles" not in quarter_car
    assert [r["controller"] for r in rows] == quarter_car and set(runs) == set(quarter_car)
    for name, run in runs.items():
        assert np.abs(run.u).max() <= case.limits.u_max * (1 + 1e-12), name


def test_the_command_resolves_the_limits_once(counted: dict[str, int], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["preview", "--json", "--modes", "0", "--set", "tmax=1.2", "--controller", "passive", "--controller", "skyhook"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert counted == {"resolved": 1, "road_travel": 1}
    assert data["limits"]["travel_max"] == 0.15 and data["limits"]["travel_max_from"] == "road height"


def test_a_registered_controller_runs_in_the_preview_study(paper: Parameters) -> None:
    """A controller defined and registered here runs through the study by its name, with the
    shared constructor; its force is what it computes, and its step timings reach the row and
    the table."""
    assert "test-push" in CONTROLLERS and CONTROLLERS["test-push"] is Push
    case = ControlCase.build(paper, Scenario(tmax=1.0), RIGID)
    rows, runs = preview_study(case, ["passive", "test-push"], show_progress=False)
    push = runs["test-push"]
    assert np.all(push.u[push.t >= case.scenario.dt] == PUSH) and rows[1]["u_max"] == PUSH
    assert np.all(runs["passive"].u == 0.0)
    assert rows[1]["timings"] == TIMINGS and rows[1]["method"] == "constant push" and "timings" not in rows[0]
    table = format_table(rows, case.scenario.V, case.limits)
    assert "constant push: step median 1.5 ms (95 %: 2.5, worst 3.5); prep median 1.0 ms" in table
    assert "feedback median 0.4 ms" in table


def test_controllers_share_one_constructor_and_unknown_names_are_refused(paper: Parameters) -> None:
    case = ControlCase.build(paper, Scenario(tmax=1.0), RIGID)
    for name in ("passive", "skyhook", "lqr", "preview-lqr", "mpc", "ocp"):
        controller = CONTROLLERS[name](case, cache=None)
        assert controller.case is case and controller.limits is case.limits
    with pytest.raises(ParameterError, match="controller = 'pid': must be one of passive, skyhook"):
        preview_study(case, ["pid"], show_progress=False)
    with pytest.raises(ParameterError, match="must be a ControlCase"):
        CONTROLLERS["lqr"](paper)


def test_an_infeasible_ocp_is_a_row_with_its_least_violation(paper: Parameters) -> None:
    """The OCP replay with the tight limits and no flight allowed: no run, and a row that says why,
    with the least violation (the travel needed above the 0.10 m limit)."""
    case = ControlCase.build(paper, Scenario(tmax=1.5), RIGID, TIGHT_LIMITS, settings=ControllerSettings(ocp_horizon=1.0))
    result, row = OCPReplay(case, hybrid="never").run()
    assert result is None and row["status"] == "infeasible" and "keeping the wheel on the road needs" in row["reason"]
    assert row["least_violation"][0]["travel_needed_m"] > 0.10
    assert "ocp          infeasible: the limits admit no solution: keeping the wheel" in format_table(
        [{"controller": "ocp", **row}], case.scenario.V, case.limits
    )
