"""Closed-form references for a load moving over a simply supported Euler-Bernoulli beam.

Independent of wheelhop: pure numpy, written from the classical modal solution.  The tests use these
functions as exact answers for vehicle-bridge interaction.

Conventions (all SI)
--------------------
* Displacements and forces are positive DOWNWARD.
* Span ``L`` [m], bending stiffness ``EI`` [N m^2], mass per length ``mu`` [kg/m], undamped.
* Modes ``phi_j(x) = sin(j pi x / L)``, ``w(x, t) = sum_j T_j(t) phi_j(x)``.
* The load enters at ``x = 0`` at ``t = 0`` and moves at constant speed ``V > 0`` [m/s]; it is on
  the span for ``0 <= t <= tau = L / V``.
* ``omega = pi V / L`` [rad/s] (so a load at ``x = V t`` excites mode j at ``j omega``),
  ``omega_j = (j pi / L)^2 sqrt(EI / mu)`` [rad/s], and Fryba's speed parameter
  ``alpha = omega / omega_1 = V L / (pi sqrt(EI / mu))``.

Modal equation (Fryba, *Vibration of Solids and Structures under Moving Loads*, 3rd ed., Thomas
Telford 1999, ch. 1 'Simply supported beam subjected to a moving constant force'): projecting ``EI w'''' + mu w_tt = P delta(x - V t)`` on
``phi_j`` (modal mass ``mu L / 2``)::

    (mu L / 2) T_j'' + (mu L / 2) omega_j^2 T_j = P sin(j omega t)     (0 <= t <= tau)
                                                = 0                     (t > tau)

with ``T_j(0) = T_j'(0) = 0``.  The modal static amplitude is ``2 P / (mu L omega_j^2) = v0 / j^4``
with ``v0 = 2 P L^3 / (pi^4 EI)`` (Fryba's normalisation).

Sprung mass: Yang, Lin & Yau, "Extracting bridge frequencies from the dynamic response of a passing
vehicle", J. Sound Vib. 272 (2004) 471-493, under their moving-force assumption; the closed form
below is derived here independently (see :func:`yly_vehicle_response`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

#: Relative distance ``|alpha / j - 1|`` below which :func:`free_vibration_amplitude` leaves the
#: closed form (0/0 at resonance) for the state at ``tau`` computed by the cancellation-free
#: expressions of :func:`_unit_forced_response`.
RESONANCE_BAND = 1e-6


# --------------------------------------------------------------------------------------------
# Frequencies, speed parameter and static normalisations
# --------------------------------------------------------------------------------------------


def bridge_frequency(j: int, L: float, EI: float, mu: float) -> float:
    """Natural circular frequency of mode j of the simply supported beam.

    Parameters
    ----------
    j : int
        Mode number, ``j >= 1``.
    L : float
        Span [m].
    EI : float
        Bending stiffness [N m^2].
    mu : float
        Mass per length [kg/m].

    Returns
    -------
    float
        ``omega_j = (j pi / L)^2 sqrt(EI / mu)`` [rad/s].
    """
    return (j * math.pi / L) ** 2 * math.sqrt(EI / mu)


def speed_parameter(L: float, EI: float, mu: float, V: float) -> float:
    """Fryba's speed parameter ``alpha = omega / omega_1 = V L / (pi sqrt(EI / mu))`` [-].

    Parameters
    ----------
    L, EI, mu : float
        Span [m], bending stiffness [N m^2], mass per length [kg/m].
    V : float
        Load speed [m/s].

    Returns
    -------
    float
        ``alpha``; ``alpha = 1`` is the critical speed ``V_cr = pi sqrt(EI/mu) / L`` at which the
        first mode is driven at resonance during the passage.
    """
    return V * L / (math.pi * math.sqrt(EI / mu))


def speed_for_alpha(alpha: float, L: float, EI: float, mu: float) -> float:
    """Speed [m/s] giving the speed parameter ``alpha``: ``V = alpha pi sqrt(EI / mu) / L``."""
    return alpha * math.pi * math.sqrt(EI / mu) / L


def static_midspan(P: float, L: float, EI: float) -> float:
    """Exact static midspan deflection under a force at midspan: ``P L^3 / (48 EI)`` [m].

    Parameters
    ----------
    P : float
        Force [N], positive downward.
    L, EI : float
        Span [m], bending stiffness [N m^2].

    Returns
    -------
    float
        ``P L^3 / (48 EI)``.  Its modal series is
        ``sum_{j odd} v0 / j^4 = v0 pi^4 / 96`` (since ``sum_{j odd} j^-4 = pi^4 / 96``), i.e.
        ``static_midspan = (pi^4 / 96) fryba_v0 = 1.01468 fryba_v0``.
    """
    return P * L**3 / (48.0 * EI)


def fryba_v0(P: float, L: float, EI: float) -> float:
    """Fryba's normalising deflection ``v0 = 2 P L^3 / (pi^4 EI)`` [m].

    It is the static midspan deflection of the FIRST MODE ALONE under a force P at midspan
    (``2 P / (mu L omega_1^2)``), and the static modal amplitude of mode j is ``v0 / j^4``.
    Relation to the exact static deflection: ``v0 = (96 / pi^4) P L^3 / (48 EI) = 0.98553 P L^3/(48 EI)``.

    Parameters
    ----------
    P : float
        Force [N], positive downward.
    L, EI : float
        Span [m], bending stiffness [N m^2].

    Returns
    -------
    float
        ``v0`` [m].
    """
    return 2.0 * P * L**3 / (math.pi**4 * EI)


def fryba_static_sum(terms: int) -> float:
    """Truncated static midspan series divided by ``P L^3 / (48 EI)``.

    ``sum_{j odd <= terms} (96 / pi^4) j^-4``: the ``alpha -> 0`` limit of
    :func:`fryba_amplification` with ``terms`` modes (0.98553 for one mode, -> 1 as terms -> inf).

    Parameters
    ----------
    terms : int
        Number of modes ``j = 1..terms`` (even modes contribute nothing at midspan).

    Returns
    -------
    float
        The truncated sum [-].
    """
    j = np.arange(1, terms + 1, 2, dtype=float)
    return float(np.sum(96.0 / (math.pi**4 * j**4)))


# --------------------------------------------------------------------------------------------
# Moving constant force (Fryba ch. 1)
# --------------------------------------------------------------------------------------------


def _sinc(x: FloatArray) -> FloatArray:
    """``sin(x) / x`` with value 1 at 0 (numpy's ``sinc`` is normalised by pi)."""
    return np.sinc(x / math.pi)


def _unit_forced_response(t: FloatArray, Omega: float, omega_n: float) -> tuple[FloatArray, FloatArray]:
    """Solution of ``y'' + omega_n^2 y = sin(Omega t)``, ``y(0) = y'(0) = 0``, free of cancellation.

    The textbook form ``y = (sin(Omega t) - (Omega/omega_n) sin(omega_n t)) / (omega_n^2 - Omega^2)``
    is 0/0 at resonance.  Writing the Duhamel integral with product-to-sum identities gives, with
    ``s = (omega_n + Omega) / 2`` and ``d = (omega_n - Omega) / 2``::

        y  = [ (sin(omega_n t) + sin(Omega t)) / (omega_n + Omega) - t cos(s t) sinc(d t) ] / (2 omega_n)
        y' = Omega t sin(s t) sinc(d t) / (omega_n + Omega)

    (``sinc(x) = sin x / x``), identical to the textbook form for ``Omega != omega_n`` and equal to
    its limit ``y = (sin(omega_n t) - omega_n t cos(omega_n t)) / (2 omega_n^2)`` at resonance, with
    no loss of digits for ``Omega`` close to ``omega_n``.

    Parameters
    ----------
    t : ndarray
        Times [s], ``t >= 0``.
    Omega : float
        Forcing frequency [rad/s], ``>= 0``.
    omega_n : float
        Natural frequency [rad/s], ``> 0``.

    Returns
    -------
    y, dy : ndarray
        ``y`` [s^2] and ``y'`` [s] per unit forcing amplitude [1/s^2].
    """
    s = 0.5 * (omega_n + Omega)
    d = 0.5 * (omega_n - Omega)
    sd = t * _sinc(d * t)
    y = ((np.sin(omega_n * t) + np.sin(Omega * t)) / (omega_n + Omega) - np.cos(s * t) * sd) / (2.0 * omega_n)
    dy = Omega * np.sin(s * t) * sd / (omega_n + Omega)
    return y, dy


def fryba_modal(t: ArrayLike, j: int, P: float, L: float, EI: float, mu: float, V: float) -> tuple[FloatArray, FloatArray]:
    """Exact modal amplitude ``T_j(t)`` and rate of the undamped beam under a moving constant force.

    While the force is on the span (``0 <= t <= tau = L / V``), with ``Omega_j = j omega = j pi V / L``
    and ``alpha_j = Omega_j / omega_j = alpha / j`` (Fryba 1999, Sec. 1.3.2, case with no damping)::

        T_j(t) = (v0 / j^4) / (1 - alpha_j^2) [ sin(Omega_j t) - alpha_j sin(omega_j t) ]
               = v0 / (j^2 (j^2 - alpha^2)) [ sin(j omega t) - (alpha / j) sin(omega_j t) ]

    with ``v0 = 2 P L^3 / (pi^4 EI)``.  It is evaluated in the cancellation-free form of
    :func:`_unit_forced_response` (amplitude ``2 P / (mu L)``), which is exact also at and near the
    resonance ``j omega = omega_j`` (``alpha = j``), where it tends to
    ``T_j = (P / (mu L omega_j^2)) (sin(omega_j t) - omega_j t cos(omega_j t))``.

    After the force has left (``t > tau``) the mode vibrates freely from its state at ``tau``::

        T_j(t) = T_j(tau) cos(omega_j (t - tau)) + T_j'(tau) / omega_j sin(omega_j (t - tau))

    For ``t < 0`` the beam is at rest (zeros are returned).

    Parameters
    ----------
    t : array_like
        Times [s].
    j : int
        Mode number, ``j >= 1``.
    P : float
        Force [N], positive downward.
    L, EI, mu : float
        Span [m], bending stiffness [N m^2], mass per length [kg/m].
    V : float
        Speed [m/s], ``> 0``.

    Returns
    -------
    T, dT : ndarray
        ``T_j(t)`` [m] (positive downward) and ``dT_j/dt`` [m/s], shaped like ``t``.
    """
    if j < 1 or V <= 0.0:
        raise ValueError("need j >= 1 and V > 0")
    t = np.asarray(t, dtype=float)
    omega_j = bridge_frequency(j, L, EI, mu)
    Omega = j * math.pi * V / L
    tau = L / V
    amp = 2.0 * P / (mu * L)  # modal force / modal mass [m/s^2]
    y, dy = _unit_forced_response(np.clip(t, 0.0, tau), Omega, omega_j)
    y_tau, dy_tau = _unit_forced_response(np.array(tau), Omega, omega_j)
    dt = t - tau
    c, s = np.cos(omega_j * dt), np.sin(omega_j * dt)
    free_y = y_tau * c + dy_tau / omega_j * s
    free_dy = -y_tau * omega_j * s + dy_tau * c
    T = amp * np.where(t <= tau, y, free_y)
    dT = amp * np.where(t <= tau, dy, free_dy)
    on = t >= 0.0
    return np.where(on, T, 0.0), np.where(on, dT, 0.0)


def fryba_deflection(x: ArrayLike, t: ArrayLike, P: float, L: float, EI: float, mu: float, V: float, terms: int) -> FloatArray:
    """Deflection ``w(x, t) = sum_{j=1}^{terms} T_j(t) sin(j pi x / L)`` of the undamped beam.

    ``T_j`` from :func:`fryba_modal` (forced for ``t <= L/V``, free after).  The series converges
    like ``j^-4`` for the deflection (Fryba 1999, ch. 1).

    Parameters
    ----------
    x : array_like
        Positions on the span [m], ``0 <= x <= L``; broadcast against ``t``.
    t : array_like
        Times [s].
    P : float
        Force [N], positive downward.
    L, EI, mu : float
        Span [m], bending stiffness [N m^2], mass per length [kg/m].
    V : float
        Speed [m/s].
    terms : int
        Number of modes summed.

    Returns
    -------
    ndarray
        ``w`` [m], positive downward, of the broadcast shape of ``x`` and ``t``.
    """
    x, t = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(t, dtype=float))
    w = np.zeros(x.shape)
    for j in range(1, terms + 1):
        T, _ = fryba_modal(t, j, P, L, EI, mu, V)
        w += T * np.sin(j * math.pi * x / L)
    return w


