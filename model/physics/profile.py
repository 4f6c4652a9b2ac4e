"""The road profile's protocol: height over distance (positive **up**) as a CasADi expression,
its kinks and extent, and the options a registered road is built from; and the tabular profile
(measured samples, from CSV) that random roads build on.

The shapes and the registry :data:`~wheelhop.model.physics.roads.ROADS` are in
:mod:`wheelhop.model.physics.roads`.
"""

from __future__ import annotations

import csv
import dataclasses
import enum
import functools
import hashlib
import math
import os
import re
import warnings
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from wheelhop.model.arguments import SAMPLES, checked
from wheelhop.model.errors import ParameterError, ProfileError, WheelhopWarning
from wheelhop.model.fields import Checked, check_value, checked_fields
from wheelhop.model.native import interruptible


class Source(enum.Enum):
    """What an unset road option defaults to (see :class:`RoadContext`)."""

    BUMP_LENGTH = "the scenario's bump length L_E"
    BUMP_HEIGHT = "the scenario's bump height h_E"
    BUMP_START = "the distance V t0 to the scenario's bump"
    RUN_LENGTH = "the distance the run drives"


@dataclass(frozen=True)
class RoadContext:
    """The values unset road options default to: the scenario's bump and the run's length [m],
    and any run-wide settings a road reads (``iso8608``: an ISO 8608 spectrum, or None)."""

    bump_length: float
    bump_height: float
    bump_start: float
    run_length: float
    iso8608: Any = None

    def value(self, source: Source) -> float:
        return {Source.BUMP_LENGTH: self.bump_length, Source.BUMP_HEIGHT: self.bump_height,
                Source.BUMP_START: self.bump_start, Source.RUN_LENGTH: self.run_length}[source]  # fmt: skip


@dataclass(frozen=True)
class RoadOption:
    """One option of a registered road.

    Parameters
    ----------
    name : str
        The option's name (a :class:`~wheelhop.analysis.studies.roads.RoadSpec` keyword).
    field : str
        The constructor argument it sets.
    meta : mapping
        The checked field's metadata (kind, unit, doc, rule, label).
    default : object
        The value when unset (``dataclasses.MISSING``: required, unless ``source`` is given).
    source : Source, optional
        Where an unset value comes from instead.
    parse : callable, optional
        Checks and converts a value (default: the metadata's rule, :func:`check_value`).
    """

    name: str
    field: str
    meta: Mapping[str, Any]
    default: Any = dataclasses.field(default_factory=lambda: dataclasses.MISSING)
    source: Source | None = None
    parse: Callable[[Any], Any] | None = None

    @property
    def required(self) -> bool:
        return self.default is dataclasses.MISSING and self.source is None

    def check(self, value: Any) -> Any:
        """``value`` checked and converted."""
        return self.parse(value) if self.parse is not None else check_value(self.meta.get("label") or self.name, value, dict(self.meta))

    def resolve(self, context: RoadContext) -> Any:
        """The value of the option left unset."""
        return context.value(self.source) if self.source is not None else self.default


@checked()
def road_option(base: Any, option: str | None = None, source: Source | None = None) -> Any:
    """A checked field (from :func:`~wheelhop.model.fields.quantity` or its kin) that is also a road
    option named ``option`` (default: the field's name), defaulting to ``source`` when unset."""
    return dataclasses.field(default=base.default, metadata={**base.metadata, "option": option, "source": source})


def _identifier(name: str) -> str:
    """A CasADi-valid Function name derived from a profile name."""
    return "road_" + "_".join(part for part in re.split(r"[^0-9A-Za-z]+", name) if part)


