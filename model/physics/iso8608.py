"""ISO 8608 road roughness: the class table, the displacement PSD and seeded random profiles.

G_d(n) = G_d(n0) (n / n0)^-w, with n0 = 0.1 cycles/m and waviness w = 2. Each class A-H is given by
its geometric-mean G_d(n0) (A: 16e-6 m^3, ..., H: 262144e-6 m^3); the class boundaries are half
and twice that value. The standard classifies roads over the band 0.011-2.83 cycles/m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from wheelhop.model.arguments import by, checked, integer_in, real
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import NONNEGATIVE, POSITIVE, Checked, integer, quantity
from wheelhop.model.physics.profile import RoadContext, RoadOption, TabularProfile

_CLASSES: tuple[tuple[str, float], ...] = (
    ("A", 16e-6), ("B", 64e-6), ("C", 256e-6), ("D", 1024e-6),
    ("E", 4096e-6), ("F", 16384e-6), ("G", 65536e-6), ("H", 262144e-6),
)  # fmt: skip

#: The class letters.
CLASSES: tuple[str, ...] = tuple(c for c, _ in _CLASSES)


@checked()
def check_class(road_class: object) -> str:
    """The class letter (upper case) of ``road_class``, or a ParameterError naming the valid ones."""
    key = road_class.upper() if isinstance(road_class, str) else road_class
    if key not in CLASSES:
        raise ParameterError("class", road_class, f"must be one of {', '.join(CLASSES)}")
    return key  # type: ignore[return-value]


@dataclass(frozen=True)
class ISO8608(Checked):
    """The standard's spectrum and the settings of wheelhop's random-road generator.

    Do not mix up the two class values: :meth:`gd_n0` is the geometric mean, :meth:`bounds` the
    boundaries.
    """

    n0: float = quantity(0.1, "cycles/m", "reference spatial frequency")
    waviness: float = quantity(2.0, "-", "exponent of the displacement PSD")
    n_min: float = quantity(0.011, "cycles/m", "lower end of the classification band")
    n_max: float = quantity(2.83, "cycles/m", "upper end of the classification band")
    dx: float = quantity(0.05, "m", "sample spacing of generated profiles")
    lead_in: float = quantity(5.0, "m", "raised-cosine fade-in at the start of generated profiles", NONNEGATIVE)

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.n_min < self.n_max:
            raise ParameterError("band", self.band, "must satisfy 0 < n_min < n_max [cycles/m]")
        if self.n_max > 0.5 / self.dx:
            raise ParameterError("band", self.band, f"n_max must be <= 1/(2 dx) = {0.5 / self.dx} cycles/m")

    @property
    def band(self) -> tuple[float, float]:
        """The classification band (n_min, n_max) [cycles/m]."""
        return (self.n_min, self.n_max)

    @staticmethod
    def classes() -> tuple[str, ...]:
        """The class letters A-H."""
        return CLASSES

    @checked()
    def gd_n0(self, road_class: str) -> float:
        """Geometric-mean G_d(n0) of a class [m^3]."""
        return dict(_CLASSES)[check_class(road_class)]

    @checked()
    def bounds(self, road_class: str) -> tuple[float, float]:
        """Lower and upper class boundary of G_d(n0) [m^3]: half and twice the geometric mean
        (class A has no lower boundary)."""
        mean = self.gd_n0(road_class)
        return (0.0 if check_class(road_class) == "A" else mean / 2.0, 2.0 * mean)

    @checked()
    def psd(self, road_class: str, n: np.ndarray) -> np.ndarray:
        """Displacement PSD G_d(n) [m^3] at spatial frequencies ``n`` [cycles/m] (unbounded band)."""
        return self.gd_n0(road_class) * (np.asarray(n, dtype=float) / self.n0) ** (-self.waviness)


class ISO8608Profile(TabularProfile):
    """A seeded random road of an ISO 8608 class, band-limited as the standard classifies roads.

    Random-phase harmonic superposition on the FFT grid of the profile: harmonics at
    n_i = i / length inside the band, each with amplitude sqrt(2 G_d(n_i) dn) and a uniform random
    phase, so the profile's one-sided PSD is G_d(n) inside the band and zero outside. The first
    ``lead_in`` metres are faded in with a raised cosine so the car leaves its static state smoothly.

    Parameters
    ----------
    road_class : {"A", ..., "H"}
        ISO 8608 class.
    length : float
        Profile length [m].
    seed : int
        Seed of the phases (numpy ``default_rng``), >= 0.
    spec : ISO8608, optional
        Band, sample spacing and lead-in; defaults to the standard's values.
    """

    @checked(road_class=by(check_class, "Z"), length=real(POSITIVE, "m"), seed=integer_in(minimum=0))
    def __init__(self, road_class: str, length: float, seed: int = 0, spec: ISO8608 | None = None) -> None:
        spec = ISO8608() if spec is None else spec
        if not isinstance(spec, ISO8608):
            raise ParameterError("spec", type(spec).__name__, "must be an ISO8608")
        self.road_class = check_class(road_class)
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ParameterError("seed", seed, "must be an integer >= 0")
        self.seed = int(seed)
        self.spec = spec
        if isinstance(length, bool) or not isinstance(length, (int, float)) or not math.isfinite(length) or length <= 0:
            raise ParameterError("profile length", length, "must be a finite number > 0 [m]")
        count = int(math.ceil(length / spec.dx))
        if count < 8:
            raise ParameterError("profile length", length, f"must span at least 8 samples of dx = {spec.dx} m")
        distance = np.arange(count + 1) * spec.dx
        n = np.fft.rfftfreq(count, spec.dx)
        inside = (n >= spec.n_min) & (n <= spec.n_max)
        rng = np.random.default_rng(self.seed)
        phase = rng.uniform(0.0, 2.0 * math.pi, n.size)
        amplitude = np.zeros(n.size)
        dn = 1.0 / (count * spec.dx)
        amplitude[inside] = np.sqrt(2.0 * spec.psd(self.road_class, n[inside]) * dn)
        z = np.fft.irfft(0.5 * count * amplitude * np.exp(1j * phase), count)
        z = np.append(z, z[0])  # the harmonic sum is periodic: close the last interval
        if spec.lead_in > 0.0:
            ramp = np.clip(distance / spec.lead_in, 0.0, 1.0)
            z *= 0.5 * (1.0 - np.cos(math.pi * ramp))
        super().__init__(distance, z, name=f"iso8608-{self.road_class}")

    def describe(self) -> dict[str, object]:
        return {**super().describe(), "class": self.road_class, "seed": self.seed, "band": list(self.spec.band)}

    @classmethod
    def road_options(cls) -> tuple[RoadOption, ...]:
        """``road_class`` (default C) and ``seed`` (default 0); the length is the run's."""
        return (
            RoadOption(
                "road_class", "road_class", {"kind": "choice", "unit": "-", "doc": "ISO 8608 class", "choices": CLASSES}, "C", parse=check_class
            ),
            RoadOption("seed", "seed", integer(0, "seed of the random road").metadata, 0),
        )

    @classmethod
    @checked()
    def from_options(cls, context: RoadContext, **values: Any) -> ISO8608Profile:
        """The class and seed given, over the run's length plus one sample, with the run's ISO 8608
        settings (``context.iso8608``)."""
        spec = context.iso8608 or ISO8608()
        return cls(values.get("road_class", "C"), context.run_length + spec.dx, seed=values.get("seed", 0), spec=spec)

    @classmethod
    @checked()
    def sample_count(cls, context: RoadContext, **values: Any) -> int:
        """The samples over the run's length (see :meth:`from_options`)."""
        spec = context.iso8608 or ISO8608()
        length = context.run_length + spec.dx
        return int(math.ceil(length / spec.dx)) + 1 if math.isfinite(length) else 2**63
