"""Physical parameters of the vehicle and the road: frozen dataclasses in SI units.

The defaults are the data of section 4 of the paper (Table 1's case), with the beam density
``rho = 2400 kg/m^3`` that the paper omits. Foundation coefficients ``kS`` and ``cS`` are per unit
area of foundation (N/m^3 and N s/m^3); the paper prints their units as N/m^2 and N s/m.

Only physical values live here. What is driven (road profile, speed, horizon, output step) is a
:class:`~wheelhop.model.scenario.Scenario`; what fixes the shape of the symbolic model (number of
beam modes, pressure law, load width) is a :class:`~wheelhop.model.physics.equations.Structure`.

Examples
--------
>>> from wheelhop.model import Parameters
>>> p = Parameters().with_values(m1=1200.0)
>>> p.vehicle.m1, p.get("k2")
(1200.0, 800000.0)
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import NONNEGATIVE, Checked, Composite, parse_toml, quantity
from wheelhop.model.files import write_text_atomic


@dataclass(frozen=True)
class Vehicle(Checked):
    """Quarter-car data: body, wheel, suspension and tyre (Fig. 4 of the paper)."""

    m1: float = quantity(1500.0, "kg", "sprung (body) mass")
    k1: float = quantity(246_000.0, "N/m", "suspension stiffness")
    c1: float = quantity(1500.0, "N s/m", "suspension damping", NONNEGATIVE)
    m2: float = quantity(500.0, "kg", "unsprung (wheel) mass")
    k2: float = quantity(800_000.0, "N/m", "tyre stiffness")
    c2: float = quantity(62_000.0, "N s/m", "tyre damping", NONNEGATIVE)
    r0: float = quantity(0.45, "m", "unloaded tyre radius")
    bL: float = quantity(0.25, "m", "tyre (load) width")


@dataclass(frozen=True)
class Road(Checked):
    """Road beam on a Kelvin visco-elastic foundation (simply supported at both ends)."""

    E: float = quantity(1.6e9, "Pa", "Young's modulus of the beam")
    L: float = quantity(20.0, "m", "beam length")
    b: float = quantity(0.45, "m", "beam width")
    h: float = quantity(0.50, "m", "beam height")
    rho: float = quantity(2400.0, "kg/m^3", "beam density (not given in the paper)")
    kS: float = quantity(48e6, "N/m^3", "foundation stiffness per unit area", NONNEGATIVE)
    cS: float = quantity(30_000.0, "N s/m^3", "foundation damping per unit area", NONNEGATIVE)

    @property
    def I(self) -> float:  # noqa: E743 - the paper's symbol
        """Second moment of area of the beam cross-section, b h^3 / 12 [m^4]."""
        return self.b * self.h**3 / 12.0


@dataclass(frozen=True)
class Parameters(Composite):
    """The physical parameters of the vehicle-road system.

    Parameters
    ----------
    vehicle : Vehicle
        The quarter car.
    road : Road
        The road beam and its foundation.
    g : float
        Gravitational acceleration [m/s^2].

    Notes
    -----
    Beyond each field's own rule, two cross-checks hold: the static tyre deflection
    (m1 + m2) g / k2 is smaller than the tyre radius r0, and the static patch length (Eq. 35) is
    shorter than the beam.
    """

    vehicle: Vehicle = field(default_factory=Vehicle)
    road: Road = field(default_factory=Road)
    g: float = quantity(9.81, "m/s^2", "gravitational acceleration")

    def __post_init__(self) -> None:
        super().__post_init__()
        for name, cls in (("vehicle", Vehicle), ("road", Road)):
            if not isinstance(getattr(self, name), cls):
                raise ParameterError(name, type(getattr(self, name)).__name__, f"must be a {cls.__name__}")
        v = self.vehicle
        dz0 = self.static_deflection
        if not dz0 < v.r0:
            raise ParameterError("(m1+m2)g/k2", dz0, f"static tyre deflection must be < r0 = {v.r0} m")
        dc0 = 2.0 * math.sqrt(v.r0**2 - (v.r0 - dz0) ** 2)
        if not dc0 < self.road.L:
            raise ParameterError("dC0", dc0, f"static patch length must be < L = {self.road.L} m")

    @property
    def static_deflection(self) -> float:
        """Static tyre deflection (m1 + m2) g / k2 [m]."""
        v = self.vehicle
        return (v.m1 + v.m2) * self.g / v.k2

    @property
    def static_load(self) -> float:
        """Static tyre force (m1 + m2) g [N]."""
        return (self.vehicle.m1 + self.vehicle.m2) * self.g

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the parameters to a TOML file atomically."""
        write_text_atomic(Path(path), self.to_toml())

    @classmethod
    def from_toml(cls, text: str, source: str = "parameter file") -> Parameters:
        """Parse TOML text (``g`` at the top, ``[vehicle]`` and ``[road]``). Missing fields keep
        their defaults; unknown sections and fields are rejected. Files that also hold the
        structure, scenario or control sections are read by
        :meth:`wheelhop.analysis.studies.config.Config.load`."""
        return cls.from_mapping(parse_toml(text, source), source=source)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Parameters:
        """Read parameters from a TOML file."""
        return cls.from_toml(read_text(path), source=str(path))


def read_text(path: str | os.PathLike[str]) -> str:
    """The UTF-8 text of a parameter file; an unreadable file is a ParameterError naming it."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ParameterError("parameter file", str(path), f"cannot be read: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ParameterError("parameter file", str(path), "is not a UTF-8 text file") from None


def from_kmh(speed_kmh: float) -> float:
    """Speed in m/s from km/h."""
    return float(speed_kmh) / 3.6


def to_kmh(speed: float) -> float:
    """Speed in km/h from m/s, rounded to 12 significant digits so that a speed given in km/h
    comes back as it was given (60, not 60.00000000000001)."""
    return float(f"{float(speed) * 3.6:.12g}")
