"""A vehicle with axles on an ISO 8608 random road (rigid), for ``wheelhop random-road --vehicle``.

The axles ride one road: axle i meets the front axle's road d_i / V later, so their inputs are
correlated. The band integral integrates |H(f)|^2 G_z(f) with each response's exact delay
(:func:`~wheelhop.analysis.studies.axle_bode.axle_responses`) over the class's band, on the
quarter car's grid (:func:`~wheelhop.analysis.studies.random_road.rms_band_integral`); the
Gaussian estimate of each axle's time in flight is P(Q_i < 0) of its static load and dynamic force.
Monte Carlo: the vehicle on seeded profiles of the class (:func:`~wheelhop.analysis.studies.axle_run.run_axles`,
rigid road), bonded for the RMS and unilateral for each axle's fraction of time in flight, over the
window after ``settle`` (trapezoids over the output points). A Lyapunov solve has no exact delay, so
it is not made here.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from wheelhop.analysis.studies.axle_bode import axle_responses
from wheelhop.analysis.studies.axle_run import axle_setup, pitch_acceleration, run_axles
from wheelhop.analysis.studies.progress import progress
from wheelhop.analysis.studies.random_road import RoadSpectrum, loss_of_contact_probability
from wheelhop.model.arguments import checked, integer_in
from wheelhop.model.errors import SolverError
from wheelhop.model.physics.axles import BodiesOnAxles
from wheelhop.model.physics.iso8608 import ISO8608Profile
from wheelhop.model.physics.parameters import Parameters, to_kmh
from wheelhop.model.scenario import Scenario


@checked(points=integer_in(minimum=2))
def axle_band_integral(vehicle: BodiesOnAxles, road: RoadSpectrum, points: int = 4000) -> dict[str, float]:
    """RMS of ``body_acc`` [m/s^2], ``pitch_acc`` [rad/s^2] and ``Q_dyn_i`` [N] from the
    band-limited PSD with the axles' correlated (delayed) inputs (trapezoid on a logarithmic grid)."""
    lo, hi = road.band_hz
    f = np.geomspace(lo, hi, points)
    G = road.height_psd(f)
    return {name: float(math.sqrt(np.trapezoid(np.abs(H) ** 2 * G, f))) for name, H in axle_responses(vehicle, f, road.speed).items()}


def _window_rms(t: np.ndarray, y: np.ndarray, settle: float) -> float:
    keep = t >= settle
    return float(math.sqrt(np.trapezoid(y[keep] ** 2, t[keep]) / (t[keep][-1] - t[keep][0])))


@checked()
def axle_monte_carlo(vehicle: BodiesOnAxles, params: Parameters, road: RoadSpectrum, runs: int = 4, duration: float = 30.0, settle: float = 5.0,
                     seed: int = 0, dt: float = 1e-3, flight: bool = True, show_progress: bool = True) -> dict[str, Any]:  # fmt: skip
    """The vehicle on ``runs`` seeded profiles (see the module docstring): the mean over runs of
    each run's RMS (bonded) and its standard error, and each axle's fraction of time in flight
    (unilateral; None, with ``flight_failed`` saying why, if a run with loss of contact fails, as
    when the contact chatters)."""
    tmax = settle + duration
    loads = [W for W, _ in vehicle.static_loads(params.g)]
    values: dict[str, list[float]] = {}
    fractions: list[list[float]] = []
    failed: str | None = None
    for k in progress(range(runs), f"Monte Carlo class {road.road_class}", show_progress):
        profile = ISO8608Profile(road.road_class, road.speed * tmax + max(vehicle.offsets()) + 1.0, seed=seed + k, spec=road.spec)
        scenario = Scenario(V=road.speed, tmax=tmax, dt=dt, road=profile)
        bonded = run_axles(vehicle, params, 0, scenario, contact="bonded")
        t, R = bonded.t, bonded.signals["R"][:, bonded.contact_columns(0)]
        found = {
            "body_acc": _window_rms(t, bonded.signals["body_acc"][:, 0], settle),
            "pitch_acc": _window_rms(t, pitch_acceleration(bonded), settle),
        }
        found.update({f"Q_dyn_{i + 1}": _window_rms(t, R[:, i] - W, settle) for i, W in enumerate(loads)})
        for name, value in found.items():
            values.setdefault(name, []).append(value)
        if flight and failed is None:
            try:
                free = run_axles(vehicle, params, 0, scenario, contact="unilateral")
            except SolverError as exc:  # the contact chatters: no fraction, said why
                failed = f"run {k + 1} (seed {seed + k}) with loss of contact failed: {exc}"
                fractions = []
                continue
            keep = free.t >= settle
            s = free.s[keep][:, free.contact_columns(0)]
            fractions.append([float(np.trapezoid(1.0 - s[:, i], free.t[keep]) / duration) for i in range(len(loads))])
    sem = lambda xs: float(np.std(xs, ddof=1) / math.sqrt(len(xs))) if len(xs) > 1 else None  # noqa: E731
    flights = np.array(fractions) if fractions else None
    return {
        "runs": runs,
        "duration_s": duration,
        "settle_s": settle,
        "rms_bonded": {k: float(np.mean(v)) for k, v in values.items()},
        "rms_bonded_sem": {k: sem(v) for k, v in values.items()},
        "flight_fraction": None if flights is None else [float(x) for x in flights.mean(axis=0)],
        "flight_fraction_sem": None if flights is None else [sem(list(flights[:, i])) for i in range(flights.shape[1])],
        "flight_failed": failed,
    }


