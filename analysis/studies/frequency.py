"""Frequency responses of the linear model from road height to the outputs.

The linear model's road input is the road velocity (see :mod:`wheelhop.model.linearise`); the
response to road height is that times j omega. Over road wavelength lambda at speed V the
excitation frequency is f = V / lambda.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from wheelhop.model.arguments import FREQUENCIES, checked
from wheelhop.model.linearise import OUTPUTS, linearise
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters, to_kmh
from wheelhop.model.scenario import SPEED

if TYPE_CHECKING:  # python-control is imported where it is used: a second to load (scipy.signal, matplotlib)
    import control

#: Units of each response per metre of road height.
UNITS = {"body_acc": "(m/s^2)/m", "Q_dyn": "N/m", "travel": "m/m", "tyre_deflection": "m/m", "wC": "m/m"}
#: The outputs the bode study shows.
BODE_OUTPUTS = ("body_acc", "Q_dyn", "travel", "tyre_deflection")


@checked(f_hz=FREQUENCIES)
def frequency_response(sys: control.StateSpace, f_hz: np.ndarray, outputs: Sequence[str] = OUTPUTS) -> dict[str, np.ndarray]:
    """Complex response from road height z_r (up +) to each output, at frequencies ``f_hz``.

    Parameters
    ----------
    sys : control.StateSpace
        A model from :func:`~wheelhop.model.linearise.linearise`.
    f_hz : array
        Frequencies [Hz].
    outputs : sequence of str
        Output names.

    Returns
    -------
    dict of ndarray
        ``{output: H(j 2 pi f)}``; units: output unit per metre of road height (body_acc in
        (m/s^2)/m, Q_dyn in N/m, travel, tyre_deflection and wC in m/m).
    """
    f_hz = np.asarray(f_hz, dtype=float)
    omega = 2.0 * math.pi * f_hz
    road = sys.input_labels.index("road_velocity")
    import control

    response = control.frequency_response(sys, omega)
    fresp = np.asarray(response.frdata)
    out = {}
    for name in outputs:
        k = sys.output_labels.index(name)
        out[name] = fresp[k, road, :] * (1j * omega)
    return out


@checked()
def magnitude_phase(response: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Magnitude and unwrapped phase [deg] of a complex response."""
    return np.abs(response), np.degrees(np.unwrap(np.angle(response)))


@checked(f_hz=FREQUENCIES)
def peaks(f_hz: np.ndarray, response: np.ndarray) -> list[tuple[float, float]]:
    """Interior maxima of |H| (frequency [Hz], magnitude), largest first; a maximum at either end
    of the range is not a peak (the response may go on rising beyond it)."""
    mag = np.abs(response)
    inner = np.nonzero((mag[1:-1] > mag[:-2]) & (mag[1:-1] >= mag[2:]))[0] + 1
    return sorted(((float(f_hz[i]), float(mag[i])) for i in inner), key=lambda p: -p[1])


@checked(f_hz=FREQUENCIES, speed=SPEED)
def bode_study(params: Parameters, structure: Structure | None, f_hz: np.ndarray, speed: float, load_width: bool = False) -> dict[str, Any]:
    """Frequency responses from road height, deformable and rigid road (and, with ``load_width``,
    the other load-width form), with their peaks."""
    structure = structure or Structure()
    variants = {f"deformable road, N = {structure.N}": structure, "rigid road": dataclasses.replace(structure, N=0)}
    if load_width:
        other = "consistent" if structure.load_width == "paper" else "paper"
        variants[f"deformable road, {other} load width"] = dataclasses.replace(structure, load_width=other)
    responses = {name: frequency_response(linearise(params, s), f_hz, BODE_OUTPUTS) for name, s in variants.items()}
    systems = {}
    for name, resp in responses.items():
        systems[name] = {}
        for out, H in resp.items():
            magnitude, phase = magnitude_phase(H)
            found = peaks(f_hz, H)
            systems[name][out] = {"magnitude": magnitude.tolist(), "phase_deg": phase.tolist(),
                                  "peaks": [{"f_hz": f, "magnitude": m} for f, m in found]}  # fmt: skip
    return {
        "f_hz": np.asarray(f_hz).tolist(),
        "speed_kmh": to_kmh(speed),
        "wavelength_m": (speed / np.asarray(f_hz)).tolist(),
        "input": "road height z_r [m], positive up",
        "units": {k: UNITS[k] for k in BODE_OUTPUTS},
        "systems": systems,
        "responses": responses,
    }


@checked()
def format_peaks(study: dict[str, Any]) -> str:
    """The largest interior peak of each response, with its unit."""
    f = study["f_hz"]
    lines = [f"frequency responses from road height, {f[0]:g}-{f[-1]:g} Hz ({len(f)} points)"]
    for name, outputs in study["systems"].items():
        parts = []
        for out, data in outputs.items():
            unit = study["units"][out]
            if data["peaks"]:
                p = data["peaks"][0]
                text = f"{out} peak {p['magnitude']:.4g} {unit} at {p['f_hz']:.3g} Hz"
                end = data["magnitude"][-1]
                if end > p["magnitude"]:
                    text += f" (a local one: |H| rises beyond it, to {end:.4g} {unit} at {f[-1]:g} Hz)"
                parts.append(text)
            else:
                edge = "rising to" if data["magnitude"][-1] >= data["magnitude"][0] else "falling from"
                parts.append(f"{out}: no peak inside the range ({edge} {max(data['magnitude']):.4g} {unit} at its end)")
        lines.append(f"  {name}: " + ", ".join(parts))
    return "\n".join(lines)
