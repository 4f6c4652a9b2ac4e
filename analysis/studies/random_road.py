"""Random roads (ISO 8608): response spectra, RMS values by a Lyapunov solve, the probability of
losing contact, and Monte Carlo runs of the hybrid simulator to check them.

For waviness w = 2 the road's vertical velocity is white inside the band: its one-sided PSD in
time is S_v = (2 pi n0)^2 G_d(n0) V [(m/s)^2/Hz] for n_min V <= f <= n_max V. For the Lyapunov
solve the band is made rational: white noise through a Butterworth low-pass of order 6 whose
equivalent noise bandwidth is the band's upper limit (corner n_max V / 1.0115), and a first-order
high-pass on the road height at (pi / 2) n_min V, which gives the band-limited height variance.
The exact band-limited integral of |H|^2 G is reported beside it. (A second-order low-pass
overstates the tyre-force RMS by 6 % at 60 km/h: with c2 = 62 kN s/m the tyre force follows the
road velocity, so it weighs the filter's tail.)
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg
from scipy.special import ndtr

from wheelhop.analysis.studies.frequency import frequency_response
from wheelhop.analysis.studies.progress import progress
from wheelhop.model.arguments import FREQUENCIES, check, checked, integer_in
from wheelhop.model.errors import WheelhopWarning
from wheelhop.model.linearise import OUTPUTS, linearise
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.iso8608 import ISO8608, ISO8608Profile, check_class
from wheelhop.model.physics.parameters import Parameters, to_kmh
from wheelhop.model.scenario import SPEED, Scenario
from wheelhop.model.solvers.base import Solver
from wheelhop.model.solvers.simulate import simulate

if TYPE_CHECKING:  # for the type hints only: python-control takes a second to import (scipy.signal, matplotlib)
    import control

#: Order of the Butterworth low-pass that ends the road band in the Lyapunov solve.
LOWPASS_ORDER = 6


def _butterworth_enbw(order: int) -> float:
    """Equivalent noise bandwidth of a Butterworth low-pass, in units of its corner frequency."""
    return (math.pi / (2 * order)) / math.sin(math.pi / (2 * order))


@dataclass(frozen=True)
class RoadSpectrum:
    """An ISO 8608 road class driven at a speed: the excitation of the linear model."""

    road_class: str
    speed: float  # [m/s]
    spec: ISO8608 = ISO8608()

    def __post_init__(self) -> None:
        object.__setattr__(self, "road_class", check_class(self.road_class))
        check("speed", self.speed, SPEED)

    @property
    def band_hz(self) -> tuple[float, float]:
        """Temporal frequency band [Hz]."""
        lo, hi = self.spec.band
        return lo * self.speed, hi * self.speed

    @property
    def velocity_psd(self) -> float:
        """One-sided PSD of the road velocity inside the band [(m/s)^2/Hz] (waviness 2)."""
        if self.spec.waviness != 2.0:
            from wheelhop.model.errors import ParameterError

            raise ParameterError("waviness", self.spec.waviness, "must be 2 for the Lyapunov solve (white road velocity)")
        return (2.0 * math.pi * self.spec.n0) ** 2 * self.spec.gd_n0(self.road_class) * self.speed

    @checked()
    def height_psd(self, f_hz: np.ndarray) -> np.ndarray:
        """One-sided PSD of road height in time [m^2/Hz], zero outside the band."""
        f = np.asarray(f_hz, dtype=float)
        lo, hi = self.band_hz
        n = f / self.speed
        inside = (f >= lo) & (f <= hi)
        psd = np.zeros_like(f)
        psd[inside] = self.spec.gd_n0(self.road_class) * (n[inside] / self.spec.n0) ** (-self.spec.waviness) / self.speed
        return psd


@checked(f_hz=FREQUENCIES)
def response_psd(sys: control.StateSpace, road: RoadSpectrum, f_hz: np.ndarray, outputs: Sequence[str] = OUTPUTS) -> dict[str, np.ndarray]:
    """One-sided response PSDs |H(f)|^2 G_z(f) of the outputs [unit^2/Hz]."""
    G = road.height_psd(f_hz)
    return {name: np.abs(H) ** 2 * G for name, H in frequency_response(sys, f_hz, outputs).items()}


def _butterworth_cascade(order: int, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A Butterworth low-pass of even order as a cascade of scaled second-order sections.

    Each section omega^2 / (s^2 + 2 zeta_i omega s + omega^2) has states (y, y' / omega), so the
    realisation stays well conditioned (a companion form would carry omega^order).
    """
    sections = order // 2
    A = np.zeros((order, order))
    B = np.zeros(order)
    for i in range(sections):
        zeta = math.sin((2 * i + 1) * math.pi / (2 * order))
        k = 2 * i
        A[k, k + 1] = omega
        A[k + 1, k] = -omega
        A[k + 1, k + 1] = -2.0 * zeta * omega
        if i == 0:
            B[k + 1] = omega
        else:
            A[k + 1, k - 2] = omega  # input of this section: output y of the previous one
    C = np.zeros(order)
    C[order - 2] = 1.0
    return A, B, C