def free_vibration_amplitude(alpha: float, j: int = 1) -> float:
    """Amplitude of mode j's free vibration after the force has left, over its static amplitude.

    At ``tau = L / V``: ``j omega tau = j pi`` and ``omega_j tau = j^2 pi / alpha``, so from
    :func:`fryba_modal` (``alpha_j = alpha / j``, static amplitude ``v0 / j^4``)::

        T_j(tau)            = -(v0/j^4) alpha_j sin(j^2 pi/alpha) / (1 - alpha_j^2)
        T_j'(tau) / omega_j =  (v0/j^4) alpha_j ((-1)^j - cos(j^2 pi/alpha)) / (1 - alpha_j^2)

    and the amplitude ``A_j = sqrt(T_j(tau)^2 + (T_j'(tau)/omega_j)^2)`` is::

        A_j / (v0/j^4) = alpha_j sqrt(2 - 2 (-1)^j cos(j^2 pi/alpha)) / |1 - alpha_j^2|
                       = 2 (alpha/j) / |1 - (alpha/j)^2| * |cos(j^2 pi / (2 alpha))|   (j odd)
                       = 2 (alpha/j) / |1 - (alpha/j)^2| * |sin(j^2 pi / (2 alpha))|   (j even)

    For j = 1: ``A_1 = v0 2 alpha |cos(pi / (2 alpha))| / |1 - alpha^2|``, zero at
    ``alpha = 1/3, 1/5, 1/7, ...`` (``alpha = 1`` is no zero: the limit is ``pi/2``).  In general the
    zeros are at ``alpha = j^2 / (j + 2k)``, k = 1, 2, ... At the resonance ``alpha = j`` the
    expression is 0/0 with the finite limit ``j pi / 2``; within :data:`RESONANCE_BAND` of it the
    amplitude is computed from the cancellation-free modal state at ``tau`` instead.

    Parameters
    ----------
    alpha : float
        Speed parameter ``alpha = V L / (pi sqrt(EI/mu))`` [-], ``> 0``.
    j : int, optional
        Mode number (default 1).

    Returns
    -------
    float
        ``A_j / (v0 / j^4)`` [-] (multiply by ``fryba_v0(P, L, EI) / j^4`` for metres).
    """
    if alpha <= 0.0 or j < 1:
        raise ValueError("need alpha > 0 and j >= 1")
    a = alpha / j
    if abs(a - 1.0) > RESONANCE_BAND:
        half = j * j * math.pi / (2.0 * alpha)
        trig = abs(math.cos(half)) if j % 2 else abs(math.sin(half))
        return 2.0 * a * trig / abs(1.0 - a * a)
    # Units with omega_1 = 1: omega = alpha, Omega_j = j alpha, omega_j = j^2, tau = pi / alpha.
    y, dy = _unit_forced_response(np.array(math.pi / alpha), j * alpha, float(j * j))
    return float(np.hypot(y, dy / j**2) * j**4)


