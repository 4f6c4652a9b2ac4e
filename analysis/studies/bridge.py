"""Bridge studies: one crossing, the amplification factor against speed, drive-by frequencies.

- :func:`format_crossing`: what the ``bridge`` command prints for one run.
- :func:`speed_sweep`: the dynamic amplification factor over speeds, with Frýba's speed parameter
  alpha = V L / (pi sqrt(EI/mu)), run in parallel by the sweep machinery and resumable from its CSV.
- :func:`drive_by`: the spectra of the vehicle's body and axle accelerations while it is on the
  span, with the frequencies a drive-by reading looks for (Yang, Lin & Yau 2004): the span's
  f_bn, their shifted companions f_bn -+ n V / (2 L), the driving frequencies n V / L and the
  vehicle's own; and, of all the spectrum's peaks, the one nearest f_b1 against the true f_b1, on a smooth and on an
  ISO 8608 road, beside a vehicle parked at mid-span while a truck crosses.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from wheelhop.analysis.studies.bridge_case import BridgeCase
from wheelhop.analysis.studies.parallel import check_workers, run_many
from wheelhop.analysis.studies.progress import progress
from wheelhop.analysis.studies.roads import RoadSpec
from wheelhop.analysis.studies.sweep import SweepFile
from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.parameters import from_kmh, to_kmh
from wheelhop.model.physics.vehicles import MovingForce, Passage
from wheelhop.model.solvers.crossing import crossing_problem
from wheelhop.model.solvers.crossing_result import CrossingResult

#: The figures each speed's row carries.
SPEED_COLUMNS = ("alpha", "amplification", "max_deflection", "static_deflection", "max_acceleration", "body_acc_rms", "min_contact_force",
                 "lift_offs", "status", "error", "seconds")  # fmt: skip


# -- one crossing ------------------------------------------------------------------------------------


@checked()
def format_crossing(result: CrossingResult) -> str:
    """The ``bridge`` command's report of one run."""
    s = result.summary()
    span = result.span
    lines = [
        f"span L = {span.L:g} m, f_b1 = {span.frequency_hz(1):.3f} Hz, {result.N} modes; {len(result.kinds)} vehicle(s)",
        f"largest mid-span deflection   {1e3 * s['max_midspan_deflection']:10.4f} mm",
        f"static, same loads and model  {1e3 * s['static_midspan_deflection']:10.4f} mm",
        f"dynamic amplification factor  {s['amplification']:10.4f}",
        f"largest mid-span acceleration {s['max_midspan_acceleration']:10.4f} m/s^2",
        f"largest deck acceleration     {s['max_deck_acceleration']:10.4f} m/s^2 (x = {s['max_deck_acceleration_x']:.2f} m, "
        f"t = {s['max_deck_acceleration_t']:.3f} s)",
    ]
    for j, (v, p) in enumerate(zip(s["vehicles"], result.traffic.passages)):
        alpha = span.critical_parameter(p.V)
        lines.append(f"vehicle {j}: {v['kind']} at {to_kmh(p.V):g} km/h ({p.path}, alpha = {alpha:.4f})")
        lines.append(f"  body acceleration on the span: RMS {v['body_acc_rms']:.4f} m/s^2, peak {v['body_acc_peak']:.4f} m/s^2")
        lines.append(f"  least contact force {v['min_contact_force']:.1f} N (weight {v['weight']:.1f} N); lift-offs: {v['lift_offs']}")
    lines.append("events:" if s["events"] else "events: none")
    for e in s["events"]:
        who = f" (vehicle {e['vehicle']}{', ' + e['contact'] if 'contact' in e else ''})" if "vehicle" in e else ""
        lines.append(f"  t = {e['t']:.6f} s  {e['kind']}{who}")
    return "\n".join(lines)


# -- amplification against speed ----------------------------------------------------------------


@dataclass(frozen=True)
class SpeedTask:
    """One run of a speed sweep (picklable: a worker runs it as it is)."""

    id: str
    case: BridgeCase
    speed: float  # km/h

    @property
    def values(self) -> tuple[tuple[str, float], ...]:
        return (("speed", self.speed),)

    def run(self) -> dict[str, Any]:
        case = self.case.with_speed(from_kmh(self.speed))
        result = case.run()
        s = result.summary()
        first = s["vehicles"][0]
        return {
            "id": self.id, "speed": self.speed, "alpha": case.span.critical_parameter(from_kmh(self.speed)),
            "amplification": s["amplification"], "max_deflection": s["max_midspan_deflection"], "static_deflection": s["static_midspan_deflection"],
            "max_acceleration": s["max_midspan_acceleration"], "body_acc_rms": first["body_acc_rms"],
            "min_contact_force": min(v["min_contact_force"] for v in s["vehicles"]), "lift_offs": sum(v["lift_offs"] for v in s["vehicles"]),
        }  # fmt: skip