@checked()
def shaped_system(sys: control.StateSpace, road: RoadSpectrum) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) of the linear model driven by white noise through the road's shaping filter."""
    A_p, B_p, C_p, D_p = (np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D))
    road_in = sys.input_labels.index("road_velocity")
    Bv, Dv = B_p[:, road_in], D_p[:, road_in]
    z = sys.state_labels.index("z_r")
    lo, hi = road.band_hz
    w_hp = 2.0 * math.pi * lo * math.pi / 2.0
    w_lp = 2.0 * math.pi * hi / _butterworth_enbw(LOWPASS_ORDER)
    A_f, B_f, C_f = _butterworth_cascade(LOWPASS_ORDER, w_lp)
    n, m = A_p.shape[0], A_f.shape[0]
    # Road velocity = low-passed noise - w_hp z_r: the feedback on z_r is the high-pass.
    A = np.zeros((n + m, n + m))
    A[:n, :n] = A_p - w_hp * np.outer(Bv, np.eye(n)[z])
    A[:n, n:] = np.outer(Bv, C_f)
    A[n:, n:] = A_f
    B = np.concatenate([np.zeros(n), B_f])
    C = np.column_stack([C_p - w_hp * np.outer(Dv, np.eye(n)[z]), np.outer(Dv, C_f)])
    return A, B, C


@checked()
def rms_lyapunov(sys: control.StateSpace, road: RoadSpectrum) -> dict[str, float]:
    """Stationary RMS of each output from the Lyapunov equation A P + P A' + B W B' = 0.

    White noise of one-sided PSD S_v has intensity W = S_v / 2.
    """
    A, B, C = shaped_system(sys, road)
    W = road.velocity_psd / 2.0
    P = scipy.linalg.solve_continuous_lyapunov(A, -W * np.outer(B, B))
    variance = np.einsum("ij,jk,ik->i", C, P, C)
    return {name: float(math.sqrt(max(v, 0.0))) for name, v in zip(sys.output_labels, variance)}


@checked(points=integer_in(minimum=2))
def rms_band_integral(sys: control.StateSpace, road: RoadSpectrum, points: int = 4000) -> dict[str, float]:
    """RMS from the exact band-limited PSD, integrated on a logarithmic grid (trapezoid)."""
    lo, hi = road.band_hz
    f = np.geomspace(lo, hi, points)
    return {name: float(math.sqrt(np.trapezoid(S, f))) for name, S in response_psd(sys, road, f).items()}


@checked()
def loss_of_contact_probability(Q0: float, sigma_Q: float) -> float:
    """P(Q < 0) for a Gaussian tyre force of mean Q0 [N] and standard deviation sigma_Q [N]."""
    if sigma_Q <= 0.0:
        return 0.0
    return float(ndtr(-Q0 / sigma_Q))


