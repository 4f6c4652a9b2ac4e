"""``wheelhop modes --vehicle`` and ``wheelhop bode --vehicle``: the modes against the half car's
matrices typed by hand and, on the paper's road, the quarter car's own modes and the unloaded beam
modes' closed form; the frequency responses against the quarter car's own (linearise and
python-control) with the wheelbase delay written here."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from reference_half_car import CAR, hand_matrices

from wheelhop.analysis.cli import main
from wheelhop.analysis.studies.axle_modes import axle_modes
from wheelhop.model.axle_frequency import frequency_response
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.vehicle_library import built_in, half_car


def json_of(capsys: pytest.CaptureFixture[str], *args: str) -> dict:
    code = main([*args, "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    return json.loads(captured.out)


def refused(capsys: pytest.CaptureFixture[str], *args: str) -> str:
    code = main(list(args))
    captured = capsys.readouterr()
    assert code == 2 and "Traceback" not in captured.err and len(captured.err.strip().splitlines()) == 1 and not captured.out
    return captured.err


def car_file(tmp_path: Path) -> Path:
    """The hand-typed half car as a vehicle file."""
    fields = ("position", "mass", "k_suspension", "c_suspension", "k_tyre", "c_tyre", "r0")
    text = f'[[vehicles]]\nkind = "axles"\nmass = {CAR.mass!r}\npitch_inertia = {CAR.pitch_inertia!r}\n'
    text += "".join("[[vehicles.axles]]\n" + "".join(f"{k} = {getattr(a, k)!r}\n" for k in fields) for a in CAR.axles)
    path = tmp_path / "car.toml"
    path.write_text(text)
    return path


def test_modes_of_a_vehicle_file_against_the_hand_matrices(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """The 4-DOF half car of distinct values (its file): |lambda| and the damping ratio of each
    pair against the eigenvalues of the companion matrix of M, C, K typed by hand, every label once."""
    got = json_of(capsys, "modes", "--vehicle", str(car_file(tmp_path)), "--modes", "0")
    M, C, K = hand_matrices()
    Minv = np.linalg.inv(M)
    lam = np.linalg.eigvals(np.block([[np.zeros((4, 4)), np.eye(4)], [-Minv @ K, -Minv @ C]]))
    lam = sorted((x for x in lam if x.imag > 0), key=abs)
    assert len(got["modes"]) == 4 and sorted(m["label"] for m in got["modes"]) == ["axle 1 hop", "axle 2 hop", "bounce", "pitch"]
    np.testing.assert_allclose([m["f_hz"] for m in got["modes"]], [abs(x) / (2 * math.pi) for x in lam], rtol=1e-10)
    np.testing.assert_allclose([m["zeta"] for m in got["modes"]], [-x.real / abs(x) for x in lam], rtol=1e-9)
    # The body's modes live in the body, the axles' in the axles.
    for m in got["modes"]:
        body = m["shares"]["body bounce"] + m["shares"]["body pitch"]
        assert body > 0.5 if m["label"] in ("bounce", "pitch") else body < 0.5
    assert got["N"] == 0 and got["vehicle"].endswith("car.toml")


def test_modes_on_the_paper_road_hold_the_quarter_cars(capsys: pytest.CaptureFixture[str]) -> None:
    """``--vehicle quarter-car --modes 2``: the beam's 4 modes under the one-axle vehicle. Its body,
    wheel and symmetric beam modes are the quarter car's own (linearise: another model, other
    coordinates), k = 2l - 1 for the paper's mode l, to rounding; the antisymmetric ones (k = 2, 4)
    carry no load at mid-span and are the beam's on its foundation, sqrt((kS + E h^3/12 kappa^4) /
    (rho h)) (|lambda| of a damped oscillator is its undamped frequency); the free pitch is the
    vehicle's rigid-body motion."""
    q = json_of(capsys, "modes", "--modes", "2")["modes"]
    v = json_of(capsys, "modes", "--modes", "2", "--vehicle", "quarter-car")["modes"]
    by_label = {m["label"]: m for m in v}
    names = {"body bounce": "bounce", "wheel hop": "axle 1 hop", "beam mode 1": "beam mode 1", "beam mode 2": "beam mode 3"}
    for m in q:
        if m["f_hz"] is None:
            assert any(x["label"] == names[m["label"]] and x["time_constant_s"] == pytest.approx(m["time_constant_s"], rel=1e-8) for x in v)
            continue
        ours = by_label[names[m["label"]]]
        assert ours["f_hz"] == pytest.approx(m["f_hz"], rel=1e-8) and ours["zeta"] == pytest.approx(m["zeta"], rel=1e-7)
    r = Parameters().road
    for k in (2, 4):
        kappa = k * math.pi / r.L
        f = math.sqrt((r.kS + r.E * r.h**3 / 12.0 * kappa**4) / (r.rho * r.h)) / (2 * math.pi)
        assert by_label[f"beam mode {k}"]["f_hz"] == pytest.approx(f, rel=1e-10)
    assert sum(1 for m in v if m["label"] == "rigid-body motion") == 2
    # The library call the command makes, for a vehicle with axles on the paper's road.
    truck = json_of(capsys, "modes", "--modes", "1", "--vehicle", "truck-2")
    assert [m["f_hz"] for m in truck["modes"]] == [m.f_hz for m in axle_modes(built_in("truck-2"), Parameters(), 1)]
    assert truck["beam_modes"] == 2 and {"bounce", "pitch", "beam mode 1", "beam mode 2"} <= {m["label"] for m in truck["modes"]}