def _midspan_series(t: FloatArray, alpha: float, terms: int) -> FloatArray:
    """``w(L/2, t) / (P L^3 / 48 EI)`` in units ``L = EI = mu = P = 1`` (``omega_1 = pi^2``)."""
    V = speed_for_alpha(alpha, 1.0, 1.0, 1.0)
    w = np.zeros_like(t)
    for j in range(1, terms + 1, 2):  # even modes vanish at midspan
        T, _ = fryba_modal(t, j, 1.0, 1.0, 1.0, 1.0, V)
        w += T * (1.0 if j % 4 == 1 else -1.0)
    return w * 48.0


def _grid_max(f, t0: float, t1: float, n: int) -> float:
    """Maximum of ``f`` on ``[t0, t1]``: a uniform grid of n points, then the best three local maxima
    refined twice on 201-point grids spanning +-1 grid step (error ~ (step/200)^2 * curvature)."""
    t = np.linspace(t0, t1, n)
    y = f(t)
    h = t[1] - t[0]
    best = float(np.max(y))
    for i in np.argsort(y)[::-1][:3]:
        centre, step = t[i], h
        for _ in range(2):
            tt = np.clip(np.linspace(centre - step, centre + step, 201), t0, t1)
            yy = f(tt)
            centre, step = tt[np.argmax(yy)], 2.0 * step / 200.0
            best = max(best, float(np.max(yy)))
    return best


