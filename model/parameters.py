"""Physical and run parameters of the vehicle-road model.

Every physical constant of wheelhop lives in this module. The defaults are the data of section 4 of
the paper (Table 1's case), with the beam density ``rho = 2400 kg/m^3`` that the paper omits.
Foundation coefficients ``kS`` and ``cS`` are per unit area of foundation (N/m^3 and N s/m^3); the
paper prints their units as N/m^2 and N s/m.

All values are SI. Parameters are frozen dataclasses, checked on construction; a broken rule raises
:class:`~wheelhop.model.errors.ParameterError` naming the field, its value and the rule.

Examples
--------
>>> from wheelhop.model.parameters import Parameters
>>> p = Parameters().with_values(m1=1200.0, N=8)
>>> p.vehicle.m1, p.run.N
(1200.0, 8)
"""

from __future__ import annotations

import dataclasses
import math
import os
import tomllib
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wheelhop.model.atomic import write_text_atomic
from wheelhop.model.errors import ParameterError

#: Pressure-distribution laws over the contact patch (section 2.2 of the paper).
PRESSURE_LAWS = ("uniform", "parabola", "cosine", "cosine2")
#: Width that divides the contact load in the beam equation: the paper's b_L, or the beam width b.
LOAD_WIDTH_FORMS = ("paper", "consistent")

_POSITIVE = "positive"
_NONNEGATIVE = "nonnegative"


def _quantity(default: float, unit: str, doc: str, rule: str = _POSITIVE) -> Any:
    return field(default=default, metadata={"unit": unit, "doc": doc, "rule": rule})


def _check_number(name: str, value: Any, rule: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, value, "must be a real number")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(name, value, "must be finite")
    if rule == _POSITIVE and not value > 0.0:
        raise ParameterError(name, value, "must be > 0")
    if rule == _NONNEGATIVE and not value >= 0.0:
        raise ParameterError(name, value, "must be >= 0")
    return value


class _Group:
    """Shared checks of the parameter groups: every float field is checked by its metadata rule."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            if "rule" in f.metadata:
                checked = _check_number(f.name, getattr(self, f.name), f.metadata["rule"])
                object.__setattr__(self, f.name, checked)


@dataclass(frozen=True)
class Vehicle(_Group):
    """Quarter-car data: body, wheel, suspension and tyre (Fig. 4 of the paper)."""

    m1: float = _quantity(1500.0, "kg", "sprung (body) mass")
    k1: float = _quantity(246_000.0, "N/m", "suspension stiffness")
    c1: float = _quantity(1500.0, "N s/m", "suspension damping", _NONNEGATIVE)
    m2: float = _quantity(500.0, "kg", "unsprung (wheel) mass")
    k2: float = _quantity(800_000.0, "N/m", "tyre stiffness")
    c2: float = _quantity(62_000.0, "N s/m", "tyre damping", _NONNEGATIVE)
    r0: float = _quantity(0.45, "m", "unloaded tyre radius")
    bL: float = _quantity(0.25, "m", "tyre (load) width")


@dataclass(frozen=True)
class Road(_Group):
    """Road beam on a Kelvin visco-elastic foundation (simply supported at both ends)."""

    E: float = _quantity(1.6e9, "Pa", "Young's modulus of the beam")
    L: float = _quantity(20.0, "m", "beam length")
    b: float = _quantity(0.45, "m", "beam width")
    h: float = _quantity(0.50, "m", "beam height")
    rho: float = _quantity(2400.0, "kg/m^3", "beam density (not given in the paper)")
    kS: float = _quantity(48e6, "N/m^3", "foundation stiffness per unit area")
    cS: float = _quantity(30_000.0, "N s/m^3", "foundation damping per unit area", _NONNEGATIVE)

    @property
    def I(self) -> float:  # noqa: E743 - the paper's symbol
        """Second moment of area of the beam cross-section, b h^3 / 12 [m^4]."""
        return self.b * self.h**3 / 12.0


@dataclass(frozen=True)
class Bump(_Group):
    """The paper's parabolic bump (Fig. 6): length, height and the time the wheel reaches it."""

    LE: float = _quantity(0.80, "m", "bump length along the road")
    hE: float = _quantity(0.15, "m", "bump height")
    t0: float = _quantity(0.5, "s", "time at which the wheel enters the bump", _NONNEGATIVE)