class RoadProfile(ABC):
    """A road surface height over distance (positive up).

    A profile is a shape with numeric parameters ``theta`` (e.g. a bump's length, height and
    start). The shape is fixed by :attr:`key`; the parameters enter the CasADi expression as a
    symbol, so one compiled simulator serves every bump height or position.
    """

    #: Short name used by the CLI and in results.
    name: str = "profile"

    @abstractmethod
    def symbolic(self, xi: ca.SX, theta: ca.SX) -> ca.SX:
        """Height [m] at distance ``xi`` [m] for parameters ``theta``, as a CasADi expression."""

    @property
    def theta(self) -> np.ndarray:
        """Numeric values of the shape's parameters (may be empty)."""
        return np.zeros(0)

    @property
    def key(self) -> str:
        """What fixes the shape of the expression (not its parameter values)."""
        return type(self).__name__

    @property
    def kinks(self) -> tuple[float, ...]:
        """Distances [m] where the slope or curvature jumps; integration restarts there."""
        return ()

    @property
    def extent(self) -> float:
        """Distance [m] the profile covers from xi = 0 (``inf`` if unbounded)."""
        return math.inf

    @checked()
    def expression(self, xi: ca.SX) -> ca.SX:
        """Height [m] at distance ``xi`` [m] with this profile's parameter values."""
        return self.symbolic(xi, ca.DM(self.theta))

    @functools.cached_property
    def function(self) -> ca.Function:
        """``(height, slope) = function(xi)`` [m, -]."""
        xi = ca.SX.sym("xi")
        height = self.expression(xi)
        return ca.Function(_identifier(self.name), [xi], [height, ca.jacobian(height, xi)], ["xi"], ["height", "slope"])

    @checked()
    def height_at(self, xi: float | np.ndarray) -> np.ndarray:
        """Height [m] at distances ``xi`` [m]."""
        return self._evaluate(xi)[0]

    @checked()
    def slope_at(self, xi: float | np.ndarray) -> np.ndarray:
        """Exact slope d(height)/d(xi) [-] at distances ``xi`` [m]."""
        return self._evaluate(xi)[1]

    def _evaluate(self, xi: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        xi = np.asarray(xi, dtype=float)
        h, s = self.function(xi.reshape(1, -1))
        return np.array(h).reshape(xi.shape), np.array(s).reshape(xi.shape)

    @checked()
    def check_covers(self, distance: float) -> None:
        """Raise :class:`ProfileError` if the profile ends before ``distance`` [m]."""
        if self.extent < distance * (1.0 - 1e-12):
            raise ProfileError(
                f"road profile '{self.name}' covers {self.extent:.3f} m but the run needs {distance:.3f} m "
                "(speed x tmax); shorten tmax, lower the speed or supply a longer profile"
            )

    def describe(self) -> dict[str, object]:
        """The profile's name and defining values, for reports."""
        return {"road": self.name}

    @classmethod
    def road_options(cls) -> tuple[RoadOption, ...]:
        """The options the road is built from: for a dataclass, its checked fields (see the
        module docstring); none otherwise."""
        if not dataclasses.is_dataclass(cls):
            return ()
        return tuple(RoadOption(f.metadata.get("option") or f.name, f.name, f.metadata, f.default, f.metadata.get("source"))
                     for f in checked_fields(cls) if f.init)  # fmt: skip

    @classmethod
    @checked()
    def from_options(cls, context: RoadContext, **values: Any) -> RoadProfile:
        """The road with the options ``values`` (already checked), the unset ones from their
        defaults or ``context``."""
        return cls(**{o.field: values[o.name] if o.name in values else o.resolve(context) for o in cls.road_options()})

    @classmethod
    @checked()
    def sample_count(cls, context: RoadContext, **values: Any) -> int:
        """The samples :meth:`from_options` would store, counted without building the road (a
        size budget reads it first); 0 for a road given by a formula."""
        return 0


class _ShapeProfile(Checked, RoadProfile):
    """A profile given by a formula; its checked dataclass fields are its parameters ``theta``."""

    @property
    def theta(self) -> np.ndarray:
        return np.array([getattr(self, f.name) for f in dataclasses.fields(self) if f.init], dtype=float)  # type: ignore[arg-type]

    def symbolic(self, xi: ca.SX, theta: ca.SX) -> ca.SX:
        names = [f.name for f in dataclasses.fields(self) if f.init]  # type: ignore[arg-type]
        return self._shape(xi, **{name: theta[i] for i, name in enumerate(names)})

    @abstractmethod
    def _shape(self, xi: ca.SX, **values: ca.SX) -> ca.SX:
        """Height at ``xi`` from the named parameter symbols."""

    def describe(self) -> dict[str, object]:
        return {"road": self.name, **{f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.init}}  # type: ignore[arg-type]


@checked()
def check_samples(distance: np.ndarray, height: np.ndarray, name: str, minimum: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Validate profile samples: matching sizes, at least ``minimum`` points, finite values and
    strictly increasing distance. Returns them as float arrays."""
    d = np.asarray(distance, dtype=float).ravel()
    z = np.asarray(height, dtype=float).ravel()
    if d.size != z.size:
        raise ProfileError(f"profile '{name}': {d.size} distances but {z.size} heights")
    if d.size < minimum:
        raise ProfileError(f"profile '{name}' has {d.size} points; at least {minimum} are needed")
    bad = ~np.isfinite(d) | ~np.isfinite(z)
    if bad.any():
        row = int(np.argmax(bad))
        raise ProfileError(f"profile '{name}': point {row + 1} is not a finite number (distance {d[row]}, height {z[row]})")
    steps = np.diff(d)
    if np.any(steps <= 0.0):
        row = int(np.argmax(steps <= 0.0))
        raise ProfileError(f"profile '{name}': distance must increase strictly, but point {row + 2} ({d[row + 1]} m) follows {d[row]} m")
    return d, z


@checked()
def read_profile_csv(path: str | os.PathLike[str]) -> tuple[np.ndarray, np.ndarray]:
    """Distances and heights [m] from a ``distance_m,height_m`` CSV file (header required)."""
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise ProfileError(f"cannot read profile {path}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ProfileError(f"profile {path} is not a UTF-8 text file") from None
    rows = [r for r in rows if r and any(cell.strip() for cell in r)]
    if not rows:
        raise ProfileError(f"profile {path} is empty")
    header = [c.strip().lower() for c in rows[0]]
    if header[:2] != ["distance_m", "height_m"]:
        raise ProfileError(f"profile {path}: the header must be 'distance_m,height_m', got '{','.join(rows[0])}'")
    if len(header) > 2:
        warnings.warn(f"profile {path}: columns after distance_m,height_m are ignored: {','.join(rows[0][2:])}", WheelhopWarning, stacklevel=2)
    values = []
    for number, row in enumerate(rows[1:], start=2):
        try:
            values.append((float(row[0]), float(row[1])))
        except (ValueError, IndexError):
            raise ProfileError(f"profile {path}, line {number}: expected two numbers, got '{','.join(row)}'") from None
    data = np.array(values, dtype=float).reshape(-1, 2)
    return data[:, 0], data[:, 1]


class TabularProfile(RoadProfile):
    """A profile given as samples, interpolated by a C^2 cubic spline (not-a-knot).

    The spline is CasADi's ``bspline`` interpolant, so its derivative is exact. Distances are
    shifted so the car starts at the first sample.

    Parameters
    ----------
    distance : array
        Strictly increasing distances [m], at least 4 of them.
    height : array
        Heights [m], positive up.
    name : str
        Name shown in results.
    """

    @checked(distance=SAMPLES, height=SAMPLES)
    def __init__(self, distance: np.ndarray, height: np.ndarray, name: str = "tabular") -> None:
        d, z = check_samples(distance, height, name)
        self.distance = d - d[0]
        self.samples = z
        self.name = name
        self._spline = interruptible(ca.interpolant, _identifier(name) + "_spline", "bspline", [self.distance], self.samples)

    def symbolic(self, xi: ca.SX, theta: ca.SX) -> ca.SX:
        return self._spline(xi)

    @property
    def key(self) -> str:
        digest = hashlib.sha1(self.distance.tobytes() + self.samples.tobytes()).hexdigest()[:16]
        return f"TabularProfile:{digest}"

    @property
    def extent(self) -> float:
        return float(self.distance[-1])

    def describe(self) -> dict[str, object]:
        return {"road": self.name, "points": int(self.distance.size), "extent": self.extent}

    @classmethod
    @checked()
    def from_csv(cls, path: str | os.PathLike[str]) -> TabularProfile:
        """Read a ``distance_m,height_m`` CSV file (header required, metres)."""
        distance, height = read_profile_csv(path)
        return cls(distance, height, name=Path(path).stem)

    @classmethod
    def road_options(cls) -> tuple[RoadOption, ...]:
        """``profile``: the CSV file (required)."""
        return (RoadOption("profile", "path", {"kind": "path", "unit": "-", "doc": "a distance_m,height_m CSV file"}, parse=_path),)

    @classmethod
    @checked()
    def from_options(cls, context: RoadContext, **values: Any) -> TabularProfile:
        return cls.from_csv(Path(values["profile"]))

    @classmethod
    @checked()
    def sample_count(cls, context: RoadContext, **values: Any) -> int:
        """The file's lines (0 if it cannot be read: reading it names the fault)."""
        try:
            with open(values["profile"], "rb") as fh:
                return sum(block.count(b"\n") for block in iter(lambda: fh.read(1 << 20), b""))
        except (OSError, KeyError, TypeError):
            return 0


def _path(value: Any) -> str:
    if not isinstance(value, (str, os.PathLike)) or not str(value):
        raise ParameterError("profile", value, "must be the path of a CSV file")
    return str(value)


@checked()
def symbolic_road_input(profile: RoadProfile, t: ca.SX, V: ca.SX, theta: ca.SX) -> tuple[ca.SX, ca.SX]:
    """r_C and dr_C/dt as expressions of symbolic time, speed and profile parameters."""
    xi = ca.SX.sym("xi")
    th = ca.SX.sym("theta", theta.numel())
    height = profile.symbolic(xi, th)
    shape = ca.Function("road_shape", [xi, th], [height, ca.jacobian(height, xi)])
    h, slope = shape(V * t, theta)
    return -h, -V * slope
