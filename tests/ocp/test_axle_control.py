"""Control of a vehicle with axles (an actuator per axle) on the rigid road: the plant against the
quarter car's, the decoupled half car against two quarter cars, the wheelbase preview LQR's gains
against control.dlqr on the augmented system written here, the OCP's replay within its limits, and
``wheelhop preview --vehicle``."""

from __future__ import annotations

import json
import math

import casadi as ca
import control
import numpy as np
import pytest
import scipy.linalg

from wheelhop.analysis.cli import main
from wheelhop.analysis.studies.preview import applicable, preview_study
from wheelhop.model import Parameters, Scenario, Structure
from wheelhop.model.cache import Cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.axles import Axle, axle_vehicle
from wheelhop.model.physics.vehicle_library import built_in
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.base import CONTROLLERS
from wheelhop.ocp.controllers.preview_lqr import WheelbasePreviewLQR, axle_linear_model
from wheelhop.ocp.optimal.axle_plant import AxlePlant
from wheelhop.ocp.optimal.axle_preview import axle_grid, solve_axle_preview
from wheelhop.ocp.optimal.discretisation import MultipleShooting
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.optimal.preview import solve_structured
from wheelhop.ocp.optimal.problem import build_problem
from wheelhop.ocp.settings import AxleLimits, ControllerSettings

RIGID = Structure(N=0)
SETTINGS = ControllerSettings(ocp_lead=0.2, ocp_horizon=0.6)
#: Two solves of one problem by the Gauss-Newton SQP (steps below 1e-8 in the scaled variables,
#: HPIPM's residuals 1e-10: ocp/structured) agree in cost to far better than 1e-6, relatively ...
SQP = 1e-6
#: ... and in the controls to 1e-3 u_max: ahead of the bump the cost hardly depends on them, so the
#: QP's residual tolerance leaves them less well determined there (measured: 9e-5 u_max, not
#: reduced by a tighter SQP tolerance).
CONTROLS = 1e-3


def quarter_car_axle(paper: Parameters, position: float = 0.0) -> Axle:
    v = paper.vehicle
    return Axle(position=position, mass=v.m2, k_suspension=v.k1, c_suspension=v.c1, k_tyre=v.k2, c_tyre=v.c2, r0=v.r0, bL=v.bL)


def solve(plant: Plant | AxlePlant, grid: np.ndarray, case: ControlCase, limits: object) -> object:
    ocp = build_problem(plant, grid, limits, case.weights, keep_contact=True)  # type: ignore[arg-type]
    found = solve_structured(ocp, MultipleShooting(), np.repeat(plant.x0[:, None], grid.size, axis=1), False)
    return found["solution"]


def test_one_axle_at_the_centre_of_gravity_is_the_quarter_car(paper: Parameters) -> None:
    """The axle plant of one axle at the centre of gravity with the quarter car's values against the
    quarter car's plant on the rigid road: the same right-hand side and outputs at random states
    and forces (its states (z, theta, u, ...) mapped to (u1, u2, ...)), and the same OCP optimum."""
    scenario = Scenario(tmax=1.2)
    car = axle_vehicle(mass=paper.vehicle.m1, pitch_inertia=100.0, axles=(quarter_car_axle(paper),))
    axle, quarter = AxlePlant(car, scenario, cache=Cache()), Plant(paper, scenario, RIGID)
    rng = np.random.default_rng(3)
    pick = [0, 2, 3, 5]  # z, u, z', u' of (z, theta, u, z', theta', u')
    assert np.allclose(axle.x0[pick], quarter.x0, rtol=1e-12, atol=1e-15) and axle.Q0[0] == pytest.approx(quarter.Q0, rel=1e-12)
    for t in (0.3, 0.55, 0.62):
        x = axle.x0 + rng.normal(scale=[0.01, 0.0, 0.005, 0.1, 0.0, 0.1])
        u = rng.normal(scale=3000.0)
        fa, fq = np.array(axle.f(x, u, t, axle.q)).ravel(), np.array(quarter.f(x[pick], u, t, quarter.q)).ravel()
        assert np.allclose(fa[pick], fq, rtol=1e-12, atol=1e-9) and fa[1] == 0.0 and fa[4] == 0.0
        for a, q in zip(axle.outputs(x, u, t, axle.q), quarter.outputs(x[pick], u, t, quarter.q)):
            assert float(a) == pytest.approx(float(q), rel=1e-12, abs=1e-9)
    case = ControlCase.build(paper, scenario, RIGID, settings=SETTINGS)
    grid = np.linspace(0.3, 0.9, 121)
    sa, sq = solve(axle, grid, case, case.limits), solve(quarter, grid, case, case.limits)
    assert sa.cost == pytest.approx(sq.cost, rel=SQP)  # type: ignore[attr-defined]
    assert np.max(np.abs(sa.U - sq.U)) < CONTROLS * case.limits.u_max  # type: ignore[attr-defined]


