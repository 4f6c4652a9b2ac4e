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
import types
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked, real
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import NONNEGATIVE, POSITIVE, Checked, Composite, parse_toml, quantity
from wheelhop.model.files import write_text_atomic
from wheelhop.model.physics.pressure import patch_length_squared
from wheelhop.model.physics.vehicle_kind import ContactOutput, ContactPoint, CrossingVehicle, DeckPoint, StaticDeck, VehicleBlock


@dataclass(frozen=True)
class Vehicle(Checked, CrossingVehicle):
    """Quarter-car data: body, wheel, suspension and tyre (Fig. 4 of the paper).

    On a span (the crossing model's ``"quarter-car"``) its tyre rides the deck and the road on it
    with a growing patch, under the structure's pressure and contact laws.
    """

    m1: float = quantity(1500.0, "kg", "sprung (body) mass")
    k1: float = quantity(246_000.0, "N/m", "suspension stiffness")
    c1: float = quantity(1500.0, "N s/m", "suspension damping", NONNEGATIVE)
    m2: float = quantity(500.0, "kg", "unsprung (wheel) mass")
    k2: float = quantity(800_000.0, "N/m", "tyre stiffness")
    c2: float = quantity(62_000.0, "N s/m", "tyre damping", NONNEGATIVE)
    r0: float = quantity(0.45, "m", "unloaded tyre radius")
    bL: float = quantity(0.25, "m", "tyre (load) width")

    crossing_values: ClassVar[tuple[str, ...]] = ("m1", "k1", "c1", "m2", "k2", "c2", "r0")
    crossing_states: ClassVar[tuple[str, ...]] = ("u1", "u2", "du1", "du2")
    contact_points: ClassVar[tuple[ContactPoint, ...]] = (ContactPoint("tyre", switching=True),)

    @classmethod
    @checked()
    def crossing_block(cls, values: dict[str, ca.SX], y: ca.SX, points: list[DeckPoint], g: ca.SX) -> VehicleBlock:
        m1, k1, c1, m2, k2, c2, r0 = (values[n] for n in cls.crossing_values)
        u1, u2, du1, du2 = y[0], y[1], y[2], y[3]
        p = points[0]
        dz = u2 - p.wC - p.rC
        dzd = du2 - p.deck_rate - p.rCd
        R_if = k2 * dz + c2 * dzd
        R = p.s * R_if
        suspension = k1 * (u1 - u2) + c1 * (du1 - du2)
        acc1, acc2 = (m1 * g - suspension) / m1, (m2 * g + suspension - R) / m2
        view = types.SimpleNamespace(Q_if_contact=R_if, dz=dz, par={"k2": k2})
        contact = ContactOutput(R=R, R_if=R_if, psi=p.patch(patch_length_squared(dz, r0)), guard=ca.if_else(p.s > 0.5, R_if, p.law.flight_guard(view)),
                                dz=dz, road_power=-R * p.rCd)  # fmt: skip
        energy = 0.5 * m1 * du1**2 + 0.5 * m2 * du2**2 + 0.5 * k1 * (u1 - u2) ** 2 + 0.5 * p.s * k2 * dz**2 - g * (m1 * u1 + m2 * u2)
        return VehicleBlock(ydot=ca.vertcat(du1, du2, acc1, acc2), contacts=[contact], body=acc1, axle=acc2, energy=energy,
                            dissipation=c1 * (du1 - du2) ** 2 + p.s * c2 * dzd**2)  # fmt: skip

    @classmethod
    @checked()
    def patch_reach(cls, values: dict[str, Any]) -> list[Any]:
        """The tyre radius r0: the patch is never longer than the tyre's diameter."""
        return [values["r0"]]

    @checked()
    def static_loads(self, g: float) -> list[tuple[float, float | None]]:
        W = (self.m1 + self.m2) * g
        return [(W, float(patch_length_squared(W / self.k2, self.r0)))]

    @checked()
    def static_state(self, g: float, deck: list[StaticDeck]) -> np.ndarray:
        u2 = (self.m1 + self.m2) * g / self.k2 + deck[0].w + deck[0].r
        return np.array([u2 + self.m1 * g / self.k1, u2, 0.0, 0.0])

    def natural_frequencies(self) -> list[float]:
        K = np.array([[self.k1, -self.k1], [-self.k1, self.k1 + self.k2]])
        M = np.diag([self.m1, self.m2])
        return sorted(float(math.sqrt(w2) / (2.0 * math.pi)) for w2 in np.linalg.eigvals(np.linalg.solve(M, K)).real)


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

    @checked()
    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the parameters to a TOML file atomically."""
        write_text_atomic(Path(path), self.to_toml())

    @classmethod
    @checked()
    def from_toml(cls, text: str, source: str = "parameter file") -> Parameters:
        """Parse TOML text (``g`` at the top, ``[vehicle]`` and ``[road]``). Missing fields keep
        their defaults; unknown sections and fields are rejected. Files that also hold the
        structure, scenario or control sections are read by
        :meth:`wheelhop.analysis.studies.config.Config.load`."""
        return cls.from_mapping(parse_toml(text, source), source=source)

    @classmethod
    @checked()
    def load(cls, path: str | os.PathLike[str]) -> Parameters:
        """Read parameters from a TOML file."""
        return cls.from_toml(read_text(path), source=str(path))


@checked()
def read_text(path: str | os.PathLike[str]) -> str:
    """The UTF-8 text of a parameter file; an unreadable file is a ParameterError naming it."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ParameterError("parameter file", str(path), f"cannot be read: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ParameterError("parameter file", str(path), "is not a UTF-8 text file") from None


@checked(speed_kmh=real(POSITIVE, "km/h"))
def from_kmh(speed_kmh: float) -> float:
    """Speed in m/s from km/h."""
    return float(speed_kmh) / 3.6


@checked()
def to_kmh(speed: float) -> float:
    """Speed in km/h from m/s, rounded to 12 significant digits so that a speed given in km/h
    comes back as it was given (60, not 60.00000000000001)."""
    return float(f"{float(speed) * 3.6:.12g}")
