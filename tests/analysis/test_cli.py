"""The command line: JSON output, plots, and one-line errors for bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from wheelhop.analysis.cli import main


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    """Run the CLI in a fresh interpreter, as a user would."""
    return subprocess.run([sys.executable, "-m", "wheelhop.analysis.cli", *args], capture_output=True, text=True)


def test_statics_json(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["statics", "--json", "--plot", str(tmp_path / "s.png")]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("u1", "u2", "T", "dz0", "dC0", "wC0"):
        assert key in data
    assert len(data["T"]) == 5
    assert data["dz0"] == pytest.approx(0.024525)
    assert (tmp_path / "s.png").stat().st_size > 1000


def test_set_applies_to_statics(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["statics", "--json", "--set", "N=2", "--set", "k2=900000"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["T"]) == 2 and data["dz0"] == pytest.approx(2000 * 9.81 / 900000)


def test_params_file(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    path = tmp_path / "car.toml"
    path.write_text("[vehicle]\nm1 = 1000\n")
    assert main(["statics", "--json", "--params", str(path)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["u1"] - data["u2"] == pytest.approx(1000 * 9.81 / 246000)


@pytest.mark.parametrize(
    "args,message",
    [
        (["statics", "--set", "m1=-1"], "m1 = -1.0: must be > 0"),
        (["statics", "--set", "bogus=1"], "bogus: unknown parameter; valid names are"),
        (["statics", "--set", "N=x"], "N = 'x': must be an integer"),
        (["statics", "--params", "/nonexistent/p.toml"], "cannot be read"),
        (["statics", "--plot", "out.xyz"], "extension must be one of"),
        (["export", "--format", "xls", "--out", "d"], "invalid choice: 'xls'"),
        (["nosuchcommand"], "invalid choice"),
    ],
)
def test_bad_input_gives_one_line(args: list[str], message: str) -> None:
    result = run_cli(*args)
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert message in lines[0]
    assert "Traceback" not in result.stderr


def test_export_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["export", "--format", "txt", "--out", str(tmp_path), "--set", "N=1"]) == 0
    assert Path(capsys.readouterr().out.strip()).read_text().startswith("wheelhop symbolic model: N = 1")


def test_simulate_json_save_and_plot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["simulate", "--json", "--speed", "20", "--save", str(tmp_path / "r.npz"), "--plot", str(tmp_path / "r.png")]
    assert main(args) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("acc_rms", "Q_rms", "t_lc", "acc_peak", "Q_peak", "lift_offs", "events", "parameters"):
        assert key in data
    assert data["parameters"]["V"] == pytest.approx(20 / 3.6)
    assert {e["kind"] for e in data["events"]} == {"lift-off", "touch-down"}
    assert data["lift_offs"] == sum(e["kind"] == "lift-off" for e in data["events"])
    assert (tmp_path / "r.npz").stat().st_size > 0 and (tmp_path / "r.png").stat().st_size > 0


@pytest.mark.parametrize("road", [["--road", "sine"], ["--road", "pothole"], ["--road", "step", "--height", "0.03"], ["--road", "cosine-bump"]])
def test_simulate_roads(road: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "--json", "--tmax", "2", "--modes", "2", *road]) == 0
    assert json.loads(capsys.readouterr().out)["road"]["road"] in {"sine", "pothole", "ramped-step", "cosine-bump"}


def test_simulate_csv_road(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import numpy as np

    x = np.arange(0.0, 12.0, 0.1)
    (tmp_path / "p.csv").write_text("distance_m,height_m\n" + "\n".join(f"{a},{0.01 * np.sin(a)}" for a in x) + "\n")
    assert main(["simulate", "--json", "--tmax", "2", "--road", "csv", "--profile", str(tmp_path / "p.csv")]) == 0
    assert json.loads(capsys.readouterr().out)["road"]["points"] == x.size


def test_table1_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["table1", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert len(rows) == 6
    for key in ("speed_kmh", "acc_rms_yes", "acc_rms_no", "Q_rms_yes", "Q_rms_no", "t_lc", "paper"):
        assert key in rows[0]


def test_convergence_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["convergence", "--json", "--max-modes", "3"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [r["N"] for r in data["rows"]] == [1, 2, 3] and data["paper_N"] == 5


@pytest.mark.parametrize(
    "args,message",
    [
        (["simulate", "--speed", "0"], "--speed = 0.0: must be > 0 km/h"),
        (["simulate", "--contact", "glued"], "contact = 'glued': must be one of unilateral, paper, bonded"),
        (["simulate", "--law", "flat"], "law = 'flat': must be one of"),
        (["simulate", "--road", "cobbles"], "--road = 'cobbles': must be one of"),
        (["simulate", "--road", "csv"], "--profile: is required with --road csv"),
        (["simulate", "--road", "csv", "--profile", "/nonexistent.csv"], "cannot read profile"),
        (["simulate", "--modes", "-2"], "N = -2: must be an integer >= 0"),
        (["simulate", "--save", "out.xlsx", "--tmax", "0.1"], "must end in .npz or .csv"),
        (["convergence", "--max-modes", "0"], "--max-modes = 0: must be >= 1"),
    ],
)
def test_simulate_bad_input_one_line(args: list[str], message: str) -> None:
    result = run_cli(*args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr


def test_modes_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["modes", "--json"]) == 0
    found = json.loads(capsys.readouterr().out)["modes"]
    for m in found:
        assert {"label", "f_hz", "zeta"} <= set(m)
        if m["real"]:
            assert m["zeta"] >= 1.0 and m["time_constant_s"] > 0 and m["f_hz"] is None
    assert [m["label"] for m in found].count("wheel hop") == 2


def test_bode_json_and_plot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bode", "--json", "--points", "50", "--load-width", "--plot", str(tmp_path / "b.png")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["f_hz"]) == 50 and len(data["systems"]) == 3
    first = next(iter(data["systems"].values()))
    assert set(first) == {"body_acc", "Q_dyn", "travel", "tyre_deflection"}
    assert len(first["body_acc"]["magnitude"]) == 50
    assert (tmp_path / "b.png").stat().st_size > 0


def test_random_road_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["random-road", "--class", "B", "--speed", "40", "--runs", "1", "--duration", "4", "--modes", "0", "--json"]
    assert main([*args, "--plot", str(tmp_path / "r.png")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["class"] == "B" and data["rms_lyapunov"]["body_acc"] > 0
    assert 0.0 <= data["p_loss_of_contact"] < 1.0 and 0.0 <= data["monte_carlo"]["flight_fraction"] < 1.0


def test_iri_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import numpy as np

    x = np.arange(0.0, 200.0, 0.25)
    (tmp_path / "road.csv").write_text("distance_m,height_m\n" + "\n".join(f"{a},{0.003 * np.sin(a / 2)}" for a in x) + "\n")
    assert main(["iri", str(tmp_path / "road.csv"), "--segment", "50", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["iri"] > 0 and len(data["segments"]) == 4


@pytest.mark.parametrize(
    "args,message",
    [
        (["random-road", "--class", "Z"], "class = 'Z': must be one of A, B, C, D, E, F, G, H"),
        (["random-road", "--speed", "-60"], "--speed = -60.0: must be > 0 km/h"),
        (["random-road", "--runs", "0"], "--runs = 0: must be >= 1"),
        (["bode", "--fmin", "10", "--fmax", "1"], "must satisfy 0 < fmin < fmax"),
        (["iri", "/nonexistent.csv"], "cannot read profile"),
        (["modes", "--modes", "-1"], "N = -1: must be an integer >= 0"),
    ],
)
def test_linear_commands_bad_input(args: list[str], message: str) -> None:
    result = run_cli(*args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr


def test_iri_malformed_profile(tmp_path: Path) -> None:
    (tmp_path / "bad.csv").write_text("distance_m,height_m\n0,0\n0.25,x\n")
    result = run_cli("iri", str(tmp_path / "bad.csv"))
    assert result.returncode == 2 and "line 3: expected two numbers" in result.stderr


def test_preview_json(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    args = ["preview", "--json", "--modes", "0", "--controller", "passive", "--controller", "skyhook", "--controller", "ocp"]
    assert main([*args, "--plot", str(tmp_path / "p.png")]) == 0
    data = json.loads(capsys.readouterr().out)
    rows = {r["controller"]: r for r in data["controllers"]}
    for key in ("acc_rms", "acc_peak", "Q_min", "t_lc", "travel_max", "u_max", "energy"):
        assert key in rows["passive"] and key in rows["skyhook"]
    # Default limits on the rigid road: contact cannot be kept, so the hybrid OCP is reported with
    # its replay check.
    assert rows["ocp"]["status"] == "solved" and rows["ocp"]["hybrid"]
    assert rows["ocp"]["keeping_contact"].startswith("infeasible") and "replay_check" in rows["ocp"]
    assert (tmp_path / "p.png").stat().st_size > 0
    result = run_cli("preview", "--controller", "pid")
    assert result.returncode == 2 and "--controller = 'pid': must be one of" in result.stderr