def test_the_decoupled_half_car_is_two_quarter_cars(paper: Parameters) -> None:
    """The half car with pitch inertia M a b and the quarter car's values at each axle (body 2 m1):
    its OCP optimum is the sum of the optima of two quarter cars, the rear one meeting the bump
    (a + b) / V later, on the same grid, and its controls are theirs."""
    half = built_in("half-car")
    scenario = Scenario(tmax=2.0)
    case = ControlCase.build(paper, scenario, RIGID, settings=SETTINGS, vehicle=half)
    assert case.axles.u_max == pytest.approx((paper.vehicle.m1 * paper.g,) * 2, rel=1e-12)  # type: ignore[union-attr]
    plant = AxlePlant(half, scenario, cache=Cache())
    grid = axle_grid(case, plant)
    delay = 2.7 / scenario.V
    assert grid[-1] - grid[0] == pytest.approx(SETTINGS.ocp_horizon + delay, abs=SETTINGS.ocp_dt)
    both = solve(plant, grid, case, case.axles)
    front = solve(Plant(paper, scenario, RIGID), grid, case, case.limits)
    rear_scenario = Scenario(tmax=2.0, bump=type(scenario.bump)(t0=scenario.bump.t0 + delay))
    rear = solve(Plant(paper, rear_scenario, RIGID), grid, case, case.limits)
    assert both.cost == pytest.approx(front.cost + rear.cost, rel=SQP)  # type: ignore[attr-defined]
    assert np.max(np.abs(both.U - np.vstack([front.U, rear.U]))) < CONTROLS * case.limits.u_max  # type: ignore[attr-defined]


def test_the_linear_model_is_the_plant_linearised(paper: Parameters) -> None:
    """The preview LQR's model in absolute coordinates is the axle plant's Jacobian at rest (the
    actuator's columns included), on truck-2 (a vehicle that is not symmetric)."""
    truck = built_in("truck-2")
    case = ControlCase.build(paper, Scenario(tmax=1.0), RIGID, vehicle=truck)
    lin = axle_linear_model(truck, case.weights)
    plant = AxlePlant(truck, case.scenario, cache=Cache())
    x, u = ca.SX.sym("x", plant.nx), ca.SX.sym("u", plant.nu)
    J = ca.Function("J", [x, u], [ca.jacobian(plant.f(x, u, 0.0, plant.q), x), ca.jacobian(plant.f(x, u, 0.0, plant.q), u)])
    A, B = (np.array(m) for m in J(plant.x0, np.zeros(2)))
    assert np.allclose(lin.A, A, rtol=1e-9, atol=1e-9 * np.max(np.abs(A))) and np.allclose(lin.B_u, B, rtol=1e-9, atol=1e-15)