@dataclass(frozen=True)
class MonteCarlo:
    """Monte Carlo results of the hybrid simulator on seeded ISO 8608 profiles."""

    rms: dict[str, float]  # bonded, mean over runs of each run's RMS
    rms_sem: dict[str, float | None]  # standard error of those means (None with one run)
    flight_fraction: float | None  # unilateral: time in flight / time, mean over runs
    flight_fraction_sem: float | None
    runs: int
    duration: float  # [s] of each run's analysed window
    settle: float  # [s] discarded at the start of each run


@checked()
def monte_carlo(
    params: Parameters,
    road: RoadSpectrum,
    structure: Structure | None = None,
    runs: int = 4,
    duration: float = 30.0,
    settle: float = 5.0,
    seed: int = 0,
    flight: bool = True,
    dt: float = 1e-3,
    solver: Solver | None = None,
    show_progress: bool = True,
) -> MonteCarlo:
    """Run the hybrid simulator on ``runs`` seeded profiles of the road's class at its speed.

    Each run lasts ``settle + duration``; RMS values and the flight fraction are taken over the
    last ``duration`` seconds (the integrator's quadratures, so no sampling error). ``structure``,
    ``solver`` None: the defaults of :func:`simulate`.
    """
    tmax = settle + duration
    Q0 = params.static_load
    values: dict[str, list[float]] = {name: [] for name in ("body_acc", "Q_dyn")}
    fractions: list[float] = []
    for k in progress(range(runs), f"Monte Carlo class {road.road_class}", show_progress):
        profile = ISO8608Profile(road.road_class, road.speed * tmax + 1.0, seed=seed + k, spec=road.spec)
        scenario = Scenario(V=road.speed, tmax=tmax, dt=dt, road=profile)
        bonded = simulate(params, scenario, structure=structure, contact="bonded", solver=solver)
        values["body_acc"].append(bonded.rms("acc", settle))
        # The Q quadrature holds Q^2; Q_dyn = Q - Q0, and the window mean of Q is Q0 + mean(Q_dyn).
        window = bonded.t >= settle
        mean_Q = np.trapezoid(bonded.Q[window], bonded.t[window]) / duration
        values["Q_dyn"].append(math.sqrt(max(bonded.rms("Q", settle) ** 2 - mean_Q**2, 0.0) + (mean_Q - Q0) ** 2))
        if flight:
            free = simulate(params, scenario, structure=structure, contact="unilateral", solver=solver)
            fractions.append(free.integral("flight", settle) / duration)
    sem = lambda xs: float(np.std(xs, ddof=1) / math.sqrt(len(xs))) if len(xs) > 1 else None  # noqa: E731
    return MonteCarlo(
        rms={k: float(np.mean(v)) for k, v in values.items()},
        rms_sem={k: sem(v) for k, v in values.items()},
        flight_fraction=float(np.mean(fractions)) if fractions else None,
        flight_fraction_sem=sem(fractions) if fractions else None,
        runs=runs,
        duration=duration,
        settle=settle,
    )


#: Periods of the band's highest frequency a Monte Carlo window must hold. Measured on the rigid
#: road at 0.5 km/h (band to 0.39 Hz), 4 runs: 30 s (12 periods) gave RMS values 0.66 +- 0.06 of
#: the band integral, 300 s (118 periods) 0.963 +- 0.007; at 5 km/h 30 s (118 periods) 1.02.
MIN_PERIODS = 100
#: Relative difference between the Lyapunov and the band-integral RMS above which it is reported.
LYAPUNOV_TOLERANCE = 0.05