@checked()
def speed_sweep(case: BridgeCase, speeds_kmh: Sequence[float], workers: int = 2, out: str | os.PathLike[str] | None = None,
                show_progress: bool = True, retry_failed: bool = False) -> list[dict[str, Any]]:  # fmt: skip
    """The amplification factor and the other figures of one crossing at each speed.

    Runs go to ``workers`` processes (:func:`~wheelhop.analysis.studies.parallel.run_many`); with
    ``out`` every row is written to that CSV as it finishes and a second call resumes it (a file
    holding another sweep is refused; ``retry_failed`` runs its failed speeds again). Returns the
    rows sorted by speed (``status`` "ok" or "failed").
    """
    check_workers(workers)
    speeds = [float(v) for v in speeds_kmh]
    if not speeds or any(not (math.isfinite(v) and v > 0.0) for v in speeds):
        raise ParameterError("speeds", speeds, "must be a non-empty list of speeds > 0 km/h")
    if any(p.path == "fixed" for p in case.passages):
        raise ParameterError("path", "fixed", "a speed sweep moves the vehicles: every path must be forward or backward")
    file = None
    rows: list[dict[str, Any]] = []
    done: set[str] = set()
    if out is not None:
        file = SweepFile(out, {"bridge_speeds": speeds, "case": case.describe()}, ["speed"], results=SPEED_COLUMNS)
        file.open()
        if retry_failed:
            file.drop_failed()
        held = file.rows()
        rows = [_typed(r) for r in held]
        done = {r["id"] for r in held}
    tasks = [SpeedTask(f"{i:06d}", case, v) for i, v in enumerate(speeds) if f"{i:06d}" not in done]
    for row in progress(run_many(tasks, workers), "bridge speeds", show_progress, total=len(tasks)):
        if file is not None:
            file.append(row)
        rows.append(row)
    return sorted(rows, key=lambda r: float(r["speed"]))


def _typed(row: dict[str, str]) -> dict[str, Any]:
    """A CSV row with its numbers as numbers."""
    out: dict[str, Any] = {}
    for k, v in row.items():
        try:
            out[k] = float(v) if k not in ("id", "status", "error") and v != "" else v
        except ValueError:
            out[k] = v
    return out


@checked()
def format_speeds(rows: list[dict[str, Any]]) -> str:
    lines = [f"{'km/h':>8} {'alpha':>8} {'DAF':>8} {'w_max mm':>10} {'acc m/s2':>9} {'body RMS':>9} {'min R kN':>9} {'lifts':>5}"]
    for r in rows:
        if r["status"] != "ok":
            lines.append(f"{float(r['speed']):8.1f}  failed: {r['error']}")
            continue
        lines.append(f"{float(r['speed']):8.1f} {r['alpha']:8.4f} {r['amplification']:8.4f} {1e3 * r['max_deflection']:10.4f} "
                     f"{r['max_acceleration']:9.4f} {r['body_acc_rms']:9.4f} {r['min_contact_force'] / 1e3:9.2f} {int(r['lift_offs']):5d}")  # fmt: skip
    ok = [r for r in rows if r["status"] == "ok"]
    if ok:
        top = max(ok, key=lambda r: r["amplification"])
        lines.append(f"largest amplification {top['amplification']:.4f} at {float(top['speed']):g} km/h (alpha = {top['alpha']:.4f})")
    return "\n".join(lines)


# -- drive-by --------------------------------------------------------------------------------------


#: When the truck of the parked reading enters the span [s].
TRUCK_ENTRY = 0.2
#: Zero padding of the spectra: the window is padded to at least this many times its length.
PAD_FACTOR = 16


