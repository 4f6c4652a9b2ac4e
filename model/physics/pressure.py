"""Contact-patch geometry: the patch length of Eq. (1) and the four pressure laws of section 2.2.

With the coordinate xi measured from the patch centre, the load integral of Eq. (22) becomes

    I_k = (-1)^(k+1) * integral_{-dC/2}^{dC/2} U(xi) cos((2k-1) pi xi / L) dxi,

so every law has a closed form. wheelhop uses the ratio

    I_k / I_0 = (-1)^(k+1) R(beta_k^2),   beta_k = (2k-1) pi dC / (2 L),

whose shape function R is even in beta, equals 1 at beta = 0 (a point load) and, written in beta^2,
is smooth. Writing it in ``dC^2 = 4 (2 r0 dz - dz^2)`` avoids the infinite derivative of
``dC = 2 sqrt(r0^2 - (r0 - dz)^2)`` at ``dz = 0``: the model never takes that square root.

The functions here accept CasADi symbols (SX or MX) as well as numbers.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.registry import Registry

Symbolic = ca.SX | ca.MX | ca.DM | float

# Below these values of beta^2 the closed forms are replaced by Taylor polynomials in beta^2.
# The polynomials are exact to < 1e-14 there; they keep derivatives finite at beta = 0 and avoid
# the cancellation of the parabola's closed form.
_SINC_SERIES_BELOW = 1e-4
_PARABOLA_SERIES_BELOW = 1e-2


@checked()
def patch_length_squared(dz: Symbolic, r0: Symbolic) -> Symbolic:
    """Square of the patch length, ``dC^2 = 4 max(0, 2 r0 dz - dz^2)`` [m^2] (Eq. 1 squared).

    Zero while the tyre is not compressed (``dz <= 0``).
    """
    return 4.0 * ca.fmax(2.0 * r0 * dz - dz * dz, 0.0)


@checked()
def patch_length(dz: float | np.ndarray, r0: float) -> np.ndarray:
    """Patch length ``dC = 2 sqrt(r0^2 - (r0 - dz)^2)`` [m] of Eq. (1), zero for ``dz <= 0``.

    Parameters
    ----------
    dz : float or array
        Tyre deflection [m]; must not exceed the diameter ``2 r0``.
    r0 : float
        Unloaded tyre radius [m].
    """
    dz = np.asarray(dz, dtype=float)
    if np.any(dz > 2.0 * r0):
        raise ParameterError("dz", float(np.max(dz)), f"tyre deflection must be <= 2 r0 = {2 * r0} m")
    return 2.0 * np.sqrt(np.maximum(2.0 * r0 * dz - dz * dz, 0.0))


def _sinc_of_square(x2: Symbolic) -> Symbolic:
    """sin(x)/x as a function of x^2 >= 0, smooth at 0."""
    series = 1.0 - x2 / 6.0 + x2**2 / 120.0 - x2**3 / 5040.0
    x = ca.sqrt(ca.fmax(x2, _SINC_SERIES_BELOW))
    return ca.if_else(x2 < _SINC_SERIES_BELOW, series, ca.sin(x) / x)


def _ratio_uniform(b2: Symbolic) -> Symbolic:
    return _sinc_of_square(b2)


def _ratio_parabola(b2: Symbolic) -> Symbolic:
    # 3 (sin b - b cos b) / b^3
    series = 1.0 - b2 / 10.0 + b2**2 / 280.0 - b2**3 / 15120.0
    b = ca.sqrt(ca.fmax(b2, _PARABOLA_SERIES_BELOW))
    closed = 3.0 * (ca.sin(b) - b * ca.cos(b)) / (b * b * b)
    return ca.if_else(b2 < _PARABOLA_SERIES_BELOW, series, closed)


def _ratio_cosine(b2: Symbolic) -> Symbolic:
    # pi^2 cos b / (pi^2 - 4 b^2), written as pi^2 sinc(pi/2 - b) / (2 (pi + 2 b)) to lift the
    # removable singularity at b = pi/2.
    a = 4.0 / math.pi**2
    c = (1.0, a - 0.5, a * a - a / 2.0 + 1.0 / 24.0, a**3 - a * a / 2.0 + a / 24.0 - 1.0 / 720.0)
    series = c[0] + b2 * (c[1] + b2 * (c[2] + b2 * c[3]))
    b = ca.sqrt(ca.fmax(b2, _SINC_SERIES_BELOW))
    delta = math.pi / 2.0 - b
    closed = math.pi**2 * _sinc_of_square(delta * delta) / (2.0 * (math.pi + 2.0 * b))
    return ca.if_else(b2 < _SINC_SERIES_BELOW, series, closed)


def _ratio_cosine2(b2: Symbolic) -> Symbolic:
    # sinc(b) pi^2 / (pi^2 - b^2); beyond b = pi/2 written as pi^2 sinc(pi - b) / (b (pi + b)) to lift
    # the removable singularity at b = pi.
    near = _sinc_of_square(b2) * math.pi**2 / (math.pi**2 - b2)
    b = ca.sqrt(ca.fmax(b2, (math.pi / 2.0) ** 2))
    far = math.pi**2 * _sinc_of_square((math.pi - b) ** 2) / (b * (math.pi + b))
    return ca.if_else(b2 < (math.pi / 2.0) ** 2, near, far)


def _cos(z: Symbolic) -> Symbolic:
    return ca.cos(z) if isinstance(z, (ca.SX, ca.MX)) else np.cos(z)


def _shape_uniform(xi: np.ndarray, dC: float) -> np.ndarray:
    return 0.0 * xi + 1.0


def _shape_parabola(xi: np.ndarray, dC: float) -> np.ndarray:
    return 1.0 - (2.0 * xi / dC) ** 2


def _shape_cosine(xi: np.ndarray, dC: float) -> np.ndarray:
    return _cos(math.pi * xi / dC)


def _shape_cosine2(xi: np.ndarray, dC: float) -> np.ndarray:
    return _cos(math.pi * xi / dC) ** 2


@dataclass(frozen=True)
class PressureLaw:
    """One pressure distribution U over the contact patch (section 2.2, Fig. 3).

    Attributes
    ----------
    name : str
        ``"uniform"``, ``"parabola"``, ``"cosine"`` or ``"cosine2"``.
    i0_factor : float
        I_0 / d_C: 1, 2/3, 2/pi and 1/2 (Eq. 6).
    """

    name: str
    i0_factor: float
    _ratio: Callable[[Symbolic], Symbolic]
    _shape: Callable[[np.ndarray, float], np.ndarray]

    def shape(self, xi: np.ndarray, dC: float) -> np.ndarray:
        """Dimensionless pressure shape U at ``xi`` [m] from the patch centre, ``|xi| <= dC/2``
        (numbers, arrays or CasADi symbols)."""
        return self._shape(xi if isinstance(xi, (ca.SX, ca.MX)) else np.asarray(xi, dtype=float), dC)

    def shape_ratio(self, beta2: Symbolic) -> Symbolic:
        """R(beta^2), with I_k / I_0 = (-1)^(k+1) R(beta_k^2); R(0) = 1."""
        return self._ratio(beta2)

    def I0(self, dC: float | np.ndarray) -> np.ndarray:
        """I_0 = integral of U over the patch [m] (Eq. 6)."""
        return self.i0_factor * np.asarray(dC, dtype=float)

    def Ik(self, k: int, dC: float | np.ndarray, L: float) -> np.ndarray:
        """Closed-form I_k of Eq. (22) [m] for beam mode ``k >= 1`` and a beam of length ``L``."""
        dC = np.asarray(dC, dtype=float)
        return self.I0(dC) * _numeric_load_ratio(self.name, k, dC * dC, L)


#: The pressure laws by name (law instances).
PRESSURE_LAWS: Registry[PressureLaw] = Registry("pressure law", "pressure_law")
for _law in (
    PressureLaw("uniform", 1.0, _ratio_uniform, _shape_uniform),
    PressureLaw("parabola", 2.0 / 3.0, _ratio_parabola, _shape_parabola),
    PressureLaw("cosine", 2.0 / math.pi, _ratio_cosine, _shape_cosine),
    PressureLaw("cosine2", 0.5, _ratio_cosine2, _shape_cosine2),
):
    PRESSURE_LAWS.add(_law.name, _law)
del _law


@checked()
def pressure_law(name: str | PressureLaw) -> PressureLaw:
    """The :class:`PressureLaw` called ``name`` in :data:`PRESSURE_LAWS` (a law object is returned
    as it is)."""
    return name if isinstance(name, PressureLaw) else PRESSURE_LAWS[name]


@checked()
def load_ratio(law: PressureLaw, k: int, dC2: Symbolic, L: Symbolic) -> Symbolic:
    """I_k / I_0 for beam mode ``k >= 1`` as a function of the squared patch length ``dC2``."""
    sign = 1.0 if k % 2 == 1 else -1.0
    return sign * law.shape_ratio(((2 * k - 1) * math.pi / 2.0) ** 2 * dC2 / (L * L))


def _numeric_load_ratio(name: str, k: int, dC2: np.ndarray, L: float) -> np.ndarray:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ParameterError("k", k, "beam mode index must be an integer >= 1")
    flat = ca.DM(np.atleast_1d(np.asarray(dC2, dtype=float)).ravel())
    return np.array(load_ratio(PRESSURE_LAWS[name], int(k), flat, L)).reshape(np.shape(dC2))
