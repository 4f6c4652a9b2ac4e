"""The built-in vehicles with axles, by name, with their sources (SI units).

- ``half-car``: the paper's quarter car (section 4: m2, k1, c1, k2, c2, r0, bL) at each of two
  axles 1.35 m ahead of and behind the centre of gravity, body mass 2 m1 = 3000 kg and pitch
  inertia M a b = 5467.5 kg m^2: the classic decoupled half car (Gillespie, *Fundamentals of
  Vehicle Dynamics*, 1992, ch. 5: with J = M a b the front and rear behave as two quarter cars).
- ``truck-2``: the two-axle rigid truck of the issue's example file (body 16 200 kg, 93 457 kg m^2,
  front axle 3.5 m ahead of the centre of gravity: 700 kg, 400 kN/m, 10 kN s/m, 1750 kN/m,
  3 kN s/m), the rear axle with the values of the tractor's rear axle of VBI-2D's example vehicles
  (D. Cantero, VBI-2D, github.com/DanielCanteroNTNU/VBI-2D, ``Vehicle_2A3``: 1100 kg, 1000 kN/m,
  3500 kN/m) 2.0 m behind the centre of gravity (a 5.5 m wheelbase: assumed).
- ``tractor-semitrailer``: composed from VBI-2D's example articulated vehicle (``Vehicle_2A3``:
  the bodies 4500 and 31 450 kg, 4604 and 16 302 kg m^2, the hinge 2.15 m behind the tractor's
  centre of gravity and 6.15 m ahead of the semitrailer's, damping 1 kN s/m and 10 kN s/m) in the
  1 + 2 + 2 layout: the steer axle 0.5 m ahead (VBI-2D's front axle: 700 kg, 400 kN/m, 1750 kN/m),
  a drive tandem 1.3 m apart centred 2.5 m behind (each with VBI-2D's tractor rear axle values,
  1100 kg, 1000 kN/m, 3500 kN/m), the semitrailer tandem at 1.8 and 2.9 m behind its centre of
  gravity (VBI-2D's first two semitrailer axles: 750 kg, 750 kN/m, 3500 kN/m).
- ``truck-3``: composed, not a published vehicle: ``truck-2``'s body and front axle with a rear
  tandem of two axles 1.3 m apart centred 2.0 m behind the centre of gravity, each with the
  semitrailer axle values of VBI-2D's example (750 kg, 750 kN/m, 3500 kN/m), damping as
  ``truck-2``'s, and the body 22 000 kg, 120 000 kg m^2 (assumed).

Tyre radius and width are the paper's (0.45 m, 0.25 m) throughout.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.articulated import Articulated, articulated
from wheelhop.model.physics.axles import Axle, AxleVehicle, axle_vehicle
from wheelhop.model.registry import Registry

#: The built-in vehicles with axles by name: each a function giving the vehicle.
AXLE_LIBRARY: Registry[Callable[[], AxleVehicle | Articulated]] = Registry("built-in vehicle", "vehicle")


@AXLE_LIBRARY.register("half-car")
def half_car() -> AxleVehicle:
    """The paper's quarter car at each axle of a decoupled half car (see the module docstring)."""
    a = b = 1.35
    M = 3000.0
    return axle_vehicle(mass=M, pitch_inertia=M * a * b, axles=(Axle(position=a), Axle(position=-b)))


def _truck_front() -> Axle:
    return Axle(position=3.5, mass=700.0, k_suspension=400e3, c_suspension=10e3, k_tyre=1750e3, c_tyre=3e3)


@AXLE_LIBRARY.register("truck-2")
def truck_2() -> AxleVehicle:
    """A two-axle rigid truck (see the module docstring)."""
    rear = Axle(position=-2.0, mass=1100.0, k_suspension=1000e3, c_suspension=10e3, k_tyre=3500e3, c_tyre=3e3)
    return axle_vehicle(mass=16200.0, pitch_inertia=93457.0, axles=(_truck_front(), rear))


@AXLE_LIBRARY.register("truck-3")
def truck_3() -> AxleVehicle:
    """A three-axle rigid truck with a rear tandem (composed: see the module docstring)."""
    tandem = tuple(Axle(position=p, mass=750.0, k_suspension=750e3, c_suspension=10e3, k_tyre=3500e3, c_tyre=3e3) for p in (-1.35, -2.65))
    return axle_vehicle(mass=22000.0, pitch_inertia=120000.0, axles=(_truck_front(), *tandem))