def test_the_wheelbase_preview_gains_against_dlqr(paper: Parameters) -> None:
    """The gains of the wheelbase preview LQR against control.dlqr on the augmented system written
    here: the model sampled by a zero-order hold (scipy.signal's), the chain of the front axle's
    ground velocities from D samples back to P ahead, the rear axle reading it D = (a + b) / (V Ts)
    samples back (linearly between the two samples around it)."""
    from scipy.signal import cont2discrete

    half = built_in("half-car")
    case = ControlCase.build(paper, Scenario(V=4.9, tmax=1.0), RIGID, vehicle=half, settings=ControllerSettings(preview=0.1))
    lqr = WheelbasePreviewLQR(case, cache=Cache())
    m = axle_linear_model(half, case.weights)
    Ts, n = case.settings.sample_time, m.A.shape[0]
    Ad, Bd, *_ = cont2discrete((m.A, np.hstack([m.B_u, m.B_w]), np.eye(n), np.zeros((n, 4))), Ts, method="zoh")
    Bu, Bw = Bd[:, :2], Bd[:, 2:]
    D = 2.7 / (4.9 * Ts)  # 55.1 samples
    back, ahead = math.ceil(D), 10
    L = back + ahead
    E = np.zeros((2, L))
    E[0, back] = 1.0  # the front axle: the present sample
    f = math.floor(D)
    E[1, back - f] += 1.0 - (D - f)
    if D > f:
        E[1, back - f - 1] += D - f
    A_aug = scipy.linalg.block_diag(Ad, np.eye(L, k=1))
    A_aug[:n, n:] = Bw @ E
    B_aug = np.vstack([Bu, np.zeros((L, 2))])
    Z = np.hstack([m.Cz, m.Ez @ E])
    K, _, _ = control.dlqr(A_aug, B_aug, Z.T @ Z, m.Dz.T @ m.Dz + case.weights.w_u * np.eye(2), Z.T @ m.Dz)
    K = np.asarray(K)
    scale = np.max(np.abs(K))
    assert lqr.back == back and lqr.ahead == ahead
    assert np.max(np.abs(lqr.Kx - K[:, :n])) < 1e-6 * scale and np.max(np.abs(lqr.Kw - K[:, n:])) < 1e-6 * scale
    # the rear axle's preview: its actuator's gains on the chain's past samples, which only the front axle has met
    assert np.max(np.abs(lqr.Kw[1, :back])) > 1e-2 * np.max(np.abs(lqr.Kw[1]))


def test_the_replayed_ocp_holds_its_limits(paper: Parameters) -> None:
    """The half car's contact-keeping OCP over the paper's bump, replayed on the hybrid simulator
    (unilateral contact): no tyre lifts off, the positions follow the prediction within 1 mm, the
    forces and travels stay within each axle's limits, and the OCP's tyre forces are above the
    floor at every node."""
    half = built_in("half-car")
    case = ControlCase.build(paper, Scenario(tmax=2.0), RIGID, settings=ControllerSettings(ocp_horizon=1.0), vehicle=half)
    result = solve_axle_preview(case, cache=Cache())
    assert result.check.passed and result.check.lift_offs == 0
    replay, ax = result.replay, case.axles
    assert np.all(replay.signals["R"].min(axis=0) > 0.0)
    assert np.all(np.abs(replay.u).max(axis=0) <= np.array(ax.u_max) * (1 + 1e-9))  # type: ignore[union-attr, arg-type]
    out = result.plant.evaluate(result.solution.X[:, :-1], result.solution.U, result.solution.t[:-1])
    assert out["Q_if_contact"].min() >= ax.Q_min[0] * (1 - 1e-6)  # type: ignore[union-attr]
    assert np.max(np.abs(out["travel"] - result.plant.travel0[:, None])) <= ax.travel_max[0] * (1 + 1e-6)  # type: ignore[union-attr]


def test_the_controllers_of_each_vehicle(paper: Parameters) -> None:
    """A case chooses its controllers: the quarter car's are unchanged; a vehicle with axles gets
    the passive, the OCP, the NMPC and the wheelbase preview LQR, and a quarter-car controller is refused for it."""
    quarter = ControlCase.build(paper, Scenario(tmax=1.0), RIGID)
    half = ControlCase.build(paper, Scenario(tmax=1.0), RIGID, vehicle=built_in("half-car"))
    assert set(applicable(half)) == {"passive-axles", "ocp-axles", "wheelbase-lqr", "nmpc-axles"}
    assert not set(applicable(half)) & set(applicable(quarter))
    with pytest.raises(ParameterError, match="does not control this case"):
        preview_study(half, ["lqr"], show_progress=False)
    with pytest.raises(ParameterError, match="two axles or more"):
        CONTROLLERS["wheelbase-lqr"](ControlCase.build(paper, Scenario(tmax=1.0), RIGID, vehicle=axle_vehicle(axles=(Axle(),))))
    with pytest.raises(ParameterError, match="vehicle with axles"):
        CONTROLLERS["passive-axles"](quarter)
    with pytest.raises(ParameterError, match="each axle's three limits"):
        AxleLimits((1.0, 2.0), (0.1,), (500.0, 500.0))


