"""``wheelhop sweep --vehicle`` and ``wheelhop liftoff-map --vehicle``: each row against the
vehicle's own run (``simulate --vehicle``), the quarter car as a vehicle against the default
sweep, and the decoupled half car's lift-off map against the quarter car's (each end of it is the
paper's quarter car, the front one meeting the bump first)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from wheelhop.analysis.cli import main

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "vehicles" / "truck-2.toml"


def json_of(capsys: pytest.CaptureFixture[str], *args: str, code: int = 0) -> dict:
    got = main([*args, "--json"])
    captured = capsys.readouterr()
    assert got == code, captured.err
    return json.loads(captured.out)


def test_a_sweep_of_a_vehicle_file_holds_its_runs(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """truck-2 from its file over two speeds, rigid road: each row's figures are the vehicle's run
    at that speed (``simulate --vehicle``, the same library call), the CSV holds every column."""
    out = tmp_path / "sweep.csv"
    got = json_of(capsys, "sweep", "--vehicle", str(EXAMPLE), "--modes", "0", "--vary", "speed=40,80", "--out", str(out), "--workers", "1")
    assert got["failed"] == 0 and len(got["rows"]) == 2
    header = next(csv.reader(out.open()))
    assert {"pitch_acc_rms", "first_lift_off_axle", "Q_rms_1", "t_lc_2", "first_lift_off_2"} <= set(header)
    for row in got["rows"]:
        run = json_of(capsys, "simulate", "--vehicle", str(EXAMPLE), "--modes", "0", "--speed", str(row["speed"]))
        for key in ("acc_rms", "Q_rms", "t_lc", "lift_offs", "first_lift_off", "pitch_acc_rms"):
            assert row[key] == run[key], key
        for i, axle in enumerate(run["axles"]):
            assert [row[f"{k}_{i + 1}"] for k in ("Q_rms", "Q_min", "t_lc", "lift_offs", "first_lift_off")] == [
                axle[k] for k in ("Q_rms", "Q_min", "t_lc", "lift_offs", "first_lift_off")]  # fmt: skip
        assert row["first_lift_off_axle"] == (run["events"][0]["axle"] if run["events"] else None)


def test_the_quarter_car_as_a_vehicle_sweeps_as_the_default(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """Over the bump height, rigid road: the same lift-offs, times in flight and body RMS as the
    default sweep, to the solvers' tolerances (see test_axle_simulate: the RMS of the vehicle are
    trapezoids, 7e-7 apart from the quarter car's quadrature for the body)."""
    args = ("--modes", "0", "--vary", "hE=0.05,0.15", "--workers", "1")
    q = json_of(capsys, "sweep", *args, "--out", str(tmp_path / "q.csv"))["rows"]
    v = json_of(capsys, "sweep", *args, "--vehicle", "quarter-car", "--out", str(tmp_path / "v.csv"))["rows"]
    for a, b in zip(sorted(q, key=lambda r: r["id"]), sorted(v, key=lambda r: r["id"])):
        assert a["lift_offs"] == b["lift_offs"] and b["t_lc"] == pytest.approx(a["t_lc"], abs=1e-6)
        assert b["acc_rms"] == pytest.approx(a["acc_rms"], rel=1e-5)
        assert (a["first_lift_off"] is None) == (b["first_lift_off"] is None)


def test_the_decoupled_half_cars_lift_off_map_is_the_quarter_cars(capsys: pytest.CaptureFixture[str]) -> None:
    """Each end of the built-in half car is the paper's quarter car, the rear one l / V later:
    its onset bump height is the quarter car's (to the bisection's tolerance), it lifts off twice
    as often within the window (each axle once for each of the quarter car's), and the front axle
    always leaves first."""
    args = ("--modes", "0", "--speeds", "10,25", "--range", "0.04:0.12:0.04", "--tol", "0.002", "--workers", "1")
    q = json_of(capsys, "liftoff-map", *args)
    v = json_of(capsys, "liftoff-map", *args, "--vehicle", "half-car")
    assert "first_lift_off_axle" not in q
    for a, b in zip(q["onset"], v["onset"]):
        assert (a["onset"] is None) == (b["onset"] is None)
        if a["onset"] is not None:
            assert b["onset"] == pytest.approx(a["onset"], abs=2 * q["tolerance"])
    for qrow, vrow, axles in zip(q["lift_offs"], v["lift_offs"], v["first_lift_off_axle"]):
        assert vrow == [2 * n for n in qrow]
        assert axles == [1 if n else None for n in qrow]
    import matplotlib

    matplotlib.use("Agg")
    from figure_checks import check_figure

    from wheelhop.analysis.studies.plots import liftoff_map_figure

    fig = liftoff_map_figure(v)
    assert len(fig.axes) == 6  # three maps and their colour bars
    check_figure(fig, "liftoff_map_vehicle")


def test_a_sweep_over_the_vehicles_own_values(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """truck-2's body mass and rear tyre stiffness varied: each row is the run of the vehicle file
    written with those values (another path to the same vehicle: its table)."""
    out = tmp_path / "sweep.csv"
    got = json_of(capsys, "sweep", "--vehicle", "truck-2", "--modes", "0", "--vary", "mass=12000,20000", "--vary", "k_tyre_2=3e6,4e6",
                  "--out", str(out), "--workers", "1")  # fmt: skip
    assert got["failed"] == 0 and len(got["rows"]) == 4
    for row in got["rows"][::3]:
        text = EXAMPLE.read_text().replace("mass = 16200.0", f"mass = {row['mass']!r}").replace("k_tyre = 3500e3", f"k_tyre = {row['k_tyre_2']!r}")
        text = text.replace("speed = 90.0", "speed = 15.0")
        path = tmp_path / "truck.toml"
        path.write_text(text)
        run = json_of(capsys, "simulate", "--vehicle", str(path), "--modes", "0")
        assert run["vehicle"]["mass"] == row["mass"] and run["vehicle"]["axles"][1]["k_tyre"] == row["k_tyre_2"]
        assert [row[k] for k in ("acc_rms", "Q_rms", "t_lc", "lift_offs")] == [run[k] for k in ("acc_rms", "Q_rms", "t_lc", "lift_offs")]
    assert len({row["acc_rms"] for row in got["rows"]}) == 4


def test_the_studies_refuse_a_bad_vehicle(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    for args, words in (
        (["sweep", "--vary", "speed=10,20", "--out", str(tmp_path / "s.csv"), "--vehicle", "truck-9"], "invalid choice"),
        (["liftoff-map", "--vehicle", "half-car", "--compiled"], "does not run a vehicle with axles"),
        (["sweep", "--vary", "k_tyre_1=1e6,2e6", "--out", str(tmp_path / "s.csv")], "give --vehicle"),
        (["sweep", "--vehicle", "half-car", "--vary", "k_tyre_3=1e6,2e6", "--out", str(tmp_path / "s.csv")], "is not a value of this vehicle"),
        (["liftoff-map", "--vehicle", "truck-2", "--param", "tractor_mass", "--range", "1000:2000:500"], "is not a value of this vehicle"),
    ):
        code = main(args)
        err = capsys.readouterr().err
        assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err and words in err
    assert not list(tmp_path.iterdir())
