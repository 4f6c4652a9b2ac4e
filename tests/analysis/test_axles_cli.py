"""``wheelhop bridge --vehicle NAME|FILE.toml`` with vehicles with axles, and the per-axle JSON."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from wheelhop.analysis.cli import main
from wheelhop.analysis.studies.bridge_case import BridgeCase
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.vehicle_library import built_in

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "vehicles" / "truck-2.toml"


def run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_the_example_file_is_the_built_in_truck() -> None:
    text = "[structure]\nN = 2\n" + EXAMPLE.read_text()
    case = BridgeCase.from_toml(text)
    assert case.passages[0].vehicle == built_in("truck-2") and case.passages[0].V == pytest.approx(25.0)
    assert case.structure.kinds == ("axles",) and case.structure.shapes == ((2,),)
    with pytest.raises(ParameterError, match="vehicles\\[0\\]: axles\\[1\\] k_tyre = -1.0: must be > 0"):
        BridgeCase.from_toml(text.replace("k_tyre = 3500e3", "k_tyre = -1.0"))
    with pytest.raises(ParameterError, match="axles\\[1\\].k_tyre = 1.0: static tyre deflection must be < r0"):
        BridgeCase.from_toml(text.replace("k_tyre = 3500e3", "k_tyre = 1.0"))
    with pytest.raises(ParameterError, match="spring: is not a field"):
        BridgeCase.from_toml(text.replace("k_tyre = 1750e3", "k_tyre = 1750e3\nspring = 1.0"))
    with pytest.raises(ParameterError, match="strictly decreasing"):
        BridgeCase.from_toml(text.replace("position = -2.0", "position = 4.0"))
    assert BridgeCase.from_toml('[[vehicles]]\nkind = "half-car"\nspeed = 50\n').passages[0].vehicle == built_in("half-car")


@pytest.mark.parametrize("vehicle", ["truck-3", str(EXAMPLE)])
def test_bridge_json_gives_each_axle(capsys: pytest.CaptureFixture[str], vehicle: str) -> None:
    code, out, err = run(capsys, "bridge", "--vehicle", vehicle, "--modes", "3", "--speed", "80", "--road", "bump", "--json")
    assert code == 0, err
    data = json.loads(out)
    v = data["vehicles"][0]
    n = 3 if vehicle == "truck-3" else 2
    assert v["kind"] == "axles" and len(v["axles"]) == n and v["pitch_acc_rms"] > 0.0
    assert [a["name"] for a in v["axles"]] == [f"axle {i + 1}" for i in range(n)]
    assert set(v["axles"][0]) == {"name", "Q_rms", "Q_min", "t_lc", "lift_offs", "first_lift_off"}
    assert sum(a["lift_offs"] for a in v["axles"]) == v["lift_offs"]
    assert data["case"]["vehicles"][0]["axles"][0]["position"] == 3.5


def test_an_unknown_vehicle_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "bridge", "--vehicle", "truck-9", "--modes", "3")
    assert code == 2 and "half-car, truck-2, truck-3, tractor-semitrailer" in err and "Traceback" not in err


def test_an_articulated_vehicle_from_a_table() -> None:
    v = built_in("tractor-semitrailer")
    axle = lambda a: "".join(f"{k} = {getattr(a, k)!r}\n" for k in ("position", "mass", "k_suspension", "c_suspension", "k_tyre", "c_tyre"))  # noqa: E731
    text = '[[vehicles]]\nkind = "articulated"\n' + "".join(
        f"{k} = {getattr(v, k)!r}\n"
        for k in ("tractor_mass", "tractor_pitch_inertia", "trailer_mass", "trailer_pitch_inertia", "hinge_tractor", "hinge_trailer")
    )
    text += "".join(f"[[vehicles.tractor_axles]]\n{axle(a)}" for a in v.tractor_axles) + "".join(
        f"[[vehicles.trailer_axles]]\n{axle(a)}" for a in v.trailer_axles
    )
    case = BridgeCase.from_toml(text)
    assert case.passages[0].vehicle == v and case.structure.kinds == ("articulated",) and case.structure.shapes == ((3, 2),)
    with pytest.raises(ParameterError, match="trailer_axles: must be one"):
        BridgeCase.from_toml(text.split("[[vehicles.trailer_axles]]")[0])


@pytest.mark.parametrize("command", ["simulate", "modes", "bode", "random-road", "sweep", "liftoff-map", "bridge"])
def test_one_vehicle_option_on_every_command(capsys: pytest.CaptureFixture[str], command: str) -> None:
    """The one --vehicle option (options.add_vehicle): every command names the built-in vehicles
    and refuses an unknown one alike; the bridge also takes the other kinds."""
    from wheelhop.analysis.cli.options import vehicle_names
    from wheelhop.model.physics.vehicle_library import AXLE_LIBRARY

    code, _, err = run(capsys, command, "--vehicle", "truck-9")
    names = vehicle_names(kinds=command == "bridge")
    assert code == 2 and f"invalid choice: 'truck-9' (choose from {', '.join(names)}, or give a FILE.toml)" in err
    assert set(AXLE_LIBRARY.names()) | {"quarter-car"} <= set(names)


def test_export_with_a_vehicle_writes_its_matrices(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """``export --vehicle half-car``: the file the library writes for that vehicle (whose matrices
    tests/model/test_axle_export.py checks against the hand-typed ones), and its figure; a format
    the vehicle's export has not (C code) refused in one line, exit 2, nothing written."""
    from wheelhop.model.axle_export import numeric_matrices

    code, out, _ = run(capsys, "export", "--vehicle", "half-car", "--format", "json", "--out", str(tmp_path / "e"), "--json",
                       "--plot", str(tmp_path / "m.png"))  # fmt: skip
    assert code == 0 and (tmp_path / "m.png").stat().st_size > 0
    (path,) = json.loads(out)["files"]
    data = json.loads(Path(path).read_text())
    expected = numeric_matrices(built_in("half-car"), 9.81)
    for key in ("M", "C", "K", "F"):
        assert data[key] == expected[key].tolist()
    assert data["states"] == ["z", "theta", "u_0", "u_1"]
    code, _, err = run(capsys, "export", "--vehicle", "half-car", "--format", "c", "--out", str(tmp_path / "c"))
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--format" in err and not (tmp_path / "c").exists()
