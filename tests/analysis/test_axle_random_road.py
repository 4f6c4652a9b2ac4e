"""``wheelhop random-road --vehicle``: the RMS with the axles' correlated inputs against the
decoupled half car's closed form from the quarter car's own response (linearise) with the delay
written here, against the library's correlated-input integral, and against Monte Carlo runs."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from wheelhop.analysis.cli import main
from wheelhop.analysis.studies.axle_random_road import axle_band_integral
from wheelhop.analysis.studies.frequency import frequency_response
from wheelhop.analysis.studies.random_road import RoadSpectrum
from wheelhop.model.axle_frequency import random_road_rms
from wheelhop.model.linearise import linearise
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.vehicle_library import half_car

V = 20.0


def test_the_decoupled_half_car_in_closed_form() -> None:
    """J = M a b, a = b: the centre of gravity is the mean of two quarter cars (the paper's), the
    rear one tau = l / V later, the pitch their difference over l, so |H|^2 = |H_q|^2 |1 +- e^{-j
    omega tau}|^2 / 4 (/ l^2): the band integral on the same grid, from the quarter car's own
    response, to rounding; each tyre force is the quarter car's."""
    road = RoadSpectrum("C", V)
    got = axle_band_integral(half_car(), road)
    l = 2 * half_car().axles[0].position
    f = np.geomspace(*road.band_hz, 4000)
    H = frequency_response(linearise(Parameters(), Structure(N=0)), f, ("body_acc", "Q_dyn"))
    G = road.height_psd(f)
    e = np.exp(-2j * math.pi * f * l / V)
    rms = lambda S: math.sqrt(np.trapezoid(S * G, f))  # noqa: E731
    assert got["body_acc"] == pytest.approx(rms(np.abs(H["body_acc"]) ** 2 * np.abs(1 + e) ** 2 / 4), rel=1e-9)
    assert got["pitch_acc"] == pytest.approx(rms(np.abs(H["body_acc"]) ** 2 * np.abs(1 - e) ** 2 / l**2), rel=1e-9)
    for k in ("Q_dyn_1", "Q_dyn_2"):
        assert got[k] == pytest.approx(rms(np.abs(H["Q_dyn"]) ** 2), rel=1e-9)
    # The correlation matters: independent inputs would give (|H_q|^2 / 2) for the centre of gravity.
    assert abs(got["body_acc"] / rms(np.abs(H["body_acc"]) ** 2 / 2) - 1.0) > 0.05


def test_the_library_integral() -> None:
    """The library's correlated-input integral (a linear grid of its own, trapezoid) over the same
    band: the two grids' trapezoid errors bound the difference (measured 2e-7 with 20000 points)."""
    road = RoadSpectrum("C", V)
    got = axle_band_integral(half_car(), road)
    lo, hi = road.band_hz
    lib = random_road_rms(half_car(), V, road.spec.gd_n0("C"), lo, hi, points=20000)
    assert got["body_acc"] == pytest.approx(lib["body_acc"], rel=1e-5)
    assert got["pitch_acc"] == pytest.approx(lib["pitch_acc"], rel=1e-5)
    assert got["Q_dyn_1"] == pytest.approx(lib["Q_1"], rel=1e-5)


def test_the_command_against_monte_carlo(capsys: pytest.CaptureFixture[str]) -> None:
    """Two 30 s runs of the half car on class C at 15 km/h (rigid road), bonded: each RMS within
    10 % of the band integral (the quarter car's own Monte Carlo comes out 2-4 % above it on these
    profiles: 1.03 for the body at 15 km/h), and no time in flight where P(Q < 0) is nil."""
    code = main(["random-road", "--vehicle", "half-car", "--runs", "2", "--duration", "30", "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    got = json.loads(captured.out)
    assert set(got["rms_band_integral"]) == {"body_acc", "pitch_acc", "Q_dyn_1", "Q_dyn_2"}
    for key, ratio in got["rms_ratio_monte_carlo_to_band_integral"].items():
        assert 0.9 < ratio < 1.1, key
    assert got["monte_carlo"]["flight_fraction"] == [0.0, 0.0] and got["p_loss_of_contact"][0] < 1e-6
    assert got["rms_band_integral"] == axle_band_integral(half_car(), RoadSpectrum("C", 15 / 3.6))


def test_the_command_refuses_the_beam(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["random-road", "--vehicle", "half-car", "--modes", "3"])
    err = capsys.readouterr().err
    assert code == 2 and "rigid" in err and len(err.strip().splitlines()) == 1


def test_the_figure() -> None:
    import matplotlib

    matplotlib.use("Agg")
    from figure_checks import check_figure

    from wheelhop.analysis.studies.axle_plots import axle_random_road_figure
    from wheelhop.analysis.studies.axle_random_road import axle_random_road_study
    from wheelhop.model.physics.vehicle_library import built_in

    road = RoadSpectrum("C", V)
    study = axle_random_road_study(built_in("truck-3"), Parameters(), road, runs=1, duration=3.0, show_progress=False)
    check_figure(axle_random_road_figure(built_in("truck-3"), road, study, "truck-3"), "random_road_vehicle")