@dataclass(frozen=True)
class Run:
    """Run settings: horizon, speed, output step and the model's structural choices."""

    tmax: float = _quantity(5.0, "s", "end of the simulated window [0, tmax]")
    V: float = _quantity(15.0 / 3.6, "m/s", "vehicle speed (15 km/h)")
    dt: float = _quantity(1e-3, "s", "output step")
    N: int = field(default=5, metadata={"unit": "-", "doc": "number of beam modes (0: rigid road)"})
    law: str = field(default="uniform", metadata={"unit": "-", "doc": "pressure law over the patch"})
    load_width: str = field(
        default="paper", metadata={"unit": "-", "doc": "width dividing the beam load: paper (bL) or consistent (b)"}
    )

    def __post_init__(self) -> None:
        for name in ("tmax", "V", "dt"):
            object.__setattr__(self, name, _check_number(name, getattr(self, name), _POSITIVE))
        check_structure(self.N, self.law, self.load_width)
        if self.dt > self.tmax:
            raise ParameterError("dt", self.dt, f"must be <= tmax = {self.tmax}")


def check_structure(N: Any, law: Any, load_width: Any) -> None:
    """The rules on the model's structure: N >= 0 beam modes, a known pressure law and load width."""
    if isinstance(N, bool) or not isinstance(N, int) or N < 0:
        raise ParameterError("N", N, "must be an integer >= 0 (0 means a rigid road)")
    if law not in PRESSURE_LAWS:
        raise ParameterError("law", law, f"must be one of {', '.join(PRESSURE_LAWS)}")
    if load_width not in LOAD_WIDTH_FORMS:
        raise ParameterError("load_width", load_width, f"must be one of {', '.join(LOAD_WIDTH_FORMS)}")


_GROUPS: dict[str, type] = {"vehicle": Vehicle, "road": Road, "bump": Bump, "run": Run}


@dataclass(frozen=True)
class Parameters:
    """All parameters of a wheelhop run.

    Parameters
    ----------
    vehicle, road, bump, run : Vehicle, Road, Bump, Run
        The parameter groups.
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
    bump: Bump = field(default_factory=Bump)
    run: Run = field(default_factory=Run)
    g: float = _quantity(9.81, "m/s^2", "gravitational acceleration")

    def __post_init__(self) -> None:
        object.__setattr__(self, "g", _check_number("g", self.g, _POSITIVE))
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

    # -- access by name -------------------------------------------------------------------------

    @staticmethod
    def names() -> list[str]:
        """Every field name that :meth:`with_values` accepts, in file order."""
        out = ["g"]
        for cls in _GROUPS.values():
            out.extend(f.name for f in dataclasses.fields(cls))
        return out

    def _group_of(self, name: str) -> str | None:
        for group, cls in _GROUPS.items():
            if name in {f.name for f in dataclasses.fields(cls)}:
                return group
        if name == "g":
            return None
        raise ParameterError(name, None, f"unknown parameter; valid names are {', '.join(self.names())}")

    def get(self, name: str) -> Any:
        """Value of the field called ``name`` (e.g. ``"k2"``)."""
        group = self._group_of(name)
        return self.g if group is None else getattr(getattr(self, group), name)

    def with_values(self, **values: Any) -> Parameters:
        """Return a copy with the named fields replaced, e.g. ``p.with_values(m1=1200.0)``.

        Raises
        ------
        ParameterError
            For an unknown name (the message lists the valid ones) or a value that breaks a rule.
        """
        changes: dict[str, dict[str, Any]] = {}
        top: dict[str, Any] = {}
        for name, value in values.items():
            group = self._group_of(name)
            if group is None:
                top[name] = value
            else:
                changes.setdefault(group, {})[name] = value
        groups = {g: dataclasses.replace(getattr(self, g), **kv) for g, kv in changes.items()}
        return dataclasses.replace(self, **groups, **top)

    def with_assignments(self, assignments: Iterable[str]) -> Parameters:
        """Apply ``NAME=VALUE`` strings, as given to the CLI's ``--set``.

        Values are converted to the field's type: ``N`` to int, ``law`` and ``load_width`` stay
        strings, everything else to float.
        """
        values: dict[str, Any] = {}
        for item in assignments:
            name, sep, text = item.partition("=")
            name = name.strip()
            if not sep or not name:
                raise ParameterError("--set", item, "must have the form NAME=VALUE")
            values[name] = _parse_value(self, name, text.strip())
        return self.with_values(**values)

    # -- serialisation ----------------------------------------------------------------------------

    def as_dict(self) -> dict[str, Any]:
        """Flat ``{name: value}`` of every field, in file order."""
        return {name: self.get(name) for name in self.names()}

    def to_toml(self) -> str:
        """TOML text that :meth:`from_toml` reads back to an equal object."""
        lines = [f"g = {_toml_value(self.g)}"]
        for group in _GROUPS:
            lines.append("")
            lines.append(f"[{group}]")
            obj = getattr(self, group)
            for f in dataclasses.fields(obj):
                unit = f.metadata.get("unit", "-")
                lines.append(f"{f.name} = {_toml_value(getattr(obj, f.name))}  # [{unit}] {f.metadata.get('doc', '')}")
        return "\n".join(lines) + "\n"

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the parameters to a TOML file atomically."""
        write_text_atomic(Path(path), self.to_toml())

    @classmethod
    def from_toml(cls, text: str) -> Parameters:
        """Parse TOML text. Missing fields keep their defaults; unknown ones are rejected."""
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ParameterError("parameter file", text[:40], f"is not valid TOML: {exc}") from None
        values: dict[str, Any] = {}
        for key, item in data.items():
            if isinstance(item, dict):
                if key not in _GROUPS:
                    raise ParameterError(f"[{key}]", None, f"unknown section; valid sections are {', '.join(_GROUPS)}")
                valid = {f.name for f in dataclasses.fields(_GROUPS[key])}
                for name, value in item.items():
                    if name not in valid:
                        raise ParameterError(f"{key}.{name}", value, f"unknown field; valid fields are {', '.join(sorted(valid))}")
                    values[name] = value
            else:
                values[key] = item
        return cls().with_values(**{k: _coerce(k, v) for k, v in values.items()})

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Parameters:
        """Read parameters from a TOML file."""
        try:
            text = Path(path).read_text(encoding="utf-8")
        except OSError as exc:
            raise ParameterError("--params", str(path), f"cannot be read: {exc.strerror}") from None
        return cls.from_toml(text)


