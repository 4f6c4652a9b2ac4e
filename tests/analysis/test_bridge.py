"""The bridge and drive-by commands and studies: reports, the shipped cases, the speed sweep (parallel,
resumable) and drive-by frequencies against the span's true f_b1."""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from wheelhop.analysis.cli.main import main
from wheelhop.analysis.studies.bridge import marked_frequencies, spectrum, speed_sweep
from wheelhop.analysis.studies.bridge_case import BridgeCase
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import quantity
from wheelhop.model.physics.crossing import CrossingStructure
from wheelhop.model.physics.span import Span
from wheelhop.model.physics.vehicles import VEHICLES, MovingForce, Passage

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "bridge"


def run_json(capsys: pytest.CaptureFixture[str], *args: str) -> dict:
    assert main([*args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_bridge_reports_a_crossing(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    plot = tmp_path / "b.png"
    found = run_json(capsys, "bridge", "--modes", "8", "--plot", str(plot))
    assert plot.stat().st_size > 10_000
    # The static line's peak, the quarter car's weight at mid-span: 8 modes of P L^3 / 48 EI (the
    # patch's spread is 1e-5 of it).
    span = Span()
    modes = sum(2 * 19620.0 / (span.mu * span.L * w**2) for k, w in enumerate(span.frequencies(8), 1) if k % 2)
    assert found["static_midspan_deflection"] == pytest.approx(modes, rel=1e-4)
    assert 1.0 < found["amplification"] < 1.3
    assert found["max_deck_acceleration"] >= found["max_midspan_acceleration"] > 0
    assert 0.0 <= found["max_deck_acceleration_x"] <= 25.0
    car = found["vehicles"][0]
    assert car["kind"] == "quarter-car" and car["lift_offs"] == 0 and 0 < car["min_contact_force"] < car["weight"]
    assert any(e["kind"] == "vehicle 0 leaves the span" for e in found["events"])
    assert main(["bridge", "--modes", "8"]) == 0
    text = capsys.readouterr().out
    assert "dynamic amplification factor" in text and "body acceleration on the span" in text


def test_shipped_cases_load_and_run(capsys: pytest.CaptureFixture[str]) -> None:
    classic = BridgeCase.load(EXAMPLES / "classic-25m.toml")
    assert classic.span.EI == pytest.approx(2.87e9 * 2.9) and classic.span.frequency_hz(1) == pytest.approx(4.778, abs=1e-3)
    assert classic.passages[0].kind == "sprung-mass" and classic.passages[0].vehicle.m == 5750.0
    found = run_json(capsys, "bridge", "--params", str(EXAMPLES / "classic-25m.toml"), "--modes", "6")
    assert found["case"]["vehicles"][0]["k"] == 1595000.0
    convoy = run_json(capsys, "bridge", "--vehicles", str(EXAMPLES / "convoy.toml"), "--modes", "6")
    assert [v["kind"] for v in convoy["vehicles"]] == ["quarter-car", "quarter-car", "sprung-mass"]
    quarter = BridgeCase.load(EXAMPLES / "classic-25m-quarter-car.toml")
    assert quarter.structure.N == 20 and quarter.span.zeta == 0.02


@dataclass(frozen=True)
class Axle(MovingForce):
    """A moving force of its own kind, with its own default (defined and registered here)."""

    P: float = quantity(80e3, "N", "axle load")


def test_a_registered_vehicle_kind_reads_from_a_bridge_file(registered) -> None:  # type: ignore[no-untyped-def]
    """``kind = "axle"`` builds the registered class from the table's fields, checked by their
    metadata; its crossing is the moving force's of the same load."""
    registered(VEHICLES, "axle", Axle)
    text = '[structure]\nN = 2\n[[vehicles]]\nkind = "axle"\nP = 1e5\nspeed = 90\n'
    case = BridgeCase.from_toml(text)
    assert case.passages[0].vehicle == Axle(P=1e5) and case.structure.kinds == ("axle",)
    assert case.describe()["vehicles"][0]["kind"] == "axle"
    force = dataclasses.replace(case, passages=(dataclasses.replace(case.passages[0], vehicle=MovingForce(1e5)),))
    assert case.run().amplification == pytest.approx(force.run().amplification, rel=1e-12)
    with pytest.raises(ParameterError, match="P = -1.0: must be > 0"):
        BridgeCase.from_toml(text.replace("1e5", "-1.0"))
    with pytest.raises(ParameterError, match="kind = 'axel': must be one of quarter-car, sprung-mass, force, mass, .*axle"):
        BridgeCase.from_toml(text.replace('"axle"', '"axel"'))


def test_set_reaches_span_vehicle_and_run() -> None:
    case = BridgeCase().with_assignments(["zeta=0.03", "m1=1000", "N=7", "after=0.2", "speed=72"])
    assert case.span.zeta == 0.03 and case.passages[0].vehicle.m1 == 1000.0 and case.structure.N == 7
    assert case.after == 0.2 and case.passages[0].V == pytest.approx(20.0)


def test_speed_sweep_is_parallel_and_resumes(tmp_path: Path) -> None:
    """Two workers; the CSV holds one row per speed; a second call runs nothing new. The factor
    over alpha follows Frýba's moving force (N = 3, the free vibration included)."""
    from reference_moving_loads import fryba_amplification

    span = Span()
    case = BridgeCase(span=span, passages=(Passage(MovingForce(1e5)),), structure=CrossingStructure(N=3, kinds=("force",)),
                      after=2 * math.pi / span.frequencies(1)[0], dt=2e-4)  # fmt: skip
    speeds = [0.3 * span.critical_speed() * 3.6, 0.5 * span.critical_speed() * 3.6]
    out = tmp_path / "speeds.csv"
    rows = speed_sweep(case, speeds, workers=2, out=out, show_progress=False)
    assert [r["status"] for r in rows] == ["ok", "ok"]
    for r, alpha in zip(rows, (0.3, 0.5)):
        assert r["alpha"] == pytest.approx(alpha)
        assert r["max_deflection"] / span.static_midspan(1e5) == pytest.approx(fryba_amplification(alpha, terms=3), rel=1e-4)
    lines = out.read_text().splitlines()
    assert len(lines) == 3
    again = speed_sweep(case, speeds, workers=2, out=out, show_progress=False)
    assert out.read_text().splitlines() == lines
    assert [float(r["amplification"]) for r in again] == pytest.approx([r["amplification"] for r in rows])


def test_bridge_speeds_command(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    plot = tmp_path / "s.png"
    found = run_json(capsys, "bridge", "--speeds", "40:120:40", "--modes", "4", "--workers", "1", "--plot", str(plot), "--vehicle", "force")
    assert [float(r["speed"]) for r in found["rows"]] == [40.0, 80.0, 120.0]
    assert plot.stat().st_size > 10_000


def test_spectrum_reads_a_sine_amplitude_and_frequency() -> None:
    dt = 1e-3
    t = np.arange(0.0, 2.0, dt)
    f, X = spectrum(0.3 * np.sin(2 * np.pi * 4.7 * t) + 1.0, dt)
    i = int(np.argmax(X))
    assert f[i] == pytest.approx(4.7, abs=0.02) and X[i] == pytest.approx(0.3, rel=0.02)


def test_drive_by_identifies_the_first_bridge_frequency(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """On a smooth deck at 36 km/h the crossing vehicle's axle reads f_b1 within 1 %, parked within
    0.5 %; the marked frequencies follow Yang, Lin & Yau's list. (3 modes: the readings are those
    of 6 modes, 0.28 % and 0.04 %.)"""
    plot = tmp_path / "d.png"
    found = run_json(capsys, "drive-by", "--modes", "3", "--speed", "36", "--plot", str(plot))
    fb1 = found["true_f_b1"]
    assert fb1 == pytest.approx((math.pi / 25.0) ** 2 * math.sqrt(2.87e9 * 2.9 / 2303.0) / (2 * math.pi))
    smooth = found["spectra"]["smooth"]
    assert abs(smooth["axle_acc"]["error_hz"]) < 0.01 * fb1
    assert abs(found["spectra"]["parked at mid-span, a truck crossing"]["axle_acc"]["error_hz"]) < 0.005 * fb1
    assert "ISO 8608 class A" in found["spectra"]
    marks = marked_frequencies(BridgeCase(), 10.0)
    assert marks["shifted"][:2] == pytest.approx([fb1 - 10.0 / 50.0, fb1 + 10.0 / 50.0])
    assert marks["driving"][0] == pytest.approx(10.0 / 25.0)
    assert plot.stat().st_size > 10_000


def test_drive_by_runs_backward_on_the_rough_road() -> None:
    """A backward crossing ends past x = 0: the rough road is laid under its whole path."""
    import dataclasses

    from wheelhop.analysis.studies.bridge import drive_by

    case = BridgeCase().with_speed(50 / 3.6)
    case = dataclasses.replace(case, passages=(dataclasses.replace(case.passages[0], path="backward"),),
                               structure=CrossingStructure(N=3))  # fmt: skip
    found = drive_by(case)
    assert set(found["spectra"]) == {"smooth", "ISO 8608 class A", "parked at mid-span, a truck crossing"}
    assert found["spectra"]["smooth"]["window_s"] == pytest.approx(25.0 / (50 / 3.6), abs=2e-3)


def test_parked_reading_does_not_depend_on_the_truck_speed() -> None:
    """The parked vehicle's record is the free vibration after the truck has left, the same length
    at every truck speed: the same reading at 36 and 100 km/h, within one bin of the zero-padded
    spectrum of the coupled frequency (the linearised span + parked car's, nearest f_b1)."""
    from wheelhop.analysis.studies.bridge import PAD_FACTOR, drive_by, parked_frequency

    case = dataclasses.replace(BridgeCase(), structure=CrossingStructure(N=3))
    coupled = parked_frequency(case)
    assert abs(coupled - case.span.frequency_hz(1)) > 0.005  # the parked car shifts it: the test can tell them apart
    readings = []
    for kmh in (36.0, 100.0):
        parked = drive_by(case.with_speed(kmh / 3.6))["spectra"]["parked at mid-span, a truck crossing"]
        n = 1 << math.ceil(math.log2(PAD_FACTOR * round(parked["window_s"] / case.dt)))
        for name in ("body_acc", "axle_acc"):
            assert abs(parked[name]["coupled_error_hz"]) <= 1.0 / (n * case.dt)
        readings.append((parked["window_s"], parked["axle_acc"]["peak_hz"], parked["body_acc"]["peak_hz"]))
    assert readings[0] == readings[1]


def test_the_docs_method_list_is_the_registrys() -> None:
    """Every ``[--method a|b|...]`` synopsis of the README and the docs' pages lists every registered
    solver, in the registry's order (the user guide's ``simulate`` synopsis is one)."""
    import re

    from doc_sources import DOCS, doc_texts

    from wheelhop.model.solvers.base import SOLVERS

    lists = {path: re.findall(r"\[--method ([a-z0-9|-]+)\]", text) for path, text in doc_texts().items()}
    assert lists[DOCS / "guide" / "simulation.rst"], "the guide's simulate synopsis lost its --method list"
    assert all(names.split("|") == list(SOLVERS.names()) for found in lists.values() for names in found)


def test_bridge_speeds_in_alpha(capsys: pytest.CaptureFixture[str]) -> None:
    """``--speeds alpha=...`` runs the speeds with those speed parameters alpha = pi V / (omega_1 L)."""
    found = run_json(capsys, "bridge", "--vehicle", "force", "--modes", "2", "--speeds", "alpha=0.1:0.2:0.1", "--workers", "1")
    assert [r["alpha"] for r in found["rows"]] == pytest.approx([0.1, 0.2], rel=1e-12)
    assert main(["bridge", "--speeds", "10:alpha=0.2:1"]) == 2


def test_a_bridge_needs_span_modes(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """``--modes 0`` (the crossing model's rigid road, no span) is refused for a bridge: one line on
    stderr, exit 2, nothing written."""
    out = tmp_path / "b.png"
    assert main(["bridge", "--modes", "0", "--plot", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--modes = 0: must be an integer from 1 to 400" in err and not out.exists()