def fryba_amplification(alpha: float, terms: int = 20, include_free: bool = True, points_per_period: int = 40) -> float:
    """Dynamic amplification ``max_t w(L/2, t) / (P L^3 / (48 EI))`` of the undamped beam.

    ``w`` is the series of :func:`fryba_deflection` with ``terms`` modes (the odd ones count at
    midspan).  Depends on ``alpha`` only.  The maximum is taken over the passage
    ``0 <= t <= tau = L/V`` and, if ``include_free``, over one fundamental period ``2 pi / omega_1``
    of the free vibration after it; since ``omega_j = j^2 omega_1`` the free vibration is periodic
    with that period, so the window covers its whole range.

    Grid: uniform with step ``h = min(tau, 2 pi/omega_1) / 2000`` or finer, such that the fastest
    included term (``max_j max(omega_j, j omega)``) gets ``points_per_period`` points per period; the
    three best local maxima are then refined on sub-grids (see :func:`_grid_max`).  The relative
    error is below 1e-9.  Cost grows like ``terms^3 / alpha``.

    Values (undamped; computed here and checked against solve_ivp of the modal equations to
    < 1e-10): ``-> fryba_static_sum(terms)`` as ``alpha -> 0`` (0.98553 for one term, 1 for many;
    the excess is close to ``alpha``); for one term the passage maximum at ``alpha = 1`` is
    ``T_1(tau) = v0 pi / 2``, i.e. ``48 / pi^3 = 1.54807``.  With the free vibration included::

        alpha      0.1       0.25      0.5       0.6       1.0
        terms=1    1.083892  1.249732  1.706995  1.742195  1.548074
        terms=20   1.096466  1.257605  1.705441  1.731132  1.548074

    The maximum over alpha is 1.74288 at alpha = 0.617 (one term) and 1.73167 at alpha = 0.617
    (20 terms), in line with the maximum of about 1.7 near alpha = 0.5-0.6 in Fryba's ch. 1 figure
    of the dynamic coefficient (the published figure itself was not re-read for these digits).
    With one term the passage governs for alpha <= 1 and the free vibration for alpha > 1
    (alpha = 2: 0.657 during the passage, 0.929 after); with 20 terms the free vibration already
    wins slightly at alpha = 0.95 (1.58082 against 1.58079).

    Parameters
    ----------
    alpha : float
        Speed parameter [-], ``> 0``.
    terms : int, optional
        Number of modes (default 20).
    include_free : bool, optional
        Also search the free vibration after the force has left (default True).
    points_per_period : int, optional
        Grid points per period of the fastest term (default 40).

    Returns
    -------
    float
        The amplification factor [-].
    """
    if alpha <= 0.0 or terms < 1:
        raise ValueError("need alpha > 0 and terms >= 1")
    omega_1 = math.pi**2
    tau = 1.0 / speed_for_alpha(alpha, 1.0, 1.0, 1.0)
    j_max = terms if terms % 2 else terms - 1
    fastest = max(j_max**2 * omega_1, j_max * alpha * omega_1)
    period = 2.0 * math.pi / omega_1
    h = min(min(tau, period) / 2000.0, 2.0 * math.pi / fastest / points_per_period)

    def f(t: FloatArray) -> FloatArray:
        return _midspan_series(t, alpha, terms)

    best = _grid_max(f, 0.0, tau, math.ceil(tau / h) + 1)
    if include_free:
        best = max(best, _grid_max(f, tau, tau + period, math.ceil(period / h) + 1))
    return best