def _field_type(name: str) -> str:
    if name == "N":
        return "int"
    if name in ("law", "load_width"):
        return "str"
    return "float"


def _coerce(name: str, value: Any) -> Any:
    """Accept TOML integers for float fields (``m1 = 1500``)."""
    if _field_type(name) == "float" and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def _parse_value(params: Parameters, name: str, text: str) -> Any:
    params._group_of(name)  # reject unknown names before parsing the value
    kind = _field_type(name)
    if kind == "str":
        return text
    try:
        return int(text) if kind == "int" else float(text)
    except ValueError:
        raise ParameterError(name, text, f"must be {'an integer' if kind == 'int' else 'a number'}") from None


def _toml_value(value: Any) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, float):
        return repr(value)
    return str(value)


_ISO8608_CLASSES: tuple[tuple[str, float], ...] = (
    ("A", 16e-6), ("B", 64e-6), ("C", 256e-6), ("D", 1024e-6),
    ("E", 4096e-6), ("F", 16384e-6), ("G", 65536e-6), ("H", 262144e-6),
)  # fmt: skip


@dataclass(frozen=True)
class ISO8608:
    """ISO 8608 road-roughness classes and the settings of wheelhop's random-road generator.

    G_d(n) = G_d(n0) (n / n0)^-waviness, with n0 = 0.1 cycles/m and waviness 2. Each class is
    given by its geometric-mean G_d(n0) (A: 16e-6 m^3, ..., H: 262144e-6 m^3); the class boundaries
    are half and twice that value. Do not mix the two up: :meth:`gd_n0` is the mean,
    :meth:`bounds` the boundaries.
    """

    n0: float = 0.1  # [cycles/m] reference spatial frequency
    waviness: float = 2.0  # [-]
    band: tuple[float, float] = (0.011, 2.83)  # [cycles/m] the standard's classification band
    dx: float = 0.05  # [m] sample spacing of generated profiles
    lead_in: float = 5.0  # [m] raised-cosine fade-in at the start of generated profiles

    def __post_init__(self) -> None:
        for name in ("n0", "waviness", "dx"):
            _check_number(name, getattr(self, name), _POSITIVE)
        _check_number("lead_in", self.lead_in, _NONNEGATIVE)
        lo, hi = self.band
        if not 0.0 < lo < hi:
            raise ParameterError("band", self.band, "must satisfy 0 < n_min < n_max [cycles/m]")
        if hi > 0.5 / self.dx:
            raise ParameterError("band", self.band, f"n_max must be <= 1/(2 dx) = {0.5 / self.dx} cycles/m")

    @staticmethod
    def classes() -> tuple[str, ...]:
        """The class letters A-H."""
        return tuple(c for c, _ in _ISO8608_CLASSES)

    def gd_n0(self, road_class: str) -> float:
        """Geometric-mean G_d(n0) of a class [m^3]."""
        table = dict(_ISO8608_CLASSES)
        key = str(road_class).upper()
        if key not in table:
            raise ParameterError("class", road_class, f"must be one of {', '.join(table)}")
        return table[key]

    def bounds(self, road_class: str) -> tuple[float, float]:
        """Lower and upper class boundary of G_d(n0) [m^3]: half and twice the geometric mean
        (class A has no lower boundary)."""
        mean = self.gd_n0(road_class)
        return (0.0 if str(road_class).upper() == "A" else mean / 2.0, 2.0 * mean)


