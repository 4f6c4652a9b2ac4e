"""Modal analysis of the linearised vehicle-road model: frequencies, damping, labelled mode shapes.

Each eigenvalue of the mechanical part (the road-height integrator is left out) is labelled by
where its motion lives: the share of the modal kinetic energy in the body (u1), the wheel (u2)
and each beam mode T_k, with the energy-consistent masses m1, m2 and rho b h L / 2. Complex pairs
give a natural frequency and a damping ratio. Real poles (an overdamped "mode", such as wheel hop
with the paper's tyre damping c2 = 62 kN s/m) are reported as real poles with their time constant,
not as a frequency; two real poles whose motion lives in the same coordinate form an overdamped pair, whose
equivalent damping ratio -(l1 + l2) / (2 sqrt(l1 l2)) >= 1 they carry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.optimize import linear_sum_assignment

from wheelhop.model.arguments import checked
from wheelhop.model.linearise import mechanical_part
from wheelhop.model.physics.parameters import Parameters

if TYPE_CHECKING:  # for the type hints only: python-control takes a second to import (scipy.signal, matplotlib)
    import control

# Imaginary parts below this fraction of the modulus are treated as a real pole; moduli below
# this fraction of the largest as a pole at zero.
_REAL = 1e-9
_ZERO = 1e-9


@dataclass(frozen=True)
class Mode:
    """One mode (a complex pair) or one real pole of the linear model.

    Attributes
    ----------
    label : str
        ``"body bounce"``, ``"wheel hop"`` or ``"beam mode k"``.
    eigenvalue : complex
        The eigenvalue (upper half-plane member of a pair) [1/s].
    real : bool
        True for a real pole.
    f_hz : float or None
        Undamped natural frequency |lambda| / 2 pi [Hz]; None for a real pole.
    f_damped_hz : float or None
        Damped frequency Im(lambda) / 2 pi [Hz]; None for a real pole.
    zeta : float or None
        Damping ratio; >= 1 for real poles (the pair's equivalent ratio, or 1 for a lone pole);
        None for a pole at zero (rigid-body motion, e.g. the car in free flight).
    time_constant_s : float or None
        -1 / lambda for a real pole [s]; None for a pole at zero.
    shares : dict
        Kinetic-energy share of each coordinate (u1, u2, T1, ...), summing to 1.
    beam_share : float
        Share of the motion in the beam (sum over T_k).
    shape : dict
        Mode shape over the coordinates, normalised to a largest entry of 1 (real part after
        rotating that entry to the real axis).
    """

    label: str
    eigenvalue: complex
    real: bool
    f_hz: float | None
    f_damped_hz: float | None
    zeta: float | None
    time_constant_s: float | None
    shares: dict[str, float] = field(default_factory=dict)
    beam_share: float = 0.0
    shape: dict[str, float] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return {
            "label": self.label,
            "real": self.real,
            "f_hz": self.f_hz,
            "f_damped_hz": self.f_damped_hz,
            "zeta": self.zeta,
            "time_constant_s": self.time_constant_s,
            "eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag],
            "beam_share": self.beam_share,
            "shares": self.shares,
            "shape": self.shape,
        }


@checked()
def modal_masses(params: Parameters, N: int) -> np.ndarray:
    """Energy-consistent masses of the coordinates [u1, u2, T1..TN] [kg]."""
    v, r = params.vehicle, params.road
    return np.array([v.m1, v.m2] + [r.rho * r.b * r.h * r.L / 2.0] * N)


def _label(index: int) -> str:
    return "body bounce" if index == 0 else "wheel hop" if index == 1 else f"beam mode {index - 1}"


@checked()
def modes(sys: control.StateSpace, params: Parameters) -> list[Mode]:
    """Modes of a linear model from :func:`wheelhop.model.linearise.linearise`, by frequency.

    Labels are assigned one per coordinate (body, wheel, each beam mode) so as to maximise the
    total energy share (``scipy.optimize.linear_sum_assignment``): the low beam modes are close in
    frequency (the foundation stiffness dominates them) and the tyre couples them, so the largest
    share alone would give two modes the same label.

    Parameters
    ----------
    sys : control.StateSpace
        The linear model (its last state, the road height, is left out).
    params : Parameters
        The parameters it was built from (masses for the energy shares).
    """
    A = mechanical_part(sys)
    n = A.shape[0] // 2
    masses = modal_masses(params, n - 2)
    return modes_of(A, list(sys.state_labels[:n]), lambda q: masses * np.abs(q) ** 2, [_label(i) for i in range(n)], slice(2, None))


@checked()
def modes_of(A: np.ndarray, names: list[str], energy: Any, labels: list[str], beam: slice) -> list[Mode]:
    """The modes of a mechanical system x' = A x, x = (coordinates, their rates), by frequency
    (as :func:`modes`): ``names`` and ``labels`` of the coordinates, ``energy(q)`` the kinetic
    energy of each coordinate in the motion q (up to a common factor), ``beam`` the coordinates
    whose shares sum to ``beam_share``."""
    n = A.shape[0] // 2
    values, vectors = np.linalg.eig(A)
    scale = float(np.max(np.abs(values)))
    values = np.where(np.abs(values) <= _ZERO * scale, 0.0, values)
    poles = []  # (eigenvalue, shares, shape) of each complex pair (upper member) and real pole
    for lam, vec in zip(values, vectors.T):
        if lam.imag < -_REAL * abs(lam):
            continue
        q = vec[:n]
        share = energy(q)
        k = int(np.argmax(np.abs(q)))
        shape = (q * np.exp(-1j * np.angle(q[k])) / abs(q[k])).real
        is_real = abs(lam.imag) <= _REAL * abs(lam)
        poles.append((complex(lam.real, 0.0) if is_real else complex(lam), share / share.sum(), shape, is_real))
    # Real poles whose motion lives in the same coordinate form one overdamped mode.
    units: list[list[int]] = []
    for i, (_, shares, _, is_real) in enumerate(poles):
        mate = next((u for u in units if is_real and poles[u[0]][3] and len(u) == 1
                     and int(np.argmax(poles[u[0]][1])) == int(np.argmax(shares))), None)  # fmt: skip
        if mate is None:
            units.append([i])
        else:
            mate.append(i)
    share_matrix = np.array([np.mean([poles[i][1] for i in u], axis=0) for u in units])
    rows, cols = linear_sum_assignment(-share_matrix)
    assigned = {int(r): labels[int(c)] for r, c in zip(rows, cols)}
    out: list[Mode] = []
    for u_index, unit in enumerate(units):
        label = assigned.get(u_index, labels[int(np.argmax(share_matrix[u_index]))])
        pair_zeta = None
        if len(unit) == 2:
            l1, l2 = (poles[i][0].real for i in unit)
            if l1 < 0 and l2 < 0:
                pair_zeta = -(l1 + l2) / (2.0 * math.sqrt(l1 * l2))
        for i in unit:
            lam, shares, shape, is_real = poles[i]
            common = {
                "label": label,
                "shares": {name: float(v) for name, v in zip(names, shares)},
                "beam_share": float(shares[beam].sum()),
                "shape": {name: float(v) for name, v in zip(names, shape)},
            }
            if is_real and abs(lam) <= _ZERO * scale:
                common["label"] = "rigid-body motion"
                out.append(Mode(eigenvalue=complex(0.0, 0.0), real=True, f_hz=None, f_damped_hz=None, zeta=None,
                                time_constant_s=None, **common))  # fmt: skip
            elif is_real:
                out.append(Mode(eigenvalue=lam, real=True, f_hz=None, f_damped_hz=None,
                                zeta=1.0 if pair_zeta is None else pair_zeta,
                                time_constant_s=-1.0 / lam.real, **common))  # fmt: skip
            else:
                wn = abs(lam)
                out.append(Mode(eigenvalue=lam, real=False, f_hz=wn / (2 * math.pi), f_damped_hz=lam.imag / (2 * math.pi),
                                zeta=-lam.real / wn, time_constant_s=None, **common))  # fmt: skip
    return sorted(out, key=lambda m: abs(m.eigenvalue))


@checked()
def format_table(found: list[Mode], state: object, N: int) -> str:
    """The modes as text: label, frequency, damping ratio, time constant, beam share."""
    label = getattr(state, "label", str(state))
    lines = [f"modes of the linear model about the static state ({label}), N = {N}",
             f"{'label':<17} {'f_n Hz':>9} {'zeta':>8} {'tau s':>9} {'beam share':>10}"]  # fmt: skip
    for m in found:
        f = f"{m.f_hz:9.3f}" if m.f_hz is not None else f"{'real':>9}"
        tau = f"{m.time_constant_s:9.5f}" if m.time_constant_s is not None else f"{'':>9}"
        zeta = f"{m.zeta:8.4f}" if m.zeta is not None else f"{'-':>8}"
        lines.append(f"{m.label:<17} {f} {zeta} {tau} {m.beam_share:10.3f}")
    return "\n".join(lines)