# --------------------------------------------------------------------------------------------
# Sprung mass under the moving-force assumption (Yang, Lin & Yau 2004)
# --------------------------------------------------------------------------------------------


def _yly_terms(m_v: float, k_v: float, L: float, EI: float, mu: float, V: float, g: float) -> tuple[float, float, np.ndarray, np.ndarray]:
    """``(omega_v, amplitude, frequencies, coefficients)`` of the contact-point series
    ``u_c = amplitude * sum_k c_k cos(Omega_k t)``."""
    omega_v = math.sqrt(k_v / m_v)
    omega_b = bridge_frequency(1, L, EI, mu)
    omega = math.pi * V / L
    S = omega / omega_b
    if abs(1.0 - S) < 1e-9:
        raise ValueError("S = pi V / (L omega_b) = 1 (bridge resonance) is outside this closed form")
    delta = fryba_v0(m_v * g, L, EI)  # static first-mode midspan deflection, downward
    amplitude = delta / (2.0 * (1.0 - S * S))
    freqs = np.array([0.0, 2.0 * omega, abs(omega_b - omega), omega_b + omega])
    coeffs = np.array([1.0, -1.0, -S, S])
    return omega_v, amplitude, freqs, coeffs


def yly_contact_displacement(t: ArrayLike, m_v: float, L: float, EI: float, mu: float, V: float, g: float = 9.81) -> FloatArray:
    """Bridge displacement under the moving sprung mass, first mode, moving-force assumption.

    ``u_c(t) = T_1(t) sin(omega t)`` with ``T_1`` the first-mode response to ``P = m_v g``
    (:func:`fryba_modal`), ``omega = pi V / L``, ``S = omega / omega_b``, ``omega_b = omega_1``::

        u_c = Delta / (2 (1 - S^2)) [ 1 - cos(2 omega t) - S cos((omega_b - omega) t)
                                                         + S cos((omega_b + omega) t) ]

    ``Delta = 2 m_v g L^3 / (pi^4 EI)`` (downward; Yang et al.'s ``Delta_st = -Delta``, upward
    positive).  Valid for ``0 <= t <= L / V`` and ``S != 1``.

    Parameters
    ----------
    t : array_like
        Times [s].
    m_v : float
        Vehicle mass [kg].
    L, EI, mu : float
        Span [m], bending stiffness [N m^2], mass per length [kg/m].
    V : float
        Speed [m/s].
    g : float, optional
        Gravity [m/s^2].

    Returns
    -------
    ndarray
        ``u_c`` [m], positive downward.
    """
    t = np.asarray(t, dtype=float)
    _, amplitude, freqs, coeffs = _yly_terms(m_v, 1.0, L, EI, mu, V, g)
    return amplitude * sum(c * np.cos(W * t) for W, c in zip(freqs, coeffs))


