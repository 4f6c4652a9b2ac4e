"""The command line: JSON output, plots, and one-line errors for bad input (run in-process)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from figure_check import assert_drawn_png

from wheelhop.analysis.cli import main


def run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def one_line_error(capsys: pytest.CaptureFixture[str], args: list[str], message: str, code: int = 2) -> None:
    got, out, err = run(capsys, *args)
    lines = err.strip().splitlines()
    assert got == code, (args, err)
    assert len(lines) == 1, err
    assert message in lines[0], lines[0]
    assert "Traceback" not in err


def test_console_script_starts_and_answers_help() -> None:
    """The installed entry point (a real process): --help, --version and a bare call."""
    exe = Path(sys.executable).with_name("wheelhop")
    help_run = subprocess.run([str(exe), "--help"], capture_output=True, text=True)
    assert help_run.returncode == 0 and "table1" in help_run.stdout and "``" not in help_run.stdout
    version = subprocess.run([str(exe), "--version"], capture_output=True, text=True)
    assert version.returncode == 0 and version.stdout.startswith("wheelhop ")
    bare = subprocess.run([str(exe)], capture_output=True, text=True)
    assert bare.returncode == 2 and bare.stderr.startswith("usage: wheelhop")
    quick = subprocess.run([sys.executable, "-c", "import wheelhop.analysis.cli, sys; print('casadi' in sys.modules)"],
                           capture_output=True, text=True)  # fmt: skip
    assert quick.stdout.strip() == "False"  # --help imports no CasADi


def test_statics_json(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, out, _ = run(capsys, "statics", "--json", "--plot", str(tmp_path / "s.png"))
    assert code == 0
    data = json.loads(out)
    for key in ("u1", "u2", "T", "dz0", "dC0", "wC0"):
        assert key in data
    assert len(data["T"]) == 5
    assert data["dz0"] == pytest.approx(0.024525)
    assert_drawn_png(tmp_path / "s.png")


def test_set_applies_to_every_section(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "statics", "--json", "--set", "N=2", "--set", "k2=900000")
    assert code == 0
    data = json.loads(out)
    assert len(data["T"]) == 2 and data["dz0"] == pytest.approx(2000 * 9.81 / 900000)


def test_params_file_new_and_old_layout(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    new = tmp_path / "car.toml"
    new.write_text("[vehicle]\nm1 = 1000\n[structure]\nN = 3\n")
    code, out, _ = run(capsys, "statics", "--json", "--params", str(new))
    data = json.loads(out)
    assert code == 0 and data["u1"] - data["u2"] == pytest.approx(1000 * 9.81 / 246000) and len(data["T"]) == 3
    old = tmp_path / "old.toml"  # the layout before the redesign: N and law in [run]
    old.write_text('[vehicle]\nm1 = 1000\n[run]\nN = 2\nlaw = "cosine"\ntmax = 5.0\n')
    code, out, _ = run(capsys, "statics", "--json", "--params", str(old))
    assert code == 0 and len(json.loads(out)["T"]) == 2


def test_export_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "export", "--format", "txt", "--out", str(tmp_path), "--set", "N=1")
    assert code == 0 and Path(out.strip()).read_text().startswith("wheelhop symbolic model: N = 1")


def test_simulate_json_save_and_plot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["simulate", "--json", "--speed", "20", "--save", str(tmp_path / "r.npz"), "--plot", str(tmp_path / "r.png")]
    code, out, _ = run(capsys, *args)
    assert code == 0
    data = json.loads(out)
    for key in ("acc_rms", "Q_rms", "t_lc", "acc_peak", "Q_peak", "lift_offs", "events", "parameters", "structure", "scenario"):
        assert key in data
    assert data["scenario"]["V"] == pytest.approx(20 / 3.6) and data["method"] == "cvodes" and data["stats"]["scheme"].startswith("CVODES, Adams")
    assert {e["kind"] for e in data["events"]} == {"lift-off", "touch-down"}
    assert data["lift_offs"] == sum(e["kind"] == "lift-off" for e in data["events"])
    saved = np.load(tmp_path / "r.npz")  # the run itself: its output grid and its events
    assert saved["t"][-1] == pytest.approx(data["scenario"]["tmax"]) and saved["body_acc"].shape == saved["t"].shape
    assert list(saved["event_name"][saved["event_kind"] == "switch"]) == [
        e["kind"] for e in data["events"] if e["kind"] in ("lift-off", "touch-down")
    ]
    assert_drawn_png(tmp_path / "r.png")


def test_simulate_compiled_names_the_scheme_it_chose(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "simulate", "--json", "--compiled", "--modes", "2", "--tmax", "0.5")
    data = json.loads(out)
    assert code == 0 and data["method"] == "compiled-rk4" and data["stats"]["scheme"].startswith("compiled RK4 (|lambda|max = ")
    assert data["solver"]["name"] == "compiled-rk4" and f"RK4 needs {data['solver']['substeps']} steps" in data["stats"]["scheme"]


#: Each road with its description and its height h(x) [m] in closed form (the paper's bump: LE = 0.8,
#: hE = 0.15, reached at t0 = 0.5 s, i.e. x0 = V t0; the road input is rC = -h at x = V t).
X0 = 15 / 3.6 * 0.5
ROADS = {
    "sine": ([], {"road": "sine", "amplitude": 0.01, "wavelength": 5.0, "start": 0.0}, lambda x: 0.01 * np.sin(2 * np.pi * x / 5.0)),
    "pothole": ([], {"road": "pothole", "depth": 0.15, "length": 0.8, "edge": 0.05},
                lambda x: np.where((x > X0 + 0.05) & (x < X0 + 0.75), -0.15, np.where((x < X0) | (x > X0 + 0.8), 0.0, np.nan))),
    "step": (["--height", "0.03"], {"road": "ramped-step", "height": 0.03, "ramp": 0.8},
             lambda x: np.where(x < X0, 0.0, np.where(x > X0 + 0.8, 0.03, np.nan))),
    "cosine-bump": ([], {"road": "cosine-bump", "length": 0.8, "height": 0.15},
                    lambda x: np.where((x > X0) & (x < X0 + 0.8), 0.075 * (1 - np.cos(2 * np.pi * (x - X0) / 0.8)), 0.0)),
}  # fmt: skip


@pytest.mark.parametrize("road", list(ROADS))
def test_simulate_roads(road: str, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """Each road drives the run: the run's road input rC is -h(V t) of that road's closed form at
    every output point (NaN marks the ramps and edges, whose exact shape is the profile's own)."""
    options, described, height = ROADS[road]
    code, out, _ = run(capsys, "simulate", "--json", "--tmax", "2", "--modes", "2", "--road", road, *options, "--save", str(tmp_path / "r.npz"))
    assert code == 0 and json.loads(out)["road"] == {**described, **({"start": pytest.approx(X0)} if "start" not in described else {})}
    saved = np.load(tmp_path / "r.npz")
    t, rC = saved["t"], saved["rC"]
    expected = -height(15 / 3.6 * t)
    known = ~np.isnan(expected)
    assert known.sum() > 0.8 * t.size and np.ptp(expected[known]) > 0.01  # the check covers the road's feature
    # 1 nm: rounding of the profile's piecewise formula (1e-12 m seen), far below the 1-15 cm features
    np.testing.assert_allclose(rC[known], expected[known], rtol=0, atol=1e-9)


def test_simulate_csv_road(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A measured profile drives the run: the road input is -h(V t) of the sampled sine, within
    the error of interpolating it linearly between samples 0.1 m apart (0.1^2 / 8 * 0.01 m)."""
    x = np.arange(0.0, 12.0, 0.1)
    (tmp_path / "p.csv").write_text("distance_m,height_m\n" + "\n".join(f"{a},{0.01 * np.sin(a)}" for a in x) + "\n")
    args = ["simulate", "--json", "--tmax", "2", "--road", "csv", "--profile", str(tmp_path / "p.csv"), "--save", str(tmp_path / "r.npz")]
    code, out, _ = run(capsys, *args)
    assert code == 0 and json.loads(out)["road"]["points"] == x.size
    saved = np.load(tmp_path / "r.npz")
    np.testing.assert_allclose(saved["rC"], -0.01 * np.sin(15 / 3.6 * saved["t"]), rtol=0, atol=0.1**2 / 8 * 0.01 * (1 + 1e-6))


def test_table1_json(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "table1", "--json")
    rows = json.loads(out)["rows"]
    assert code == 0 and [r["speed_kmh"] for r in rows] == [5, 10, 15, 20, 25, 30]  # Table 1's speeds
    for key in ("speed_kmh", "acc_rms_yes", "acc_rms_no", "Q_rms_yes", "Q_rms_no", "t_lc", "paper"):
        assert key in rows[0]


def test_convergence_json(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "convergence", "--json", "--max-modes", "3")
    data = json.loads(out)
    assert code == 0 and [r["N"] for r in data["rows"]] == [1, 2, 3] and data["paper_N"] == 5


def test_convergence_with_the_static_correction(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "convergence", "--json", "--max-modes", "2", "--static-correction")
    rows = json.loads(out)["rows"]
    assert code == 0 and all({"acc_rms_sc", "Q_rms_sc", "t_lc_sc"} <= set(r) for r in rows)
    # each change is against the uncorrected reference (N = 2 without the correction)
    assert rows[1]["change_vs_reference"]["acc_rms_sc"] == pytest.approx(rows[1]["acc_rms_sc"] / rows[1]["acc_rms"] - 1.0)
    code, out, _ = run(capsys, "convergence", "--max-modes", "2", "--static-correction")
    assert code == 0 and "static correction" in out.splitlines()[1]


def test_modes_json(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "modes", "--json")
    found = json.loads(out)["modes"]
    assert code == 0
    for m in found:
        assert {"label", "f_hz", "zeta"} <= set(m)
        if m["real"]:
            assert m["zeta"] >= 1.0 and m["time_constant_s"] > 0 and m["f_hz"] is None
    assert [m["label"] for m in found].count("wheel hop") == 2


def test_bode_peaks_have_units_and_none_at_the_end_of_the_range(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "bode", "--points", "200", "--fmax", "30")
    assert code == 0
    assert "(m/s^2)/m at 1.8" in out and "tyre_deflection peak" in out and "m/m at 1.8" in out  # the body's resonance
    # Q_dyn of the rigid road rises to the end of the range: the peak is the interior one, the end is named as such
    rigid = next(line for line in out.splitlines() if line.strip().startswith("rigid road"))
    peak = rigid.split("Q_dyn peak ")[1]
    assert float(peak.split(" N/m at ")[1].split(" Hz")[0]) < 5.0 and "rises beyond it, to" in peak and "N/m at 30 Hz)" in peak


def test_bode_json_and_plot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "bode", "--json", "--points", "50", "--load-width", "--plot", str(tmp_path / "b.png"))
    data = json.loads(out)
    assert code == 0 and len(data["f_hz"]) == 50 and len(data["systems"]) == 3
    first = next(iter(data["systems"].values()))
    assert set(first) == {"body_acc", "Q_dyn", "travel", "tyre_deflection"}
    assert len(first["body_acc"]["magnitude"]) == 50
    # the body bounce is an interior peak; Q_dyn rises to the end of 0.1-100 Hz: no peak reported
    assert 1.5 < first["body_acc"]["peaks"][0]["f_hz"] < 3.5
    assert all(p["f_hz"] < 100.0 for p in first["Q_dyn"]["peaks"])
    assert_drawn_png(tmp_path / "b.png")


def test_random_road_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["random-road", "--class", "B", "--speed", "40", "--runs", "1", "--duration", "4", "--modes", "0", "--json"]
    code, out, _ = run(capsys, *args, "--plot", str(tmp_path / "r.png"))
    data = json.loads(out)
    assert code == 0 and data["class"] == "B" and data["rms_lyapunov"]["body_acc"] > 0
    assert 0.0 <= data["p_loss_of_contact"] < 1.0 and 0.0 <= data["monte_carlo"]["flight_fraction"] < 1.0


def test_iri_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import numpy as np

    x = np.arange(0.0, 200.0, 0.25)
    (tmp_path / "road.csv").write_text("distance_m,height_m\n" + "\n".join(f"{a},{0.003 * np.sin(a / 2)}" for a in x) + "\n")
    code, out, _ = run(capsys, "iri", str(tmp_path / "road.csv"), "--segment", "50", "--json", "--plot", str(tmp_path / "i.png"))
    data = json.loads(out)
    assert code == 0 and data["iri"] > 0 and len(data["segments"]) == 4
    assert_drawn_png(tmp_path / "i.png")


def test_iri_malformed_profile(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "bad.csv").write_text("distance_m,height_m\n0,0\n0.25,x\n")
    one_line_error(capsys, ["iri", str(tmp_path / "bad.csv")], "line 3: expected two numbers")


def test_preview_json(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    args = ["preview", "--json", "--modes", "0", "--controller", "passive", "--controller", "skyhook", "--controller", "ocp"]
    code, out, _ = run(capsys, *args, "--plot", str(tmp_path / "p.png"))
    data = json.loads(out)
    rows = {r["controller"]: r for r in data["controllers"]}
    assert code == 0
    for key in ("acc_rms", "acc_peak", "Q_min", "t_lc", "travel_max", "u_max", "energy"):
        assert key in rows["passive"] and key in rows["skyhook"]
    # The derived limits (m1 g, the bump's height) on the rigid road: the OCP keeps contact, and
    # its replay on the hybrid simulator agrees.
    assert rows["ocp"]["status"] == "solved" and not rows["ocp"]["hybrid"] and rows["ocp"]["t_lc"] == 0.0
    assert rows["ocp"]["replay_check"]["passed"]
    assert data["limits"]["u_max_from"] == "m1 g" and data["limits"]["travel_max"] == 0.15
    assert rows["ocp"]["acc_rms"] < 0.5 * rows["passive"]["acc_rms"]
    assert_drawn_png(tmp_path / "p.png")


def test_warnings_are_one_line_each_and_in_the_json(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    x = np.arange(0.0, 100.0, 0.25)
    rows = "".join(f"{a},{0.004 * np.sin(a / 2.0)},7\n" for a in x)
    (tmp_path / "p.csv").write_text(f"distance_m,height_m,lane\n{rows}")
    code, out, err = run(capsys, "iri", str(tmp_path / "p.csv"), "--json")
    assert code == 0
    assert err.strip().splitlines() == [f"wheelhop iri: warning: profile {tmp_path / 'p.csv'}: columns after distance_m,height_m are ignored: lane"]
    assert json.loads(out)["warnings"] == [err.strip().split("warning: ", 1)[1]]


# -- every flag reaches its field by one path ------------------------------------------------------

from wheelhop.analysis.cli.cases import BRIDGE, case_from  # noqa: E402
from wheelhop.analysis.cli.flags import field_flags  # noqa: E402
from wheelhop.analysis.cli.main import command_parser  # noqa: E402
from wheelhop.analysis.cli.table import COMMANDS  # noqa: E402

#: What a command needs besides its options to be parsed at all (its required arguments).
REQUIRED = {"iri": ["p.csv"], "sweep": ["--vary", "hE=0.05,0.1", "--out", "s.csv"], "export": ["--format", "txt", "--out", "d"]}
#: Every (command, field flag), read from the commands' parsers.
FIELD_FLAGS = [(name, spec) for name in COMMANDS for spec in field_flags(command_parser(name))]
FLAG_IDS = [f"{name} {spec.flag}" for name, spec in FIELD_FLAGS]


def test_the_walk_finds_the_field_flags() -> None:
    """The parametrisation below is read from the parsers: it holds the flags of the issue."""
    found = {(name, spec.flag, spec.field) for name, spec in FIELD_FLAGS}
    assert {("preview", "--u-max", "u_max"), ("bridge", "--modes", "N"), ("simulate", "--speed", "V"), ("bridge", "--contact", "contact"),
            ("drive-by", "--contact", "contact"), ("sweep", "--law", "pressure_law")} <= found  # fmt: skip
    assert len({name for name, _ in FIELD_FLAGS}) == 10  # all but table1, iri, statics and export have some


def _text(spec, value) -> str:
    return repr(value) if isinstance(value, float) else str(value)


def _flag_value(spec) -> str:
    """A valid value of the flag, as typed."""
    if spec.action.choices:
        return list(spec.action.choices)[-1]
    return "3" if spec.action.type is int else "0.5"


@pytest.mark.parametrize("name,spec", FIELD_FLAGS, ids=FLAG_IDS)
def test_a_field_given_by_set_and_by_its_flag_is_refused(name: str, spec, capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:  # fmt: skip
    monkeypatch.chdir(tmp_path)
    value = _flag_value(spec)
    code, out, err = run(capsys, name, *REQUIRED.get(name, []), spec.flag, value, "--set", f"{spec.field}={value}")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and out == "", err
    assert lines[0] == f"wheelhop {name}: error: --set {spec.field}: is also given by {spec.flag}: give it once"


def _other_value(spec, default):
    """A valid value of the field other than its default."""
    if spec.action.choices:
        return next(c for c in spec.action.choices if c != default)
    if default is None:
        return 1234.5
    return default + 1 if isinstance(default, int) else default * 1.5


def _file(kind, field: str, value) -> str:
    """A case file setting one field."""
    text = f'"{value}"' if isinstance(value, str) else repr(value)
    if kind is BRIDGE:
        return f"[[vehicles]]\nspeed = {text}\n" if field == "speed" else f"[structure]\n{field} = {text}\n"
    from wheelhop.analysis.studies.config import Config

    return Config().with_values(**{field: value}).to_toml()


@pytest.mark.parametrize("source", ["file", "--set"])
@pytest.mark.parametrize("name,spec", FIELD_FLAGS, ids=FLAG_IDS)
def test_a_flag_not_given_leaves_the_files_or_sets_value(name: str, spec, source: str, tmp_path: Path) -> None:
    """A field flag has no default of its own: without it, the file's value or --set's stays; with
    it, the flag's value wins over the file's (defaults, file, --set, flags, in that order)."""
    assert spec.action.default is None
    parser = command_parser(name)
    kind = parser.get_default("case_kind")
    required = [str(tmp_path / a) if a.endswith(".csv") else a for a in REQUIRED.get(name, [])]
    default = kind.get(case_from(parser.parse_args(required)).case, spec.field)
    value = _other_value(spec, default)
    if source == "file":
        (tmp_path / "case.toml").write_text(_file(kind, spec.field, value))
        given = ["--params", str(tmp_path / "case.toml")]
    else:
        given = ["--set", f"{spec.field}={_text(spec, value)}"]
    got = kind.get(case_from(parser.parse_args([*required, *given])).case, spec.field)
    assert got == (value if isinstance(value, str) else pytest.approx(value, rel=1e-12))
    if source == "file":  # the flag over the file
        # --no-limits: at 0.5 km/h drive-by's rough road would be 10 km long (the budget is not tested here)
        flagged = case_from(parser.parse_args([*required, *given, spec.flag, _flag_value(spec), "--no-limits"])).case
        assert kind.get(flagged, spec.field) != got


@pytest.mark.parametrize("name", list(COMMANDS))
def test_no_other_option_sets_a_field(name: str) -> None:
    """Every option that is not a field flag names no field of the command's case: a flag that set
    one would bypass the one path (and its default would replace the file's value)."""
    parser = command_parser(name)
    kind = parser.get_default("case_kind")
    fields = kind.names()
    own = {spec.dest for spec in field_flags(parser)}
    others = {a.dest for a in parser._actions if a.option_strings and a.dest not in own}
    assert others and not (others & fields), others & fields
    assert all(spec.field in fields for spec in field_flags(parser))


@pytest.mark.parametrize("name,text", [("simulate", "[structure]\nN = 3\n"), ("bridge", "[structure]\nN = 3\n")])
def test_set_wins_over_the_file_and_the_field_default_stays_otherwise(name: str, text: str, tmp_path: Path) -> None:
    parser = command_parser(name)
    (tmp_path / "case.toml").write_text(text)
    resolved = case_from(parser.parse_args(["--params", str(tmp_path / "case.toml"), "--set", "N=4"]))
    assert resolved.case.structure.N == 4 and resolved.given == {"N": "--set N"} and resolved.source("N") == "--set N"
    assert case_from(parser.parse_args(["--params", str(tmp_path / "case.toml")])).case.structure.N == 3
    default = case_from(parser.parse_args([])).case
    assert default.structure.N == type(default.structure)().N  # the field's own default


def test_bridge_road_options_change_the_files_road_and_keep_the_rest(tmp_path: Path) -> None:
    from wheelhop.analysis.cli.options import road_from
    from wheelhop.analysis.studies.roads import RoadSpec

    (tmp_path / "case.toml").write_text('[road]\nname = "bump"\nheight = 0.05\n')
    parser = command_parser("bridge")
    args = parser.parse_args(["--params", str(tmp_path / "case.toml"), "--length", "2"])
    case = case_from(args).case
    assert road_from(args, case.road) == RoadSpec("bump", height=0.05, length=2.0)
    args = parser.parse_args(["--params", str(tmp_path / "case.toml"), "--road", "sine", "--amplitude", "0.02"])
    assert road_from(args, case_from(args).case.road) == RoadSpec("sine", amplitude=0.02)  # another road: the bump's height is not its