@checked()
def spectrum(signal: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum of ``signal`` [unit] sampled every dt [s]: mean removed, a
    Hann window, zero-padded to the next power of two >= :data:`PAD_FACTOR` times its length,
    scaled so that a sine of amplitude A shows a peak of about A. Returns (f [Hz], |X|)."""
    x = np.asarray(signal, dtype=float)
    x = x - x.mean()
    window = np.hanning(x.size)
    n = 1 << int(math.ceil(math.log2(PAD_FACTOR * x.size)))
    X = np.abs(np.fft.rfft(x * window, n)) * 2.0 / window.sum()
    return np.fft.rfftfreq(n, dt), X


@checked()
def vehicle_frequencies(passage: Passage) -> list[float]:
    """The vehicle's own frequencies on a rigid road [Hz]."""
    return passage.vehicle.natural_frequencies()


@checked()
def marked_frequencies(case: BridgeCase, V: float, modes: int = 3) -> dict[str, list[float]]:
    """The frequencies a drive-by spectrum is read against [Hz] (see the module docstring)."""
    span = case.span
    fb = [span.frequency_hz(n) for n in range(1, modes + 1)]
    return {
        "bridge": fb,
        "shifted": [f + sign * n * V / (2.0 * span.L) for n, f in enumerate(fb, 1) for sign in (-1.0, 1.0)],
        "driving": [n * V / span.L for n in range(1, modes + 1)],
        "vehicle": vehicle_frequencies(case.passages[0]),
    }


#: A spectral peak counts if it reaches this fraction of the spectrum's largest value above
#: :data:`LOWEST_HZ` (the zero-padded window's side lobes stay below it).
PEAK_FRACTION = 0.05
#: Frequencies below this are the crossing's quasi-static trend, not peaks [Hz].
LOWEST_HZ = 0.5


@checked()
def spectral_peaks(f: np.ndarray, X: np.ndarray) -> np.ndarray:
    """The frequencies [Hz] of the local maxima of |X| above :data:`LOWEST_HZ` that reach
    :data:`PEAK_FRACTION` of the largest one there."""
    idx = np.nonzero(f > LOWEST_HZ)[0]
    if idx.size < 3:
        raise ParameterError("dt", float(f[1] - f[0]) if f.size > 1 else None, "resolves no spectrum")
    top = float(np.max(X[idx]))
    inner = idx[1:-1]
    peak = (X[inner] >= X[inner - 1]) & (X[inner] >= X[inner + 1]) & (X[inner] >= PEAK_FRACTION * top)
    return f[inner[peak]]


@checked()
def identified_peak(f: np.ndarray, X: np.ndarray, target: float) -> float:
    """The spectral peak (:func:`spectral_peaks`) nearest ``target`` [Hz]; the search is over every
    peak of the spectrum, so a road or vehicle peak nearer the target is what it reports."""
    peaks = spectral_peaks(f, X)
    return float(peaks[np.argmin(np.abs(peaks - target))])


def _readings(result: CrossingResult, vehicle: int, mask: np.ndarray, case: BridgeCase) -> dict[str, Any]:
    dt = case.dt
    f_b1 = case.span.frequency_hz(1)
    out: dict[str, Any] = {"window_s": float(np.count_nonzero(mask) * dt)}
    for name in ("body_acc", "axle_acc"):
        f, X = spectrum(result.signals[name][mask, vehicle], dt)
        peak = identified_peak(f, X, f_b1)
        out[name] = {"f": f, "X": X, "peak_hz": peak, "error_hz": peak - f_b1, "peaks_hz": spectral_peaks(f, X)}
    return out


def _on_grid(result: CrossingResult, mask: np.ndarray) -> np.ndarray:
    """The output points on the run's grid (the switch and stop points dropped), within ``mask``."""
    t = result.t
    grid = np.abs(t / result.traffic.dt - np.round(t / result.traffic.dt)) < 1e-6
    first = np.concatenate([[True], np.diff(t) > 0.0])
    return mask & grid & first


@checked()
def drive_by(case: BridgeCase, iso_class: str = "A", seed: int = 0, truck: float = 300e3, parked_window: float = 3.0) -> dict[str, Any]:
    """Drive-by readings of the first vehicle of ``case`` on a smooth and on an ISO 8608 road, and of
    the same vehicle parked at mid-span while a moving force ``truck`` [N] crosses at its speed
    (the spectrum over ``parked_window`` s from the truck's exit, read against the coupled
    frequency :func:`parked_frequency`, ``parked_coupled_f_b1``).

    Returns a dict with ``true_f_b1`` [Hz], ``marks`` (:func:`marked_frequencies`), ``spectra``
    (per case: ``window_s``, and for ``body_acc`` and ``axle_acc`` the spectrum ``f``, ``X``, the
    ``peak_hz`` identified nearest f_b1 and its ``error_hz``), the window and zero padding used.
    """
    first = case.passages[0]
    if first.path == "fixed":
        raise ParameterError("path", first.path, "drive-by needs the first vehicle to cross (forward or backward)")
    alone = dataclasses.replace(case, passages=(first,))
    cases: list[tuple[str, BridgeCase, Any]] = []
    for label, road in (("smooth", RoadSpec("flat")), (f"ISO 8608 class {iso_class}", RoadSpec("iso8608", road_class=iso_class, seed=seed))):
        # On the rough road: at least 10 m of it before the span to settle on, and the whole path on
        # it (a forward vehicle starts V entry before the span, a backward one ends V after past it).
        reach_back = first.V * (first.entry if first.path == "forward" else alone.after)
        approach = max(alone.approach, 10.0, reach_back) if road.name == "iso8608" else alone.approach
        run_case = dataclasses.replace(alone, road=road, approach=approach,
                                       passages=(dataclasses.replace(first, entry=max(first.entry, approach / first.V)),))  # fmt: skip
        cases.append((label, run_case, lambda r: r.on_span(0)))
    parked = dataclasses.replace(first, V=0.0, path="fixed", entry=0.0)
    # The parked record is the free vibration after the truck has left the span, the same length at
    # every truck speed: while the truck is on the span its forcing (at its own speed's frequencies)
    # pulled the reading off the coupled frequency (measured at 36 km/h over 3 s from the entry:
    # 4.7760 Hz, at 100 km/h 4.6997 Hz, against 4.7613 Hz).
    crossing = Passage(MovingForce(truck), V=first.V, entry=TRUCK_ENTRY, path=first.path)
    gone = TRUCK_ENTRY + alone.span.L / first.V
    park_case = dataclasses.replace(alone, passages=(parked, crossing), road=RoadSpec("flat"), duration=gone + parked_window)
    cases.append(("parked at mid-span, a truck crossing", park_case, lambda r: r.t >= gone))
    runs: dict[str, Any] = {}
    for label, run_case, window in progress(cases, "drive-by", total=len(cases)):
        result = run_case.run()
        runs[label] = _readings(result, 0, _on_grid(result, window(result)), case)
    coupled = parked_frequency(alone)
    for name in ("body_acc", "axle_acc"):
        reading = runs["parked at mid-span, a truck crossing"][name]
        reading["coupled_hz"], reading["coupled_error_hz"] = coupled, reading["peak_hz"] - coupled
    return {
        "true_f_b1": case.span.frequency_hz(1),
        "parked_coupled_f_b1": coupled,
        "speed_kmh": to_kmh(first.V),
        "marks": marked_frequencies(case, first.V),
        "spectra": runs,
        "window": "Hann over the time the vehicle is on the span (parked: from the truck's exit)",
        "zero_padding": f"to the next power of two >= {PAD_FACTOR} x the window",
    }


@checked()
def parked_frequency(case: BridgeCase) -> float:
    """The first bridge-like frequency of the span carrying the case's first vehicle parked at
    mid-span [Hz]: the coupled system's natural frequency nearest f_b1 (its linearisation in
    contact), the frequency the parked reading should find."""
    parked = dataclasses.replace(case, passages=(dataclasses.replace(case.passages[0], V=0.0, path="fixed", entry=0.0),), road=RoadSpec("flat"),
                                 duration=1.0)  # fmt: skip
    traffic = parked.traffic()
    problem = crossing_problem(parked.structure, traffic.profile)
    f = problem.frequencies((parked.span, parked.g), traffic)
    f_b1 = case.span.frequency_hz(1)
    return float(f[np.argmin(np.abs(f - f_b1))])


@checked()
def format_drive_by(found: dict[str, Any]) -> str:
    fb1 = found["true_f_b1"]
    marks = found["marks"]
    lines = [
        f"drive-by at {found['speed_kmh']:g} km/h: true f_b1 = {fb1:.4f} Hz",
        "  bridge f_bn "
        + ", ".join(f"{f:.3f}" for f in marks["bridge"])
        + " Hz; shifted f_bn -+ nV/2L "
        + ", ".join(f"{f:.3f}" for f in marks["shifted"]),
        "  driving nV/L "
        + ", ".join(f"{f:.3f}" for f in marks["driving"])
        + " Hz; vehicle "
        + ", ".join(f"{f:.3f}" for f in marks["vehicle"])
        + " Hz",
        f"  {found['window']}; zero padding {found['zero_padding']}",
        f"{'case':>38} {'window s':>9} {'body peak Hz':>13} {'error':>8} {'axle peak Hz':>13} {'error':>8}",
    ]
    for label, r in found["spectra"].items():
        b, a = r["body_acc"], r["axle_acc"]
        lines.append(f"{label:>38} {r['window_s']:9.3f} {b['peak_hz']:13.4f} {b['error_hz']:+8.4f} {a['peak_hz']:13.4f} {a['error_hz']:+8.4f}")
    parked = found["spectra"]["parked at mid-span, a truck crossing"]
    lines.append(f"  errors against the true f_b1; parked, against the coupled span + vehicle {found['parked_coupled_f_b1']:.4f} Hz: "
                 f"body {parked['body_acc']['coupled_error_hz']:+.4f}, axle {parked['axle_acc']['coupled_error_hz']:+.4f} Hz")  # fmt: skip
    return "\n".join(lines)


@checked()
def drive_by_json(found: dict[str, Any]) -> dict[str, Any]:
    """``found`` without the spectra's arrays."""
    spectra = {label: {"window_s": r["window_s"], **{k: {n: r[k][n] for n in ("peak_hz", "error_hz", "peaks_hz", "coupled_error_hz") if n in r[k]} for k in ("body_acc", "axle_acc")}}
               for label, r in found["spectra"].items()}  # fmt: skip
    return {**{k: v for k, v in found.items() if k != "spectra"}, "spectra": spectra}