@AXLE_LIBRARY.register("tractor-semitrailer")
def tractor_semitrailer() -> Articulated:
    """A tractor-semitrailer, 1 + 2 + 2 axles (composed: see the module docstring)."""
    steer = Axle(position=0.5, mass=700.0, k_suspension=400e3, c_suspension=1e3, k_tyre=1750e3, c_tyre=1e4)
    drive = tuple(Axle(position=p, mass=1100.0, k_suspension=1000e3, c_suspension=1e3, k_tyre=3500e3, c_tyre=1e4) for p in (-1.85, -3.15))
    trailer = tuple(Axle(position=p, mass=750.0, k_suspension=750e3, c_suspension=1e3, k_tyre=3500e3, c_tyre=1e4) for p in (-1.8, -2.9))
    return articulated((steer, *drive), trailer, tractor_mass=4500.0, tractor_pitch_inertia=4604.0, trailer_mass=31450.0,
                       trailer_pitch_inertia=16302.0, hinge_tractor=-2.15, hinge_trailer=6.15)  # fmt: skip


@checked()
def built_in(name: str) -> AxleVehicle | Articulated:
    """The built-in vehicle of that name (:data:`AXLE_LIBRARY`)."""
    return AXLE_LIBRARY[name]()


def _fields(cls: type, values: dict[str, Any], source: str) -> dict[str, Any]:
    names = {f.name for f in dataclasses.fields(cls)}
    for key in values:
        if key not in names:
            raise ParameterError(f"{source} {key}", None, f"is not a field (fields: {', '.join(sorted(names))})")
    return values


@checked()
def axles_from_table(values: dict[str, Any], source: str = "vehicle table") -> AxleVehicle:
    """A vehicle with axles from a ``[[vehicles]]`` table of ``kind = "axles"`` (its kind already
    taken out): ``mass``, ``pitch_inertia`` and a list ``axles`` of :class:`Axle` tables, front
    first (``[[vehicles.axles]]``)."""
    values = dict(values)
    axles = _axle_tables(values.pop("axles", None), source, "axles")
    body = _fields(AxleVehicle, values, source)
    return _named(axle_vehicle, {**body, "axles": axles}, source)


def _axle_tables(tables: Any, source: str, name: str) -> tuple[Axle, ...]:
    if not isinstance(tables, list) or not tables or not all(isinstance(t, dict) for t in tables):
        raise ParameterError(f"{source} {name}", tables, f"must be one [[vehicles.{name}]] table per axle, front first")
    return tuple(_named(Axle, _fields(Axle, t, f"{source}: {name}[{i}]"), f"{source}: {name}[{i}]") for i, t in enumerate(tables))


@checked()
def articulated_from_table(values: dict[str, Any], source: str = "vehicle table") -> Articulated:
    """A tractor-semitrailer from a ``[[vehicles]]`` table of ``kind = "articulated"``: the
    bodies' fields of :class:`~wheelhop.model.physics.articulated.Articulated` and the lists
    ``tractor_axles`` and ``trailer_axles`` (``[[vehicles.tractor_axles]]``, ...), front first."""
    values = dict(values)
    tractor = _axle_tables(values.pop("tractor_axles", None), source, "tractor_axles")
    trailer = _axle_tables(values.pop("trailer_axles", None), source, "trailer_axles")
    body = _fields(Articulated, values, source)
    return _named(articulated, {"tractor_axles": tractor, "trailer_axles": trailer, **body}, source)


def _named(build: Callable[..., Any], values: dict[str, Any], source: str) -> Any:
    """``build(**values)``, its ParameterError naming the table it came from."""
    try:
        return build(**values)
    except ParameterError as exc:
        raise ParameterError(exc.field if exc.field.startswith(source) else f"{source} {exc.field}", exc.value, exc.rule) from None


def _built_in_table(name: str) -> Callable[[dict[str, Any], str], AxleVehicle | Articulated]:
    def read(values: dict[str, Any], source: str = "vehicle table") -> AxleVehicle | Articulated:
        if values:
            raise ParameterError(
                f"{source} {next(iter(values))}", None, f'is not a field: {name} is a built-in vehicle (give kind = "axles" to set its values)'
            )
        return built_in(name)

    return read


#: The ``[[vehicles]]`` tables read here rather than as one kind's fields, by their ``kind``:
#: ``"axles"`` (:func:`axles_from_table`), ``"articulated"`` (:func:`articulated_from_table`) and
#: the built-in names.
VEHICLE_TABLES: Registry[Callable[[dict[str, Any], str], AxleVehicle | Articulated]] = Registry("vehicle table", "kind")
VEHICLE_TABLES.add("axles", axles_from_table)
VEHICLE_TABLES.add("articulated", articulated_from_table)
for _name in AXLE_LIBRARY:
    VEHICLE_TABLES.add(_name, _built_in_table(_name))
del _name
