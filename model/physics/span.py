"""A simply supported span: the bridge (or the paper's road beam) of the crossing model.

The span is an Euler-Bernoulli beam of length L, bending stiffness EI and mass per length mu,
simply supported at both ends, optionally on a Kelvin foundation (kS, cS per unit length), with
structural damping given as modal damping ratios zeta_k (one for every mode, or one per mode) and
Rayleigh coefficients
(a mu + b EI): mode k = 1..N, phi_k(x) = sin(k pi x / L), obeys

    T_k'' + (2 zeta_k omega_k + a + b omega_b,k^2 + cS / mu) T_k' + omega_k^2 T_k = 2 F_k / (mu L),

    omega_k^2 = (EI (k pi / L)^4 + kS) / mu,   omega_b,k^2 = EI (k pi / L)^4 / mu,

with F_k = integral of the load times phi_k [N]. Deflections are measured from the span's
dead-load position (its own weight is not a load of the crossing model).

Examples
--------
>>> from wheelhop.model.physics.span import Span
>>> span = Span.from_section(E=2.87e9, I=2.9, mu=2303.0, L=25.0)
>>> round(span.frequency_hz(1), 3)
4.778
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import NONNEGATIVE, Checked, quantity
from wheelhop.model.physics.parameters import Road


@dataclass(frozen=True)
class Span(Checked):
    """A simply supported beam: geometry, stiffness, mass, foundation and damping (SI units).

    Parameters
    ----------
    L : float
        Span length [m].
    EI : float
        Bending stiffness [N m^2].
    mu : float
        Mass per unit length [kg/m].
    kS, cS : float
        Kelvin foundation per unit length [N/m^2, N s/m^2] (0 for a bridge).
    zeta : float
        Modal damping ratio of every mode [-] not in ``zetas``.
    zetas : tuple of float
        Modal damping ratios of the first modes, k = 1..len(zetas) [-] (measured ones, say).
    rayleigh_a, rayleigh_b : float
        Rayleigh damping c = a mu + b EI d^4/dx^4: modal damping 2 zeta_k omega_k = a + b omega_k^2
        [1/s, s].
    load_factor : float
        Factor on the contact load carried into the beam [-]: 1 is physical; the paper's reading,
        which divides the load by the tyre width b_L rather than the beam width b, is b / b_L
        (:meth:`from_road`).
    """

    L: float = quantity(25.0, "m", "span length")
    EI: float = quantity(2.87e9 * 2.9, "N m^2", "bending stiffness")
    mu: float = quantity(2303.0, "kg/m", "mass per unit length")
    kS: float = quantity(0.0, "N/m^2", "foundation stiffness per unit length", NONNEGATIVE)
    cS: float = quantity(0.0, "N s/m^2", "foundation damping per unit length", NONNEGATIVE)
    zeta: float = quantity(0.0, "-", "modal damping ratio of every mode not in zetas", NONNEGATIVE, upper=1.0)
    zetas: tuple[float, ...] = ()
    rayleigh_a: float = quantity(0.0, "1/s", "Rayleigh damping, mass-proportional coefficient", NONNEGATIVE)
    rayleigh_b: float = quantity(0.0, "s", "Rayleigh damping, stiffness-proportional coefficient", NONNEGATIVE)
    load_factor: float = quantity(1.0, "-", "factor on the contact load carried into the beam (1: physical)")

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.zetas, tuple):
            raise ParameterError("zetas", self.zetas, "must be a tuple of damping ratios")
        for k, z in enumerate(self.zetas, 1):
            if isinstance(z, bool) or not isinstance(z, (int, float)) or not (math.isfinite(z) and 0.0 <= z <= 1.0):
                raise ParameterError(f"zetas[{k}]", z, "must be a damping ratio from 0 to 1")

    @checked()
    def damping_ratios(self, N: int) -> np.ndarray:
        """Each of the N modes' damping ratio [-]: ``zetas`` for the first ones, ``zeta`` beyond."""
        ratios = np.full(N, self.zeta)
        given = min(N, len(self.zetas))
        ratios[:given] = self.zetas[:given]
        return ratios

    @classmethod
    @checked()
    def from_section(cls, E: float, I: float, mu: float, L: float, **others: float) -> Span:  # noqa: E741 - the symbol
        """A span from Young's modulus E [Pa], second moment of area I [m^4], mass per length mu
        [kg/m] and length L [m]."""
        for name, value in (("E", E), ("I", I)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise ParameterError(name, value, "must be > 0")
        return cls(L=L, EI=float(E) * float(I), mu=mu, **others)

    @classmethod
    @checked()
    def from_road(cls, road: Road, load_width: float | None = None) -> Span:
        """The paper's road beam as a span: EI = E b h^3/12, mu = rho b h, the foundation per unit
        area times b, and the load divided by ``load_width`` [m] instead of b (the paper's b_L:
        ``load_factor = b / load_width``; None: b)."""
        b = road.b
        factor = 1.0 if load_width is None else b / load_width
        return cls(L=road.L, EI=road.E * road.I, mu=road.rho * b * road.h, kS=road.kS * b, cS=road.cS * b, load_factor=factor)

    # -- modes --------------------------------------------------------------------------------------

    @checked()
    def wavenumbers(self, N: int) -> np.ndarray:
        """k pi / L for k = 1..N [1/m]."""
        return np.arange(1, N + 1) * math.pi / self.L

    @checked()
    def bending_frequencies(self, N: int) -> np.ndarray:
        """omega_b,k = (k pi / L)^2 sqrt(EI / mu) for k = 1..N [rad/s] (the bare span)."""
        return self.wavenumbers(N) ** 2 * math.sqrt(self.EI / self.mu)

    @checked()
    def frequencies(self, N: int) -> np.ndarray:
        """omega_k = sqrt((EI (k pi / L)^4 + kS) / mu), k = 1..N [rad/s] (undamped, with the foundation)."""
        return np.sqrt((self.EI * self.wavenumbers(N) ** 4 + self.kS) / self.mu)

    @checked()
    def frequency_hz(self, k: int) -> float:
        """Undamped frequency of mode k [Hz]."""
        return float(self.frequencies(k)[k - 1] / (2.0 * math.pi))

    @checked()
    def modal_damping(self, N: int) -> np.ndarray:
        """The coefficient of T_k' in the modal equations [1/s]:
        2 zeta_k omega_k + a + b omega_b,k^2 + cS / mu."""
        return (
            2.0 * self.damping_ratios(N) * self.frequencies(N)
            + self.rayleigh_a
            + self.rayleigh_b * self.bending_frequencies(N) ** 2
            + self.cS / self.mu
        )

    @property
    def modal_mass(self) -> float:
        """mu L / 2 [kg], the modal mass of every mode sin(k pi x / L)."""
        return 0.5 * self.mu * self.L

    # -- moving loads -------------------------------------------------------------------------------

    @checked()
    def critical_parameter(self, V: float | np.ndarray) -> np.ndarray | float:
        """alpha = V L / (pi sqrt(EI / mu)) = (pi V / L) / omega_b,1 [-] (Frýba's speed parameter;
        1 at the critical speed)."""
        alpha = np.asarray(V, dtype=float) / self.critical_speed()
        return alpha if alpha.ndim else float(alpha)

    def critical_speed(self) -> float:
        """The speed at which alpha = 1, pi sqrt(EI/mu) / L [m/s]."""
        return math.pi * math.sqrt(self.EI / self.mu) / self.L

    @checked()
    def static_midspan(self, P: float) -> float:
        """P L^3 / (48 EI) [m]: the bare span's mid-span deflection under P [N] at mid-span (all
        modes, no foundation)."""
        return P * self.L**3 / (48.0 * self.EI)
