"""International Roughness Index (ASTM E1926): the golden quarter car over a measured profile.

The procedure of the standard: smooth the profile with a 250 mm moving average (when it is
sampled more finely), start the car on the profile's average slope over its first 11 m, drive it
at 80 km/h with the exact state-transition matrices of the linear golden car for a profile that is
linear between samples, and accumulate the rectified suspension velocity. The IRI is that
accumulation divided by the distance, in m/km (mm/m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.signal

from wheelhop.model.errors import ParameterError, ProfileError
from wheelhop.model.parameters import GoldenCar
from wheelhop.model.roads import check_samples


@dataclass(frozen=True)
class IRIResult:
    """IRI of a profile [m/km], its length [m] and, on request, per-segment values."""

    iri: float
    length: float
    segments: list[dict[str, float]] = field(default_factory=list)

    def as_dict(self) -> dict[str, object]:
        return {"iri": self.iri, "length_m": self.length, "segments": self.segments}


def golden_car_matrices(car: GoldenCar = GoldenCar()) -> tuple[np.ndarray, np.ndarray]:
    """A, B of the golden car: states (z_s, z_s', z_u, z_u'), input the profile elevation."""
    k1, k2, mu, c = car.kt, car.ks, car.mu, car.cs
    A = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-k2, -c, k2, c],
            [0.0, 0.0, 0.0, 1.0],
            [k2 / mu, c / mu, -(k1 + k2) / mu, -c / mu],
        ]
    )
    B = np.array([0.0, 0.0, 0.0, k1 / mu])
    return A, B


def smooth(height: np.ndarray, dx: float, base: float) -> np.ndarray:
    """The standard's moving average over ``base`` [m] (no smoothing when dx >= base)."""
    k = max(1, int(round(base / dx)))
    if k == 1:
        return height
    kernel = np.full(k, 1.0 / k)
    return np.convolve(height, kernel, mode="valid")


def iri(distance: np.ndarray, height: np.ndarray, segment: float | None = None, car: GoldenCar = GoldenCar()) -> IRIResult:
    """IRI of a profile sampled at a constant interval.

    Parameters
    ----------
    distance, height : array
        Distances [m] (constant spacing) and elevations [m].
    segment : float, optional
        Also report the IRI of consecutive segments this long [m].
    car : GoldenCar
        The reference car and the procedure's constants.

    Raises
    ------
    ProfileError
        If the profile is malformed, unevenly spaced or shorter than the initialisation length.
    """
    d, z = check_samples(distance, height, "IRI profile", minimum=2)
    steps = np.diff(d)
    dx = float(np.mean(steps))
    if np.max(np.abs(steps - dx)) > 1e-6 * dx + 1e-9:
        row = int(np.argmax(np.abs(steps - dx)))
        raise ProfileError(f"IRI profile: the sample interval must be constant; it is {steps[row]} m after point {row + 1}, {dx} m on average")
    if segment is not None and not (math.isfinite(segment) and segment > 0):
        raise ParameterError("--segment", segment, "must be a length > 0 [m]")
    p = smooth(z, dx, car.base)
    if (p.size - 1) * dx < car.initial_length:
        raise ProfileError(f"IRI profile is {(p.size - 1) * dx:.2f} m long after smoothing; the standard needs at least {car.initial_length} m")
    A, B = golden_car_matrices(car)
    ST = scipy.linalg.expm(A * dx / car.speed)
    PR = np.linalg.solve(A, (ST - np.eye(4)) @ B)
    slope = np.diff(p) / dx
    a = int(round(car.initial_length / dx))
    s0 = (p[a] - p[0]) / (a * dx)
    x0 = np.array([s0, 0.0, s0, 0.0])
    C = np.array([[1.0, 0.0, -1.0, 0.0]])
    # RS_i = |Z1 - Z3| after step i: the output of x_{i+1} = ST x_i + PR y'_i read as C ST x_i + C PR y'_i.
    _, rel, _ = scipy.signal.dlsim((ST, PR[:, None], C @ ST, C @ PR[:, None], 1.0), slope[:, None], x0=x0)
    rs = np.abs(rel.ravel())
    result_segments = []
    if segment is not None:
        ends = d[0] + dx * np.arange(1, rs.size + 1)  # distance at the end of each step
        start = d[0]
        while start < ends[-1] - 1e-9:
            sel = (ends > start + 1e-9) & (ends <= start + segment + 1e-9)
            if sel.any():
                result_segments.append({"start_m": float(start), "end_m": float(min(start + segment, ends[-1])), "iri": float(1e3 * rs[sel].mean())})
            start += segment
    return IRIResult(iri=float(1e3 * rs.mean()), length=float(rs.size * dx), segments=result_segments)
