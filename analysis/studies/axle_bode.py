"""Frequency responses of a vehicle with axles on the rigid road, for ``wheelhop bode --vehicle``.

From road height (up positive) under the front axle, axle i meeting it d_i / V later, exactly
(:func:`~wheelhop.model.axle_frequency.frequency_response`): the body's acceleration at its centre
of gravity (``body_acc``) and, if asked, at a point of the body ``x`` metres ahead of it
(``point_acc``), the pitch acceleration (``pitch_acc``) and each axle's dynamic tyre force
(``Q_dyn_1``, ... front first), each with its magnitude, unwrapped phase and peaks (as the quarter
car's study, :func:`~wheelhop.analysis.studies.frequency.bode_study`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from wheelhop.analysis.studies.frequency import magnitude_phase, peaks
from wheelhop.model.arguments import FREQUENCIES, checked
from wheelhop.model.axle_frequency import frequency_response
from wheelhop.model.physics.axles import BodiesOnAxles
from wheelhop.model.physics.parameters import to_kmh
from wheelhop.model.scenario import SPEED

#: The system's name in the study (one: the rigid road).
RIGID = "rigid road"


@checked(f_hz=FREQUENCIES, speed=SPEED)
def axle_responses(vehicle: BodiesOnAxles, f_hz: np.ndarray, speed: float, point: float | None = None) -> dict[str, np.ndarray]:
    """``{output: H}`` per metre of road height (see the module docstring)."""
    r = frequency_response(vehicle, f_hz, speed)
    out = {"body_acc": r.body_acc}
    if point is not None:
        out["point_acc"] = r.point_acc(point)
    out["pitch_acc"] = r.pitch_acc
    out.update({f"Q_dyn_{i + 1}": r.Q[:, i] for i in range(r.Q.shape[1])})
    return out


@checked(f_hz=FREQUENCIES, speed=SPEED)
def axle_bode_study(vehicle: BodiesOnAxles, f_hz: np.ndarray, speed: float, point: float | None = None) -> dict[str, Any]:
    """The responses of :func:`axle_responses` with their peaks, in the form of the quarter car's
    study (``systems`` holds the one system, the rigid road), and the axles' delays d_i / V [s]."""
    responses = axle_responses(vehicle, f_hz, speed, point)
    system = {}
    for out, H in responses.items():
        magnitude, phase = magnitude_phase(H)
        system[out] = {
            "magnitude": magnitude.tolist(),
            "phase_deg": phase.tolist(),
            "peaks": [{"f_hz": f, "magnitude": m} for f, m in peaks(f_hz, H)],
        }
    units = {out: "(rad/s^2)/m" if out == "pitch_acc" else "N/m" if out.startswith("Q_dyn") else "(m/s^2)/m" for out in responses}
    return {
        "f_hz": np.asarray(f_hz).tolist(),
        "speed_kmh": to_kmh(speed),
        "wavelength_m": (speed / np.asarray(f_hz)).tolist(),
        "input": "road height z_r [m], positive up, under the front axle; axle i meets it d_i / V later (exact delay)",
        "delays_s": (np.array(vehicle.offsets()) / speed).tolist(),
        "point_m": point,
        "units": units,
        "systems": {RIGID: system},
        "responses": {RIGID: responses},
    }
