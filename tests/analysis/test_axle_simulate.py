"""``wheelhop simulate --vehicle NAME|FILE.toml``: a vehicle with axles on the rigid road and on the
paper's road, against the library's crossing run set up by hand here, the decoupled half car
against two quarter-car runs of the quarter car's own model, and ``--vehicle quarter-car`` against
the default quarter car path."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from figure_checks import check_figure  # noqa: E402

from wheelhop.analysis.cli import main  # noqa: E402
from wheelhop.analysis.studies.axle_plots import axle_run_figure  # noqa: E402
from wheelhop.analysis.studies.axle_run import axle_summary, run_axles  # noqa: E402
from wheelhop.model.physics.crossing import CrossingStructure  # noqa: E402
from wheelhop.model.physics.equations import Structure  # noqa: E402
from wheelhop.model.physics.parameters import Parameters  # noqa: E402
from wheelhop.model.physics.span import Span  # noqa: E402
from wheelhop.model.physics.vehicle_library import built_in, half_car  # noqa: E402
from wheelhop.model.physics.vehicles import Passage  # noqa: E402
from wheelhop.model.scenario import Scenario  # noqa: E402
from wheelhop.model.solvers.crossing import simulate_crossing  # noqa: E402
from wheelhop.model.solvers.simulate import simulate  # noqa: E402
from wheelhop.model.traffic import Traffic  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "vehicles" / "truck-2.toml"
KEYS = {"acc_rms", "Q_rms", "t_lc", "acc_peak", "Q_peak", "Q_min", "travel_max", "lift_offs", "first_lift_off", "events", "contact", "method",
        "solver", "road", "structure", "scenario", "stats", "pitch_acc_rms", "axles", "vehicle"}  # fmt: skip
AXLE_KEYS = {"name", "Q_rms", "Q_min", "t_lc", "lift_offs", "first_lift_off"}


def run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def json_of(capsys: pytest.CaptureFixture[str], *args: str) -> dict:
    code, out, err = run(capsys, "simulate", *args, "--json")
    assert code == 0, err
    return json.loads(out)


def trapezoid_rms(t: np.ndarray, y: np.ndarray) -> float:
    return float(np.sqrt(np.trapezoid(y * y, t) / (t[-1] - t[0])))


def test_the_rigid_road_run_is_the_library_crossing_set_up_by_hand(capsys: pytest.CaptureFixture[str]) -> None:
    """truck-2 from the example file on the paper's bump, rigid road: the command's JSON against
    simulate_crossing with the vehicle kept on a span's approach written here (the front axle reading
    the road at V t), the same solver: equal to rounding. The file's speed (90 km/h) is the run's."""
    got = json_of(capsys, "--vehicle", str(EXAMPLE), "--modes", "0")
    assert set(got) == KEYS and [set(a) for a in got["axles"]] == [AXLE_KEYS] * 2
    car, V = built_in("truck-2"), 25.0
    assert got["scenario"]["V"] == pytest.approx(V, rel=1e-15)
    scenario = Scenario(V=V)
    traffic = Traffic(passages=(Passage(car, V=V, entry=6.0),), road=scenario.profile, approach=V * 6.0, duration=scenario.tmax, dt=scenario.dt)
    r = simulate_crossing(Span(), traffic, structure=CrossingStructure(N=0, kinds=(Passage(car).kind,)))  # no span modes: the rigid road
    R = r.signals["R"]
    assert got["Q_min"] == pytest.approx(float(R.min()), abs=1e-9 * car.weight(9.81))
    assert got["acc_rms"] == pytest.approx(trapezoid_rms(r.t, r.signals["body_acc"][:, 0]), rel=1e-12)
    assert got["Q_rms"] == pytest.approx(trapezoid_rms(r.t, R.sum(axis=1)), rel=1e-12)
    assert got["pitch_acc_rms"] == pytest.approx(trapezoid_rms(r.t, car.pitch_acceleration(r.x)), rel=1e-12)
    events = [(e.t, e.name, int(e.contact[-1])) for e in r.switches()]
    assert [(e["kind"], e["axle"]) for e in got["events"]] == [(name, axle) for _, name, axle in events] and events
    assert [e["t"] for e in got["events"]] == pytest.approx([t for t, _, _ in events], rel=1e-12)
    for i, a in enumerate(got["axles"]):
        assert a["lift_offs"] == sum(1 for _, name, axle in events if axle == i + 1 and name == "lift-off")
        assert a["Q_rms"] == pytest.approx(trapezoid_rms(r.t, R[:, i]), rel=1e-12)
    assert got["lift_offs"] == sum(a["lift_offs"] for a in got["axles"])
    # The file and the built-in name at the file's speed are one vehicle.
    named = json_of(capsys, "--vehicle", "truck-2", "--modes", "0", "--speed", "90")
    assert {k: named[k] for k in ("acc_rms", "Q_rms", "axles")} == {k: got[k] for k in ("acc_rms", "Q_rms", "axles")}


def test_the_decoupled_half_car_is_two_quarter_cars(capsys: pytest.CaptureFixture[str]) -> None:
    """The built-in half car (J = M a b, a = b: each end the paper's quarter car) on the rigid road
    over the paper's bump, by the command, against the quarter car's own model (simulate, N = 0):
    the front axle is that quarter car, the rear one the same l / V later; the body's centre of
    gravity moves as their mean, its pitch as their difference over l. The two models integrate
    different coordinates with different solvers, each to its tolerances (measured: switch times
    within 7e-10 s, RMS within 1e-8): the bounds hold with a margin of 100."""
    got = json_of(capsys, "--vehicle", "half-car", "--modes", "0")
    car = half_car()
    l = car.axles[0].position - car.axles[1].position
    scenario = Scenario()
    q = simulate(Parameters(), scenario, structure=Structure(N=0))
    tau = l / scenario.V
    lifts = [e.t for e in q.switches if e.name == "lift-off"]
    front, rear = got["axles"]
    assert front["first_lift_off"] == pytest.approx(lifts[0], abs=1e-7)
    assert rear["first_lift_off"] == pytest.approx(lifts[0] + tau, abs=1e-7)
    assert front["t_lc"] == pytest.approx(q.t_lc, abs=1e-7) and rear["t_lc"] == pytest.approx(q.t_lc, abs=1e-7)
    assert front["lift_offs"] == rear["lift_offs"] == q.lift_offs
    t, first = np.unique(q.t, return_index=True)
    a = q.body_acc[first]
    delayed = np.interp(t - tau, t, a, left=0.0)
    assert got["acc_rms"] == pytest.approx(trapezoid_rms(t, 0.5 * (a + delayed)), rel=1e-6)
    assert got["pitch_acc_rms"] == pytest.approx(trapezoid_rms(t, (a - delayed) / l), rel=1e-6)
    assert front["Q_rms"] == pytest.approx(trapezoid_rms(q.t, q.Q), rel=1e-8)


@pytest.mark.parametrize("N", [0, 5])
def test_the_quarter_car_as_a_vehicle_is_the_default_quarter_car(capsys: pytest.CaptureFixture[str], N: int) -> None:
    """``--vehicle quarter-car`` (the configuration's quarter car as a one-axle vehicle, through the
    crossing model: on the paper's road 2N beam modes, the N symmetric ones the quarter car's)
    against the default path: the same switches, times in flight, peaks and travel to the solvers'
    tolerances (measured 8e-9 s, 4e-9 relative). Not bitwise: the crossing model integrates other
    coordinates (and leaves out the beam's sag under its own weight, which moves no body), and its
    RMS are trapezoids over the output points, while the quarter car's are quadratures (they differ
    by the trapezoid's error, 3e-4 on the tyre force at 1 ms): the vehicle's RMS are checked
    against the trapezoid of the default run's own signals."""
    default = json_of(capsys, "--modes", str(N))
    got = json_of(capsys, "--modes", str(N), "--vehicle", "quarter-car")
    assert [e["kind"] for e in got["events"]] == [e["kind"] for e in default["events"]] and all(e["axle"] == 1 for e in got["events"])
    np.testing.assert_allclose([e["t"] for e in got["events"]], [e["t"] for e in default["events"]], rtol=0.0, atol=1e-6)
    for key in ("t_lc", "first_lift_off"):
        assert got[key] == pytest.approx(default[key], abs=1e-6)
    for key in ("acc_peak", "Q_peak", "travel_max"):
        assert got[key] == pytest.approx(default[key], rel=1e-6)
    q = simulate(Parameters(), Scenario(), structure=Structure(N=N))
    assert got["acc_rms"] == pytest.approx(trapezoid_rms(q.t, q.body_acc), rel=1e-6)
    assert got["Q_rms"] == pytest.approx(trapezoid_rms(q.t, q.Q), rel=1e-6)
    assert got["pitch_acc_rms"] == 0.0 and got["axles"][0]["t_lc"] == got["t_lc"]


def test_the_paper_road_run_and_its_figure(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """The half car on the paper's road (N = 2: four beam modes), by the command and by the library
    call; the figure (body, pitch, a tyre force per axle with its lift-offs) passes the checks."""
    plot = tmp_path / "run.png"
    got = json_of(capsys, "--vehicle", "half-car", "--modes", "2", "--plot", str(plot))
    assert plot.stat().st_size > 0 and got["structure"] == {"N": 2, "beam_modes": 4}
    r = run_axles(half_car(), Parameters(), 2, Scenario())
    summary = axle_summary(r, "unilateral", Scenario().profile.describe(), "half-car")
    assert got["axles"] == summary["axles"] and got["acc_rms"] == summary["acc_rms"]
    np.testing.assert_allclose(
        r.signals["position"][0], Parameters().road.L / 2 + np.array([a.position for a in half_car().axles]), rtol=0, atol=1e-12
    )
    check_figure(axle_run_figure(r, summary), "simulate_vehicle")


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--vehicle", "truck-9"], "invalid choice"),
        (["--vehicle", "missing.toml"], "--vehicle"),
        (["--vehicle", "half-car", "--save", "out.csv"], "--save"),
        (["--vehicle", "half-car", "--method", "paper-rk4"], "does not run a vehicle with axles"),
        (["--vehicle", "half-car", "--set", "truncation=static"], "truncation"),
    ],
)
def test_bad_vehicles_are_refused(capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch, args: list[str],
                                  words: str) -> None:  # fmt: skip
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, "simulate", *args)
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err and not out
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ('[[vehicles]]\nkind = "sprung-mass"\n', "must be a vehicle with axles or the quarter car"),
        ('[[vehicles]]\nkind = "half-car"\nentry = 1.0\n', "applies to a bridge crossing only"),
        ('[[vehicles]]\nkind = "half-car"\n[[vehicles]]\nkind = "truck-2"\n', "one [[vehicles]] table"),
        ('[[vehicles]]\nkind = "axles"\nmass = 1000.0\n', "axles"),
    ],
)
def test_bad_vehicle_files_are_refused(capsys: pytest.CaptureFixture[str], tmp_path: Path, text: str, words: str) -> None:
    path = tmp_path / "vehicle.toml"
    path.write_text(text)
    code, out, err = run(capsys, "simulate", "--vehicle", str(path))
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err and not out
