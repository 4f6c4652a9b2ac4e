"""The articulated vehicle: a tractor and a semitrailer joined by a hinge (the fifth wheel), each
body in bounce and pitch on its own axles (SI units).

The tractor's centre of gravity moves by z (down positive) and it pitches by theta (nose down
positive); the semitrailer pitches by theta_t. The hinge is at ``hinge_tractor`` from the
tractor's centre of gravity and at ``hinge_trailer`` from the semitrailer's (forward positive), so
the semitrailer's centre of gravity moves by z_t = z + h_1 theta - h_2 theta_t: three body
coordinates q = (z, theta, theta_t), with the mass matrix diag(M_1, J_1, J_t) + M_t e e^T,
e = (1, h_1, -h_2), and the generalised weight (M_1 + M_t, M_t h_1, -M_t h_2). A tractor axle at
a_i carries the body point z + a_i theta, a semitrailer axle at b_j (from the semitrailer's centre of
gravity) the point z + h_1 theta + (b_j - h_2) theta_t. Everything else (the axles, their tyres,
patches and contact states) is :class:`~wheelhop.model.physics.axles.BodiesOnAxles`'.

One kind, ``"articulated"``, serves the layouts; the axle counts are structural, the vehicle's
:attr:`~Articulated.shape` (tractor axles, semitrailer axles): ``(3, 2)`` is the 1 + 2 + 2 layout
(a steer axle and a drive tandem on the tractor, a tandem on the semitrailer), ``(2, 3)`` the
2 + 3 layout of VBI-2D's example vehicle.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import FINITE, Checked, quantity
from wheelhop.model.physics.axles import AXLE_VALUES, Axle, BodiesOnAxles, _state_names, check_axles
from wheelhop.model.physics.vehicle_kind import ContactPoint

#: The body values, in the order of their entries in the model's ``base``.
ARTICULATED_VALUES = ("tractor_mass", "tractor_pitch_inertia", "trailer_mass", "trailer_pitch_inertia", "hinge_tractor", "hinge_trailer")


@dataclass(frozen=True)
class Articulated(Checked, BodiesOnAxles):
    """A tractor and a semitrailer joined by a hinge (see the module docstring); build one with
    :func:`articulated`.

    Parameters
    ----------
    tractor_mass, trailer_mass : float
        The bodies' sprung masses [kg].
    tractor_pitch_inertia, trailer_pitch_inertia : float
        Their pitch inertias about their centres of gravity [kg m^2].
    hinge_tractor, hinge_trailer : float
        The hinge's position from the tractor's and from the semitrailer's centre of gravity,
        forward positive [m].
    tractor_axles, trailer_axles : tuple of Axle
        Front first, positions from their own body's centre of gravity.
    """

    tractor_mass: float = quantity(4500.0, "kg", "tractor's sprung mass")
    tractor_pitch_inertia: float = quantity(4604.0, "kg m^2", "tractor's pitch inertia about its centre of gravity")
    trailer_mass: float = quantity(31450.0, "kg", "semitrailer's sprung mass")
    trailer_pitch_inertia: float = quantity(16302.0, "kg m^2", "semitrailer's pitch inertia about its centre of gravity")
    hinge_tractor: float = quantity(-2.15, "m", "hinge position from the tractor's centre of gravity, forward positive", FINITE)
    hinge_trailer: float = quantity(6.15, "m", "hinge position from the semitrailer's centre of gravity, forward positive", FINITE)
    tractor_axles: tuple[Axle, ...] = field(default=())
    trailer_axles: tuple[Axle, ...] = field(default=())

    n_tractor: ClassVar[int] = 0
    n_trailer: ClassVar[int] = 0
    body_states: ClassVar[tuple[str, ...]] = ("z", "theta", "theta_trailer")

    def __post_init__(self) -> None:
        super().__post_init__()
        for name, axles, n in (("tractor_axles", self.tractor_axles, self.n_tractor), ("trailer_axles", self.trailer_axles, self.n_trailer)):
            if not isinstance(axles, tuple) or not all(isinstance(a, Axle) for a in axles) or len(axles) != n or n == 0:
                raise ParameterError(name, axles, f"must be {n} Axle for {type(self).__name__} (build one with articulated(...))")
        offsets = self.offsets()
        if any(b <= a for a, b in zip(offsets, offsets[1:])):
            raise ParameterError("trailer_axles", [a.position for a in self.trailer_axles], "must all be behind the tractor's axles")
        check_axles(self, "tractor_axles", self.tractor_axles)
        check_axles(self, "trailer_axles", self.trailer_axles)

    def all_axles(self) -> tuple[Axle, ...]:
        return self.__dict__.get("tractor_axles", ()) + self.__dict__.get("trailer_axles", ())

    @property
    def shape(self) -> tuple[int, ...]:
        """``(tractor axles, semitrailer axles)``."""
        return (self.n_tractor, self.n_trailer)

    @classmethod
    def of_shape(cls, shape: tuple[int, ...]) -> type[Articulated]:
        """The class of a layout (:data:`ARTICULATED_CLASSES`)."""
        if shape not in ARTICULATED_CLASSES:
            raise ParameterError(
                "shapes", shape, f"must be one of the layouts {', '.join(str(k) for k in ARTICULATED_CLASSES)} (tractor, semitrailer axles)"
            )
        return ARTICULATED_CLASSES[shape]

    @classmethod
    def kind_class(cls) -> type[Articulated]:
        return Articulated

    @classmethod
    def bodies(cls, values: dict[str, Any]) -> tuple[list[Any], bool, list[Any], list[list[Any]]]:
        M1, J1, Mt, Jt = (values[n] for n in ARTICULATED_VALUES[:4])
        h1, h2 = values["hinge_tractor"], values["hinge_trailer"]
        e = [1.0, h1, -h2]
        own = [M1, J1, Jt]
        Mq = [(own[k] if k == l else 0.0) + Mt * e[k] * e[l] for k in range(3) for l in range(3)]
        C = [[1.0, values[f"position_{i}"], 0.0 * h1] for i in range(cls.n_tractor)]
        C += [[1.0, h1, values[f"position_{i}"] - h2] for i in range(cls.n_tractor, cls.n_axles)]
        return Mq, False, [M1 + Mt, Mt * h1, -Mt * h2], C

    @classmethod
    def contact_offsets(cls, values: dict[str, Any]) -> list[Any]:
        """A tractor axle runs a_1 - a_i behind the front axle, a semitrailer axle
        a_1 - h_1 + h_2 - b_j."""
        a1, h1, h2 = values["position_0"], values["hinge_tractor"], values["hinge_trailer"]
        tractor = [0.0] + [a1 - values[f"position_{i}"] for i in range(1, cls.n_tractor)]
        return tractor + [a1 - h1 + h2 - values[f"position_{i}"] for i in range(cls.n_tractor, cls.n_axles)]

    def reference_ahead(self) -> float:
        """The front axle's distance ahead of the combination's centre of gravity [m]."""
        Mt = self.trailer_mass
        cg = Mt * (self.hinge_tractor - self.hinge_trailer) / (self.tractor_mass + Mt)
        return self.tractor_axles[0].position - cg


def _articulated_class(nt: int, ns: int) -> type[Articulated]:
    n = nt + ns
    names = tuple(f"tractor axle {i + 1}" for i in range(nt)) + tuple(f"trailer axle {i + 1}" for i in range(ns))
    attrs = {
        "n_tractor": nt, "n_trailer": ns, "n_axles": n,
        "crossing_values": ARTICULATED_VALUES + tuple(f"{v}_{i}" for i in range(n) for v in AXLE_VALUES),
        "crossing_states": _state_names(n, Articulated.body_states),
        "contact_points": tuple(ContactPoint(name, switching=True) for name in names),
        "__doc__": f"A tractor on {nt} axles and a semitrailer on {ns} (:class:`Articulated`).",
        "__module__": __name__,
    }  # fmt: skip
    cls = type(f"Articulated{nt}{ns}", (Articulated,), attrs)
    cls.__qualname__ = cls.__name__
    return cls


#: The layouts, (tractor axles, semitrailer axles) -> class.
Articulated32, Articulated23 = _articulated_class(3, 2), _articulated_class(2, 3)
ARTICULATED_CLASSES: dict[tuple[int, int], type[Articulated]] = {(3, 2): Articulated32, (2, 3): Articulated23}
#: The kind's name in VEHICLES (one for every layout).
ARTICULATED_KINDS: dict[str, type[Articulated]] = {"articulated": Articulated}


@checked()
def articulated(tractor_axles: tuple[Axle, ...], trailer_axles: tuple[Axle, ...], **bodies: float) -> Articulated:
    """The articulated vehicle of the class for its axle counts (``bodies``: the other fields)."""
    layout = (len(tuple(tractor_axles)), len(tuple(trailer_axles)))
    if layout not in ARTICULATED_CLASSES:
        raise ParameterError("axles", layout, f"must be one of the layouts {', '.join(f'{a} + {b}' for a, b in ARTICULATED_CLASSES)}")
    return ARTICULATED_CLASSES[layout](tractor_axles=tuple(tractor_axles), trailer_axles=tuple(trailer_axles), **bodies)