def _check_conditions(lyap: dict[str, float], band: dict[str, float], road: RoadSpectrum, duration: float) -> None:
    """Warn where the study's methods leave their conditions: a Lyapunov figure apart from the
    exact band integral, or a Monte Carlo window too short for the band."""
    present = [k for k in lyap if band[k] > 0.0]  # wC is zero on the rigid road
    name = max(present, key=lambda k: abs(lyap[k] / band[k] - 1.0))
    gap = lyap[name] / band[name] - 1.0
    f_hi = road.band_hz[1]
    if abs(gap) > LYAPUNOV_TOLERANCE:
        warnings.warn(
            f"the Lyapunov RMS of {name} is {100 * gap:+.0f} % off the exact band integral: the band ends at {f_hi:.2f} Hz, "
            f"where the rational band edge of the Lyapunov solve meets the vehicle's modes; use the band-integral figures",
            WheelhopWarning, stacklevel=3,
        )  # fmt: skip
    periods = f_hi * duration
    if periods < MIN_PERIODS:
        warnings.warn(
            f"the Monte Carlo window holds {periods:.0f} periods of the band's highest frequency ({f_hi:.2f} Hz), fewer than "
            f"{MIN_PERIODS}: its RMS values come out low; use a duration of at least {math.ceil(MIN_PERIODS / f_hi)} s",
            WheelhopWarning, stacklevel=3,
        )  # fmt: skip


@checked()
def random_road_study(
    params: Parameters,
    road: RoadSpectrum,
    structure: Structure | None = None,
    runs: int = 4,
    duration: float = 30.0,
    seed: int = 0,
    dt: float = 1e-3,
    solver: Solver | None = None,
    show_progress: bool = True,
) -> dict[str, Any]:
    """Linear predictions (Lyapunov, band integral, P(loss of contact)) beside Monte Carlo runs
    (``structure``, ``solver`` None: the defaults of :func:`simulate`)."""
    sys = linearise(params, structure)
    lyap = rms_lyapunov(sys, road)
    band = rms_band_integral(sys, road)
    p_loss = loss_of_contact_probability(params.static_load, lyap["Q_dyn"])
    _check_conditions(lyap, band, road, duration)
    mc = monte_carlo(params, road, structure, runs, duration, seed=seed, dt=dt, solver=solver, show_progress=show_progress)
    return {
        "class": road.road_class,
        "speed_kmh": to_kmh(road.speed),
        "band_hz": list(road.band_hz),
        "gd_n0": road.spec.gd_n0(road.road_class),
        "rms_lyapunov": lyap,
        "rms_band_integral": band,
        "p_loss_of_contact": p_loss,
        "monte_carlo": {
            "runs": mc.runs,
            "duration_s": mc.duration,
            "settle_s": mc.settle,
            "rms_bonded": mc.rms,
            "rms_bonded_sem": mc.rms_sem,
            "flight_fraction": mc.flight_fraction,
            "flight_fraction_sem": mc.flight_fraction_sem,
        },
        "rms_ratio_monte_carlo_to_lyapunov": {k: mc.rms[k] / lyap[k] for k in mc.rms},
    }


@checked()
def format_study(study: dict[str, Any]) -> str:
    """The study as text: linear predictions beside Monte Carlo."""
    mc = study["monte_carlo"]
    pm = lambda v: "" if v is None else f" +- {v:.2g}"  # noqa: E731
    lines = [f"ISO 8608 class {study['class']} at {study['speed_kmh']:.1f} km/h, band {study['band_hz'][0]:.3f}-{study['band_hz'][1]:.2f} Hz",
             f"{'output':<16} {'Lyapunov':>11} {'band integral':>14} {'Monte Carlo (bonded)':>26}"]  # fmt: skip
    for key in ("body_acc", "Q_dyn"):
        lines.append(f"{key:<16} {study['rms_lyapunov'][key]:11.5g} {study['rms_band_integral'][key]:14.5g} "
                     f"{mc['rms_bonded'][key]:14.5g}{pm(mc['rms_bonded_sem'][key])}")  # fmt: skip
    for key in ("travel", "tyre_deflection", "wC"):
        lines.append(f"{key:<16} {study['rms_lyapunov'][key]:11.5g} {study['rms_band_integral'][key]:14.5g}")
    lines.append(f"fraction of time in flight: Gaussian estimate P(Q < 0) = {study['p_loss_of_contact']:.4f}, "
                 f"simulated (unilateral, {mc['runs']} x {mc['duration_s']:g} s) = {mc['flight_fraction']:.4f}{pm(mc['flight_fraction_sem'])}")  # fmt: skip
    return "\n".join(lines)