@dataclass(frozen=True)
class ProfileDefaults(_Group):
    """Default shapes of the road profiles the CLI builds when their options are not given.

    Bumps, steps and potholes take their length, height and start from :class:`Bump`.
    """

    sine_amplitude: float = _quantity(0.01, "m", "amplitude of the sine road")
    sine_wavelength: float = _quantity(5.0, "m", "wavelength of the sine road")
    pothole_edge: float = _quantity(0.05, "m", "length of a pothole's sloped edges")


def from_kmh(speed_kmh: float) -> float:
    """Speed in m/s from km/h."""
    return float(speed_kmh) / 3.6


def to_kmh(speed: float) -> float:
    """Speed in km/h from m/s."""
    return float(speed) * 3.6


@dataclass(frozen=True)
class GoldenCar(_Group):
    """The IRI reference quarter car of ASTM E1926, per unit sprung mass, and its procedure.

    kt, ks [1/s^2]: tyre and suspension stiffness over sprung mass; mu [-]: unsprung over sprung
    mass; cs [1/s]: suspension damping over sprung mass; speed [m/s] (80 km/h); the profile is
    smoothed by a moving average ``base`` long and the car starts on the average slope of the
    first ``initial_length``.
    """

    kt: float = _quantity(653.0, "1/s^2", "tyre stiffness / sprung mass")
    ks: float = _quantity(63.3, "1/s^2", "suspension stiffness / sprung mass")
    mu: float = _quantity(0.15, "-", "unsprung mass / sprung mass")
    cs: float = _quantity(6.0, "1/s", "suspension damping / sprung mass")
    speed: float = _quantity(80.0 / 3.6, "m/s", "simulated speed (80 km/h)")
    base: float = _quantity(0.25, "m", "moving-average base length")
    initial_length: float = _quantity(11.0, "m", "length whose average slope starts the car")


@dataclass(frozen=True)
class ControlLimits(_Group):
    """Limits of the active suspension: actuator force, suspension travel and tyre force.

    The actuator force u acts between body and wheel in parallel with k1 and c1.
    """

    u_max: float = _quantity(5000.0, "N", "largest |actuator force|")
    travel_max: float = _quantity(0.10, "m", "largest |suspension travel| from the static state")
    Q_min: float = _quantity(500.0, "N", "smallest tyre force that counts as keeping the wheel on the road", _NONNEGATIVE)


@dataclass(frozen=True)
class ControlWeights(_Group):
    """Weights of the control objective J = integral(acc^2 + w_u u^2 + w_Q (Q - Q0)^2) dt
    + w_T (E(x_end) - E(x0)) (E the mechanical energy of wheelhop.model.energy)."""

    w_u: float = _quantity(1e-8, "(m/s^2)^2/N^2", "weight of the actuator force", _NONNEGATIVE)
    w_Q: float = _quantity(1e-9, "(m/s^2)^2/N^2", "weight of the tyre-load variation", _NONNEGATIVE)
    w_T: float = _quantity(0.1, "(m/s^2)^2 s/J", "weight of the energy left at the end of the horizon", _NONNEGATIVE)


@dataclass(frozen=True)
class ControllerSettings(_Group):
    """Settings of the preview OCP, the MPC and the baseline controllers."""

    ocp_dt: float = _quantity(0.005, "s", "interval of the full-preview OCP")
    ocp_lead: float = _quantity(0.5, "s", "time before the bump at which the OCP horizon starts")
    ocp_horizon: float = _quantity(1.5, "s", "length of the OCP horizon")
    sample_time: float = _quantity(0.01, "s", "sample time of the discrete controllers (LQR, preview LQR, MPC)")
    mpc_horizon: float = _quantity(0.5, "s", "prediction horizon of the MPC")
    preview: float = _quantity(0.5, "s", "road preview of the preview LQR")
    skyhook_zeta: float = _quantity(0.7, "-", "skyhook damping ratio on the body mode, c_sky = 2 zeta sqrt(k1 m1)")
    contact_smoothing: float = _quantity(20.0, "N", "final smoothing width of the contact force in the hybrid OCP")
