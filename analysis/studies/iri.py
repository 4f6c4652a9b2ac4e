"""International Roughness Index (ASTM E1926): the golden quarter car over a measured profile.

The procedure of the standard: smooth the profile with a 250 mm moving average (when it is
sampled more finely), start the car on the profile's average slope over its first 11 m, drive it
at 80 km/h with the exact state-transition matrices of the linear golden car for a profile that is
linear between samples, and accumulate the rectified suspension velocity. The IRI is that
accumulation divided by the distance, in m/km (mm/m).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from wheelhop.model.arguments import SAMPLES, checked
from wheelhop.model.errors import ParameterError, ProfileError, WheelhopWarning
from wheelhop.model.fields import Checked, quantity
from wheelhop.model.physics.roads import check_samples, read_profile_csv

#: The largest sample interval [m] below which the IRI is computed without a warning.
MAX_INTERVAL = 0.3
#: An IRI above this [m/km] is beyond any road: rough unpaved roads reach about 20 m/km.
MAX_PLAUSIBLE_IRI = 50.0


@dataclass(frozen=True)
class GoldenCar(Checked):
    """The IRI reference quarter car of ASTM E1926, per unit sprung mass, and its procedure.

    kt, ks [1/s^2]: tyre and suspension stiffness over sprung mass; mu [-]: unsprung over sprung
    mass; cs [1/s]: suspension damping over sprung mass; iri_speed [m/s] (80 km/h); the profile is
    smoothed by a moving average ``base`` long and the car starts on the average slope of the
    first ``initial_length``.
    """

    kt: float = quantity(653.0, "1/s^2", "tyre stiffness / sprung mass")
    ks: float = quantity(63.3, "1/s^2", "suspension stiffness / sprung mass")
    mu: float = quantity(0.15, "-", "unsprung mass / sprung mass")
    cs: float = quantity(6.0, "1/s", "suspension damping / sprung mass")
    iri_speed: float = quantity(80.0 / 3.6, "m/s", "simulated speed of the golden car (80 km/h)")
    base: float = quantity(0.25, "m", "moving-average base length")
    initial_length: float = quantity(11.0, "m", "length whose average slope starts the car")


@dataclass(frozen=True)
class IRIResult:
    """IRI of a profile [m/km], its length [m] and, on request, per-segment values."""

    iri: float
    length: float
    segments: list[dict[str, float]] = field(default_factory=list)
    position: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)  # [m], end of each step
    rectified_slope: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)  # RS_i [m/m]

    def as_dict(self) -> dict[str, object]:
        return {"iri": self.iri, "length_m": self.length, "segments": self.segments}


@checked()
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


@checked()
def smooth(height: np.ndarray, dx: float, base: float) -> np.ndarray:
    """The standard's moving average over ``base`` [m] (no smoothing when dx >= base)."""
    k = max(1, int(round(base / dx)))
    if k == 1:
        return height
    kernel = np.full(k, 1.0 / k)
    return np.convolve(height, kernel, mode="valid")


@checked(distance=SAMPLES, height=SAMPLES)
def iri(distance: np.ndarray, height: np.ndarray, segment: float | None = None, car: GoldenCar = GoldenCar()) -> IRIResult:
    """IRI of a profile sampled at a constant interval.

    Parameters
    ----------
    distance, height : array
        Distances [m] (constant spacing) and elevations [m].
    segment : float, optional
        Also report the IRI of consecutive segments this long [m] (> 0); None (default): the
        whole profile only.
    car : GoldenCar
        The reference car and the procedure's constants.

    Raises
    ------
    ProfileError
        If the profile is malformed, unevenly spaced or shorter than the initialisation length.
    """
    from scipy.signal import dlsim  # here, not at the top: it takes a second to import, and only this filter needs it

    d, z = check_samples(distance, height, "IRI profile", minimum=2)
    steps = np.diff(d)
    dx = float(np.mean(steps))
    if np.max(np.abs(steps - dx)) > 1e-6 * dx + 1e-9:
        row = int(np.argmax(np.abs(steps - dx)))
        raise ProfileError(f"IRI profile: the sample interval must be constant; it is {steps[row]} m after point {row + 1}, {dx} m on average")
    if segment is not None and not (math.isfinite(segment) and segment > 0):
        raise ParameterError("segment", segment, "must be a length > 0 [m]")
    if dx > MAX_INTERVAL:
        warnings.warn(
            f"IRI profile: samples {dx:g} m apart, more than {MAX_INTERVAL} m; they resolve only waves longer than {2 * dx:g} m, "
            f"while the golden car responds to waves from about 1.3 m (its wheel hop at 80 km/h is a 2 m wave): the IRI "
            f"comes out low",
            WheelhopWarning, stacklevel=2,
        )  # fmt: skip
    p = smooth(z, dx, car.base)
    if (p.size - 1) * dx < car.initial_length:
        raise ProfileError(f"IRI profile is {(p.size - 1) * dx:.2f} m long after smoothing; the standard needs at least {car.initial_length} m")
    A, B = golden_car_matrices(car)
    ST = scipy.linalg.expm(A * dx / car.iri_speed)
    PR = np.linalg.solve(A, (ST - np.eye(4)) @ B)
    slope = np.diff(p) / dx
    a = int(round(car.initial_length / dx))
    s0 = (p[a] - p[0]) / (a * dx)
    x0 = np.array([s0, 0.0, s0, 0.0])
    C = np.array([[1.0, 0.0, -1.0, 0.0]])
    # RS_i = |Z1 - Z3| after step i: the output of x_{i+1} = ST x_i + PR y'_i read as C ST x_i + C PR y'_i.
    _, rel, _ = dlsim((ST, PR[:, None], C @ ST, C @ PR[:, None], 1.0), slope[:, None], x0=x0)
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
    position = d[0] + dx * np.arange(1, rs.size + 1)
    value = float(1e3 * rs.mean())
    if value > MAX_PLAUSIBLE_IRI:
        warnings.warn(
            f"IRI = {value:.0f} m/km is beyond any road (rough unpaved roads reach about 20 m/km): are the heights in "
            f"millimetres? The profile's heights must be in metres",
            WheelhopWarning, stacklevel=2,
        )  # fmt: skip
    return IRIResult(iri=value, length=float(rs.size * dx), segments=result_segments, position=position, rectified_slope=rs)


@checked()
def iri_of_file(path: str, segment: float | None = None, car: GoldenCar = GoldenCar()) -> IRIResult:
    """IRI of a ``distance_m,height_m`` CSV profile (``segment`` and ``car`` as in :func:`iri`)."""
    return iri(*read_profile_csv(path), segment=segment, car=car)


@checked()
def format_result(result: IRIResult) -> str:
    """The IRI and the segments as text."""
    lines = [f"IRI = {result.iri:.4f} m/km over {result.length:.2f} m"]
    for s in result.segments:
        lines.append(f"  {s['start_m']:10.2f} - {s['end_m']:10.2f} m: {s['iri']:.4f} m/km")
    return "\n".join(lines)