def yly_vehicle_response(
    t: ArrayLike, m_v: float, k_v: float, L: float, EI: float, mu: float, V: float, g: float = 9.81
) -> tuple[FloatArray, FloatArray]:
    """Displacement and acceleration of a sprung mass crossing the beam (moving-force assumption).

    Model (Yang, Lin & Yau 2004, Sec. 2): mass ``m_v`` on an undamped spring ``k_v``; the bridge is
    loaded by ``P = m_v g`` only (vehicle/bridge mass ratio small), first mode, undamped.  With
    ``q_v`` the vehicle displacement from its static position (downward), ``omega_v = sqrt(k_v/m_v)``::

        m_v q_v'' + k_v (q_v - u_c(t)) = 0,    q_v(0) = q_v'(0) = 0,

    ``u_c`` from :func:`yly_contact_displacement`, a constant plus cosines at ``Omega_k`` with
    coefficients ``c_k`` (``Omega = 0, 2 omega, omega_b - omega, omega_b + omega``;
    ``c = 1, -1, -S, +S``).  Each cosine's particular solution ``c_k cos(Omega_k t) / (1 - r_k^2)``,
    ``r_k = Omega_k / omega_v``, plus the homogeneous ``cos(omega_v t)`` term fixing ``q_v(0) = 0``
    (all particular solutions have zero slope at 0, so no ``sin(omega_v t)`` term) gives
    (derived here; ``mu_r = omega_b / omega_v``, so ``r = 0, 2 S mu_r, (1 - S) mu_r, (1 + S) mu_r``)::

        q_v = Delta / (2 (1 - S^2)) { 1 - cos(2 omega t) / (1 - 4 S^2 mu_r^2)
                                        - S cos((omega_b - omega) t) / (1 - (1 - S)^2 mu_r^2)
                                        + S cos((omega_b + omega) t) / (1 - (1 + S)^2 mu_r^2)
                                        - A cos(omega_v t) },
        A   = 1 - 1 / (1 - 4 S^2 mu_r^2) - S / (1 - (1 - S)^2 mu_r^2) + S / (1 - (1 + S)^2 mu_r^2),

        a_v = q_v'' = omega_v^2 (u_c - q_v)
            = Delta omega_v^2 / (2 (1 - S^2)) { A cos(omega_v t)
                  + 4 S^2 mu_r^2 / (1 - 4 S^2 mu_r^2) cos(2 omega t)
                  + S (1 - S)^2 mu_r^2 / (1 - (1 - S)^2 mu_r^2) cos((omega_b - omega) t)
                  - S (1 + S)^2 mu_r^2 / (1 - (1 + S)^2 mu_r^2) cos((omega_b + omega) t) }

    with ``Delta = 2 m_v g L^3 / (pi^4 EI)``.  This has the structure of Yang et al.'s published
    closed form (their ``S = pi V / (L omega_b)``, ``mu = omega_b / omega_v``, upward-positive
    ``Delta_st = -Delta``): the vehicle frequency, the driving frequency ``2 pi V / L`` and the two
    shifted bridge frequencies ``omega_b -+ pi V / L``.  Each pair ``cos(Omega_k t) - cos(omega_v t)``
    is evaluated as ``2 sin((omega_v + Omega_k) t/2) sin((omega_v - Omega_k) t/2)`` with a sinc,
    so a vehicle resonance ``omega_v = Omega_k`` is handled exactly (secular growth); ``S = 1`` is
    excluded.

    Parameters
    ----------
    t : array_like
        Times [s], ``0 <= t <= L / V``.
    m_v : float
        Vehicle mass [kg].
    k_v : float
        Suspension stiffness [N/m].
    L, EI, mu : float
        Span [m], bending stiffness [N m^2], mass per length [kg/m].
    V : float
        Speed [m/s].
    g : float, optional
        Gravity [m/s^2] (default 9.81).

    Returns
    -------
    q_v, a_v : ndarray
        Vehicle displacement from its static position [m] (downward) and acceleration [m/s^2].
    """
    t = np.asarray(t, dtype=float)
    if np.any(t < 0.0) or np.any(t > L / V * (1.0 + 1e-12)):
        raise ValueError("the closed form holds while the vehicle is on the span, 0 <= t <= L/V")
    omega_v, amplitude, freqs, coeffs = _yly_terms(m_v, k_v, L, EI, mu, V, g)
    q = np.zeros(t.shape)
    for W, c in zip(freqs, coeffs):
        # omega_v^2 (cos(W t) - cos(omega_v t)) / (omega_v^2 - W^2), without 0/0 at W = omega_v
        half_sum, half_diff = 0.5 * (omega_v + W), 0.5 * (omega_v - W)
        q += c * omega_v**2 * t * np.sin(half_sum * t) * _sinc(half_diff * t) / (omega_v + W)
    q *= amplitude
    u_c = amplitude * sum(c * np.cos(W * t) for W, c in zip(freqs, coeffs))
    return q, omega_v**2 * (u_c - q)


def yly_frequencies(m_v: float, k_v: float, L: float, EI: float, mu: float, V: float) -> dict[str, float]:
    """The four frequencies [Hz] in the sprung mass's response (:func:`yly_vehicle_response`).

    Parameters
    ----------
    m_v, k_v : float
        Vehicle mass [kg] and suspension stiffness [N/m].
    L, EI, mu : float
        Span [m], bending stiffness [N m^2], mass per length [kg/m].
    V : float
        Speed [m/s].

    Returns
    -------
    dict
        ``vehicle``: ``omega_v / 2 pi``; ``driving``: ``2 pi V / L / 2 pi = V / L``;
        ``bridge_minus``: ``|omega_b - pi V / L| / 2 pi``; ``bridge_plus``:
        ``(omega_b + pi V / L) / 2 pi``, with ``omega_b`` the first bridge frequency.
    """
    omega_b = bridge_frequency(1, L, EI, mu)
    omega = math.pi * V / L
    two_pi = 2.0 * math.pi
    return {
        "vehicle": math.sqrt(k_v / m_v) / two_pi,
        "driving": 2.0 * omega / two_pi,
        "bridge_minus": abs(omega_b - omega) / two_pi,
        "bridge_plus": (omega_b + omega) / two_pi,
    }