def test_the_command_with_a_vehicle(capsys: pytest.CaptureFixture[str], tmp_path) -> None:  # type: ignore[no-untyped-def]
    """``wheelhop preview --vehicle half-car --json``: a row per controller with the per-axle keys;
    a vehicle file, its speed taken unless --speed gives one; an unknown vehicle is one line on stderr, exit 2."""
    args = ["preview", "--json", "--modes", "0", "--set", "tmax=1.0", "--vehicle", "half-car", "--controller", "passive-axles",
            "--controller", "wheelbase-lqr"]  # fmt: skip
    assert main(args) == 0
    data = json.loads(capsys.readouterr().out)
    rows = data["controllers"]
    assert [r["controller"] for r in rows] == ["passive-axles", "wheelbase-lqr"] and len(data["axle_limits"]) == 2
    for r in rows:
        assert "pitch_acc_rms" in r and [a["axle"] for a in r["axles"]] == [1, 2]
        assert set(r["axles"][0]) >= {"Q_rms", "Q_min", "travel", "u_rms"}
    assert rows[0]["axles"][0]["u_rms"] == 0.0 and rows[1]["axles"][0]["u_rms"] > 0.0
    path = tmp_path / "truck.toml"
    path.write_text('[[vehicles]]\nkind = "axles"\nmass = 16200.0\npitch_inertia = 93457.0\n'
                    + "".join(f"[[vehicles.axles]]\nposition = {p}\nmass = 700.0\nk_suspension = 400e3\nc_suspension = 10e3\nk_tyre = 1750e3\n"
                              f"c_tyre = 3e3\n" for p in (3.5, -2.0)))  # fmt: skip
    assert main(["preview", "--json", "--modes", "0", "--set", "tmax=1.0", "--vehicle", str(path), "--controller", "passive-axles"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["controllers"][0]["axles"][1]["Q_min"] > 0.0 and data["speed_kmh"] == pytest.approx(15.0)  # the default: the file gives no speed
    path.write_text(path.read_text().replace("pitch_inertia = 93457.0\n", "pitch_inertia = 93457.0\nspeed = 36.0\n"))
    assert main(["preview", "--json", "--modes", "0", "--set", "tmax=1.0", "--vehicle", str(path), "--controller", "passive-axles"]) == 0
    assert json.loads(capsys.readouterr().out)["speed_kmh"] == pytest.approx(36.0)  # the file's speed
    assert (
        main(["preview", "--json", "--modes", "0", "--set", "tmax=1.0", "--speed", "30", "--vehicle", str(path), "--controller", "passive-axles"])
        == 0
    )
    assert json.loads(capsys.readouterr().out)["speed_kmh"] == pytest.approx(30.0)  # --speed over the file's
    assert main(["preview", "--modes", "0", "--vehicle", "bus"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "quarter-car, half-car" in err[0]
    assert main(["preview", "--modes", "0", "--vehicle", "half-car", "--controller", "lqr"]) == 2
    assert "does not control this case" in capsys.readouterr().err


def test_the_nmpc_of_the_half_car(paper: Parameters) -> None:
    """The NMPC of the half car over the paper's bump on the hybrid simulator: each axle's force
    within its bound, every sample's QP solved, and the ride and the contact better than the
    passive car's (which lifts both axles off)."""
    case = ControlCase.build(paper, Scenario(tmax=1.6), RIGID, vehicle=built_in("half-car"))
    rows, runs = preview_study(case, ["passive-axles", "nmpc-axles"], cache=Cache(), show_progress=False)
    passive, nmpc = rows
    assert np.all(np.abs(runs["nmpc-axles"].u).max(axis=0) <= np.array(case.axles.u_max) * (1 + 1e-12))  # type: ignore[union-attr, arg-type]
    assert nmpc["nmpc"]["qp_failures"] == 0 and nmpc["timings"]["step"]["median"] > 0.0
    assert nmpc["acc_rms"] < 0.5 * passive["acc_rms"]
    assert sum(a["t_lc"] for a in nmpc["axles"]) < 0.5 * sum(a["t_lc"] for a in passive["axles"])


def test_on_the_paper_beam_the_plant_keeps_the_energy_balance(paper: Parameters) -> None:
    """The axle plant on the paper's beam (truck-2 fixed at mid-span, 6 modes, the consistent load
    width): its energy (the modes' and the vehicle's, written in the plant) changes along its own
    dynamics at the rate the crossing model's power terms give, -D + P_patch (flat road before the
    bump, the axles standing still, no actuator force), at random states; at the static state the
    state derivative vanishes."""
    from wheelhop.model.physics.crossing import build_crossing_model

    truck = built_in("truck-2")
    structure = Structure(N=6, load_width="consistent")
    plant = AxlePlant(truck, Scenario(tmax=1.0), cache=Cache(), params=paper, structure=structure)
    model = build_crossing_model(plant.structure, plant.scenario.profile, Cache())
    x = ca.SX.sym("x", plant.nx)
    rate = ca.Function("rate", [x], [ca.dot(ca.gradient(plant.energy(x), x), plant.f(x, ca.DM.zeros(2), 0.1, plant.q))])
    powers = ca.Function("powers", [model.t, model.x, model.s, model.u, model.base], [model.integrands])
    base = plant.q[:-1]
    assert np.max(np.abs(np.array(plant.f(plant.x0, ca.DM.zeros(2), 0.1, plant.q)))) < 1e-9
    rng = np.random.default_rng(5)
    for _ in range(3):
        xs = plant.x0 + rng.normal(scale=1e-3, size=plant.nx) * (1 + 10 * (np.arange(plant.nx) >= plant.nx // 2))
        D, road, patch, convective = np.array(powers(0.1, xs, np.ones(2), np.zeros(2), base)).ravel()
        assert road == 0.0 and abs(convective) < 1e-12
        assert float(rate(xs)) == pytest.approx(-D + patch, rel=1e-9, abs=1e-9 * D)


def test_an_infeasible_axle_ocp_is_a_row_with_its_least_violation(paper: Parameters) -> None:
    """The half car over the paper's bump with the tight limits (5 kN, 0.10 m at each axle): no
    solution keeps the tyres on the road; the OCP controller's row says so, with the least
    violation (the travel needed above 0.10 m)."""
    from wheelhop.ocp.controllers.axle_ocp import AxleOCPReplay
    from wheelhop.ocp.settings import TIGHT_LIMITS

    case = ControlCase.build(
        paper, Scenario(tmax=1.5), RIGID, TIGHT_LIMITS, settings=ControllerSettings(ocp_horizon=0.8), vehicle=built_in("half-car")
    )
    assert case.axles.u_max == (5000.0, 5000.0)  # type: ignore[union-attr]
    result, row = AxleOCPReplay(case, cache=Cache(), hybrid="never").run()
    assert result is None and row["status"] == "infeasible" and "keeping the wheel on the road needs" in row["reason"]
    assert row["least_violation"][0]["travel_needed_m"] > 0.10


@pytest.mark.slow  # 17 s: the hybrid OCP with its homotopy, run by CI with the slow marker
def test_the_hybrid_axle_ocp_lets_each_tyre_fly(paper: Parameters) -> None:
    """With the tight limits the OCP cannot keep the tyres on the road; the hybrid OCP (smoothed
    unilateral contact per axle, homotopy to 20 N) is solved instead, and its replay on the hybrid
    simulator lifts the front and then the rear tyre off and lands them, in the predicted order, each
    axle's switches named, with the positions within the replay's 1 mm. (Its switch times differ
    from the smoothed prediction's by a few ms: the quarter car's multi-phase refinement, which
    brings them within 1 ms, is not done for the axles.)"""
    from wheelhop.ocp.settings import TIGHT_LIMITS

    case = ControlCase.build(
        paper, Scenario(tmax=1.5), RIGID, TIGHT_LIMITS, settings=ControllerSettings(ocp_horizon=0.8), vehicle=built_in("half-car")
    )
    result = solve_axle_preview(case, cache=Cache())
    check = result.check
    assert result.hybrid and result.keeping_contact is not None and result.keeping_contact.tau > 0.0
    assert [(a, k) for _, a, k in check.replay_events] == [(1, "lift-off"), (1, "touch-down"), (2, "lift-off"), (2, "touch-down")]
    assert np.isfinite(check.event_time_error) and check.displacement_error <= 1e-3
    assert np.all(np.abs(result.replay.u).max(axis=0) <= 5000.0 * (1 + 1e-9))
