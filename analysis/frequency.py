"""Frequency responses of the linear model from road height to the outputs.

The linear model's road input is the road velocity (see :mod:`wheelhop.model.linearise`); the
response to road height is that times j omega. Over road wavelength lambda at speed V the
excitation frequency is f = V / lambda.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import control
import numpy as np

from wheelhop.model.linearise import OUTPUTS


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
    response = control.frequency_response(sys, omega)
    fresp = np.asarray(response.frdata)
    out = {}
    for name in outputs:
        k = sys.output_labels.index(name)
        out[name] = fresp[k, road, :] * (1j * omega)
    return out


def wavelength_response(
    sys: control.StateSpace, speed: float, wavelength_m: np.ndarray, outputs: Sequence[str] = OUTPUTS
) -> dict[str, np.ndarray]:
    """Response to road height over road wavelength [m] at speed [m/s] (f = V / lambda)."""
    return frequency_response(sys, speed / np.asarray(wavelength_m, dtype=float), outputs)


def magnitude_phase(response: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Magnitude and unwrapped phase [deg] of a complex response."""
    return np.abs(response), np.degrees(np.unwrap(np.angle(response)))