def test_bode_of_the_decoupled_half_car_is_the_quarter_cars_delayed(capsys: pytest.CaptureFixture[str]) -> None:
    """J = M a b, a = b (the built-in half car): the point above the front axle moves as the
    paper's quarter car on the rigid road (its own frequency response, from linearise), the centre
    of gravity as the mean of that and the same l / V later, e^{-j omega l / V} (exact); each tyre
    force is the quarter car's in magnitude."""
    args = ("--fmin", "0.5", "--fmax", "30", "--points", "80", "--speed", "36")
    q = json_of(capsys, "bode", "--modes", "0", *args)["systems"]["rigid road"]
    a = half_car().axles[0].position
    got = json_of(capsys, "bode", "--vehicle", "half-car", "--point", str(a), *args)
    h = got["systems"]["rigid road"]
    f = np.array(got["f_hz"])
    tau = 2 * a / 10.0
    assert got["delays_s"] == pytest.approx([0.0, tau], abs=1e-15)
    np.testing.assert_allclose(h["point_acc"]["magnitude"], q["body_acc"]["magnitude"], rtol=1e-8)
    mean = np.abs(1.0 + np.exp(-2j * math.pi * f * tau)) / 2.0
    np.testing.assert_allclose(
        h["body_acc"]["magnitude"], mean * np.array(q["body_acc"]["magnitude"]), rtol=1e-8, atol=1e-8 * max(h["body_acc"]["magnitude"])
    )
    for i in (1, 2):
        np.testing.assert_allclose(h[f"Q_dyn_{i}"]["magnitude"], q["Q_dyn"]["magnitude"], rtol=1e-8)
    # The library call the command makes.
    r = frequency_response(half_car(), f, 10.0)
    np.testing.assert_allclose(h["pitch_acc"]["magnitude"], np.abs(r.pitch_acc), rtol=1e-12)
    assert set(got["units"]) == {"body_acc", "point_acc", "pitch_acc", "Q_dyn_1", "Q_dyn_2"}


def test_bode_of_the_quarter_car_as_a_vehicle_is_the_default(capsys: pytest.CaptureFixture[str]) -> None:
    """``--vehicle quarter-car``: the one-axle vehicle's body and tyre force are the default's on the
    rigid road (two models: M, C, K assembled by the vehicle, and linearise)."""
    args = ("--fmin", "0.5", "--fmax", "50", "--points", "60")
    q = json_of(capsys, "bode", "--modes", "0", *args)["systems"]["rigid road"]
    v = json_of(capsys, "bode", "--vehicle", "quarter-car", *args)["systems"]["rigid road"]
    for ours, theirs in (("body_acc", "body_acc"), ("Q_dyn_1", "Q_dyn")):
        np.testing.assert_allclose(v[ours]["magnitude"], q[theirs]["magnitude"], rtol=1e-8)
        np.testing.assert_allclose(v[ours]["phase_deg"], q[theirs]["phase_deg"], rtol=0, atol=1e-6)


def test_the_linear_commands_refuse_what_does_not_apply(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert "rigid road" in refused(capsys, "bode", "--vehicle", "half-car", "--modes", "3")
    assert "--point" in refused(capsys, "bode", "--point", "1.0")
    assert "--flight" in refused(capsys, "modes", "--vehicle", "half-car", "--flight")
    assert "invalid choice" in refused(capsys, "modes", "--vehicle", "truck-9")
    assert "--vehicle" in refused(capsys, "bode", "--vehicle", str(tmp_path / "none.toml"))


def test_the_figures(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """The bode and modes figures of a vehicle pass the figure checks."""
    import matplotlib

    matplotlib.use("Agg")
    from figure_checks import check_figure

    from wheelhop.analysis.studies.axle_bode import axle_bode_study
    from wheelhop.analysis.studies.axle_plots import axle_bode_figure
    from wheelhop.analysis.studies.plots import modes_figure

    check_figure(axle_bode_figure(axle_bode_study(built_in("truck-3"), np.geomspace(0.5, 30, 200), 20.0, -3.0), "truck-3"), "bode_vehicle")
    check_figure(modes_figure(axle_modes(built_in("tractor-semitrailer"), Parameters(), 1), "tractor-semitrailer"), "modes_vehicle")
    for command in ("bode", "modes"):
        plot = tmp_path / f"{command}.png"
        json_of(capsys, command, "--vehicle", "truck-2", "--plot", str(plot), *(["--modes", "0"] if command == "modes" else ["--points", "50"]))
        assert plot.stat().st_size > 0