@checked()
def axle_random_road_study(vehicle: BodiesOnAxles, params: Parameters, road: RoadSpectrum, runs: int = 4, duration: float = 30.0, seed: int = 0,
                           dt: float = 1e-3, show_progress: bool = True) -> dict[str, Any]:  # fmt: skip
    """The band integral with correlated inputs and each axle's Gaussian P(loss of contact),
    beside Monte Carlo runs (see the module docstring)."""
    axle_setup(vehicle, params, 0, Scenario(V=road.speed))  # the vehicle's checks, before any run
    band = axle_band_integral(vehicle, road)
    loads = [W for W, _ in vehicle.static_loads(params.g)]
    p_loss = [loss_of_contact_probability(W, band[f"Q_dyn_{i + 1}"]) for i, W in enumerate(loads)]
    mc = axle_monte_carlo(vehicle, params, road, runs, duration, seed=seed, dt=dt, show_progress=show_progress)
    return {
        "class": road.road_class,
        "speed_kmh": to_kmh(road.speed),
        "band_hz": list(road.band_hz),
        "gd_n0": road.spec.gd_n0(road.road_class),
        "delays_s": (np.array(vehicle.offsets()) / road.speed).tolist(),
        "static_loads": loads,
        "rms_band_integral": band,
        "p_loss_of_contact": p_loss,
        "monte_carlo": mc,
        "rms_ratio_monte_carlo_to_band_integral": {k: mc["rms_bonded"][k] / band[k] for k in band},
    }


@checked()
def format_axle_study(study: dict[str, Any]) -> str:
    """The study as text: the band integral beside Monte Carlo, each axle's time in flight."""
    mc = study["monte_carlo"]
    pm = lambda v: "" if v is None else f" +- {v:.2g}"  # noqa: E731
    lines = [f"ISO 8608 class {study['class']} at {study['speed_kmh']:.1f} km/h, band {study['band_hz'][0]:.3f}-{study['band_hz'][1]:.2f} Hz, "
             f"axles' delays {', '.join(f'{d:.3f}' for d in study['delays_s'])} s",
             f"{'output':<16} {'band integral':>14} {'Monte Carlo (bonded)':>26}"]  # fmt: skip
    for key, value in study["rms_band_integral"].items():
        lines.append(f"{key:<16} {value:14.5g} {mc['rms_bonded'][key]:14.5g}{pm(mc['rms_bonded_sem'][key])}")
    if mc["flight_failed"]:
        lines.append(f"no simulated time in flight: {mc['flight_failed']}")
    for i, p in enumerate(study["p_loss_of_contact"]):
        simulated = "" if mc["flight_fraction"] is None else f", simulated {mc['flight_fraction'][i]:.4f}{pm(mc['flight_fraction_sem'][i])}"
        lines.append(f"axle {i + 1}: fraction of time in flight, Gaussian estimate P(Q < 0) = {p:.4f}{simulated}")
    return "\n".join(lines)
