"""The crossing model against independent references: Frýba's moving force, Yang-Lin-Yau's sprung
mass, a hand-derived one-mode moving mass (solve_ivp), today's fixed-contact model (Table 1), the
energy balance with its convective work, superposition, symmetry and the patch's quadrature."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca
import numpy as np
import pytest
from reference_moving_loads import (
    free_vibration_amplitude,
    fryba_amplification,
    fryba_deflection,
    fryba_static_sum,
    fryba_v0,
    static_midspan,
    yly_frequencies,
    yly_vehicle_response,
)  # fmt: skip
from scipy.integrate import solve_ivp

from wheelhop.model import IDAS, Parameters, Scenario, Structure, simulate
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import NONNEGATIVE, Checked, quantity
from wheelhop.model.physics.crossing import CrossingStructure, build_crossing_model
from wheelhop.model.physics.parameters import Vehicle
from wheelhop.model.physics.pressure import pressure_law
from wheelhop.model.physics.roads import Flat, ParabolicBump, Sine
from wheelhop.model.physics.span import Span
from wheelhop.model.physics.vehicle_kind import ContactOutput, ContactPoint, CrossingVehicle, VehicleBlock
from wheelhop.model.physics.vehicles import VEHICLES, MovingForce, MovingMass, Passage, SprungMass
from wheelhop.model.solvers.crossing import simulate_crossing
from wheelhop.model.traffic import Traffic

SPAN = Span()  # the classic 25 m span, undamped
RTOL = IDAS().rtol
P = 100e3


def force_run(alpha: float, N: int, after: float = 0.5, dt: float = 1e-3, path: str = "forward"):
    V = alpha * SPAN.critical_speed()
    traffic = Traffic(passages=(Passage(MovingForce(P), V=V, path=path),), after=after, dt=dt)
    return V, simulate_crossing(SPAN, traffic, structure=CrossingStructure(N=N, kinds=("force",)), solver=IDAS())


# -- Frýba's moving force ---------------------------------------------------------------------------


@pytest.mark.parametrize("alpha", [0.1, 0.5, 1.0])
def test_moving_force_follows_frybas_series(alpha: float) -> None:
    """Mid-span deflection over the passage and after it, N = 20 modes against Frýba's series of
    the same 20 terms (normalised by v0 = 2 P L^3 / (pi^4 EI)), errors within 100 rtol."""
    V, r = force_run(alpha, 20)
    ref = fryba_deflection(SPAN.L / 2, r.t, P, SPAN.L, SPAN.EI, SPAN.mu, V, terms=20)
    v0 = fryba_v0(P, SPAN.L, SPAN.EI)
    assert np.max(np.abs(r.w_mid - ref)) / v0 < 100 * RTOL
    assert r.t[-1] > SPAN.L / V + 0.4  # the free vibration was compared too


@pytest.mark.parametrize("alpha", [0.25, 0.5, 0.62, 1.0])
def test_amplification_factor_against_alpha(alpha: float) -> None:
    """Largest mid-span deflection / (P L^3 / 48 EI) against the true maximum of Frýba's series (20
    terms, passage and free vibration, found by a fine search), the maximum found between output
    points: at 0.1 ms within the solver's tolerance (100 rtol; measured 4e-9 at alpha = 0.62,
    where the output points alone were 5e-8 low); at the default 1 ms within 5e-6 (measured
    1.5e-6, the modes above 1 / (2 dt) that no cubic through the points resolves; the output
    points alone: 2e-5 low)."""
    V, r = force_run(alpha, 20, after=2 * math.pi / SPAN.frequencies(1)[0], dt=1e-4)
    true = fryba_amplification(alpha, terms=20)
    measured = r.max_deflection / static_midspan(P, SPAN.L, SPAN.EI)
    assert measured == pytest.approx(true, rel=100 * RTOL)
    when = r.midspan_deflection_peak()[1]
    assert r.t[0] <= when <= r.t[-1] and r.x[np.searchsorted(r.t, when) - 1, 0] > 0.0
    V, coarse = force_run(alpha, 20, after=2 * math.pi / SPAN.frequencies(1)[0], dt=1e-3)
    assert coarse.amplification * coarse.static_deflection / static_midspan(P, SPAN.L, SPAN.EI) == pytest.approx(true, rel=5e-6)
    # The same model's static line: the series' static sum of 20 modes, within 2e-5 of all of them.
    assert r.static_deflection == pytest.approx(fryba_static_sum(20) * static_midspan(P, SPAN.L, SPAN.EI), rel=1e-9)


@pytest.mark.parametrize("alpha", [1 / 3, 1 / 5, 0.5, 0.7])
def test_free_vibration_after_the_force_leaves(alpha: float) -> None:
    """Mode 1's free amplitude after the load leaves: 2 alpha / (1 - alpha^2) |cos(pi / (2 alpha))|
    v0, zero at alpha = 1/3, 1/5."""
    V, r = force_run(alpha, 1, after=0.3)
    after = r.t > SPAN.L / V + 1e-9
    omega = SPAN.frequencies(1)[0]
    T, Td = r.x[after, 0], r.x[after, 1]
    amplitude = np.sqrt(T**2 + (Td / omega) ** 2)
    v0 = fryba_v0(P, SPAN.L, SPAN.EI)
    assert np.ptp(amplitude) / v0 < 100 * RTOL  # a free, undamped vibration
    assert amplitude.mean() / v0 == pytest.approx(free_vibration_amplitude(alpha, 1), abs=100 * RTOL)


def test_modal_damping_ratios_per_mode() -> None:
    """After the force leaves, mode k decays as exp(-zeta_k omega_k t): with zetas = (0.01, 0.05)
    the amplitude sqrt(T^2 + ((T' + zeta omega T) / omega_d)^2) of each of two modes, and Rayleigh
    damping 2 zeta_k omega_k = a + b omega_k^2 on a third."""
    span = Span(zetas=(0.01, 0.05), rayleigh_a=0.2, rayleigh_b=1e-5)
    V = 0.3 * span.critical_speed()
    traffic = Traffic(passages=(Passage(MovingForce(P), V=V),), after=0.6)
    # Mode 3 is left with 1e-7 m: tolerances tight enough for it.
    r = simulate_crossing(span, traffic, structure=CrossingStructure(N=3, kinds=("force",)), solver=IDAS(rtol=1e-11, atol=1e-16))
    after = r.t > SPAN.L / V + 1e-9
    t = r.t[after]
    for k, omega in enumerate(span.frequencies(3)):
        rate = 0.5 * span.modal_damping(3)[k]  # zeta_k omega_k, Rayleigh included
        zeta = rate / omega
        assert zeta == pytest.approx(((0.01, 0.05, 0.0)[k]) + (0.2 / omega + 1e-5 * omega) / 2, rel=1e-12)
        omega_d = omega * math.sqrt(1 - zeta**2)
        T, Td = r.x[after, k], r.x[after, 3 + k]
        amplitude = np.sqrt(T**2 + ((Td + rate * T) / omega_d) ** 2)
        assert amplitude[-1] / amplitude[0] == pytest.approx(math.exp(-rate * (t[-1] - t[0])), rel=1e-5)
    with pytest.raises(ParameterError, match="zetas"):
        Span(zetas=(0.01, 1.5))


def test_backward_crossing_mirrors_forward() -> None:
    """A load crossing from x = L gives the same mid-span history (symmetry), even modes opposite."""
    _, fwd = force_run(0.4, 6)
    _, bwd = force_run(0.4, 6, path="backward")
    assert np.max(np.abs(fwd.w_mid - bwd.w_mid)) < 100 * RTOL * fwd.max_deflection
    assert np.max(np.abs(fwd.T[:, 1] + bwd.T[:, 1])) < 100 * RTOL * fwd.max_deflection


def test_two_forces_superpose() -> None:
    """The span is linear: two forces crossing 0.3 s apart give the sum of their single responses."""
    V = 0.3 * SPAN.critical_speed()
    structure = lambda kinds: CrossingStructure(N=8, kinds=kinds)  # noqa: E731
    both = Traffic(passages=(Passage(MovingForce(P), V=V), Passage(MovingForce(2 * P), V=V, entry=0.1)), duration=0.6)
    one = Traffic(passages=(Passage(MovingForce(P), V=V),), duration=0.6)
    two = Traffic(passages=(Passage(MovingForce(2 * P), V=V, entry=0.1),), duration=0.6)
    r = simulate_crossing(SPAN, both, structure=structure(("force", "force")), solver=IDAS())
    a = simulate_crossing(SPAN, one, structure=structure(("force",)), solver=IDAS())
    b = simulate_crossing(SPAN, two, structure=structure(("force",)), solver=IDAS())
    grid = np.linspace(0.0, 0.6, 601)
    total = np.interp(grid, a.t, a.w_mid) + np.interp(grid, b.t, b.w_mid)
    assert np.max(np.abs(np.interp(grid, r.t, r.w_mid) - total)) < 100 * RTOL * r.max_deflection


# -- the sprung mass (Yang, Lin & Yau 2004) ----------------------------------------------------------


def test_sprung_mass_approaches_yang_lin_yau_as_the_mass_ratio_falls() -> None:
    """Vehicle acceleration over the crossing, one mode, against YLY's closed form under the
    moving-force assumption: the error is of the order of the mass ratio and halves with it."""
    span = Span(L=25.0, EI=SPAN.EI, mu=SPAN.mu)
    V = 20.0
    errors = []
    for ratio in (0.01, 0.005):
        m = ratio * span.mu * span.L
        k = m * (2 * math.pi * 2.65) ** 2  # f_v = 2.65 Hz, as the classic 5750 kg / 1595 kN/m vehicle
        traffic = Traffic(passages=(Passage(SprungMass(m=m, k=k), V=V),), after=0.0)
        r = simulate_crossing(span, traffic, structure=CrossingStructure(N=1, kinds=("sprung-mass",)), solver=IDAS())
        on = r.t <= span.L / V
        _, a_ref = yly_vehicle_response(r.t[on], m, k, span.L, span.EI, span.mu, V)
        error = np.max(np.abs(r.signals["body_acc"][on, 0] - a_ref)) / np.max(np.abs(a_ref))
        errors.append(error)
        assert error < 5 * ratio
        # Its frequencies: the vehicle's, the driving 2 pi V / L and the shifted omega_b -+ pi V / L
        # explain the simulated acceleration (least squares on their cosines and sines).
        t = r.t[on]
        omegas = [2 * math.pi * f for f in yly_frequencies(m, k, span.L, span.EI, span.mu, V).values()]
        basis = np.column_stack([np.ones_like(t)] + [g(w * t) for w in omegas for g in (np.cos, np.sin)])
        a = r.signals["body_acc"][on, 0]
        fit, *_ = np.linalg.lstsq(basis, a, rcond=None)
        assert np.linalg.norm(basis @ fit - a) / np.linalg.norm(a) < 5 * ratio
    assert errors[1] / errors[0] == pytest.approx(0.5, abs=0.15)


# -- the moving mass ---------------------------------------------------------------------------------


def one_mode_moving_mass(m: float, V: float, t: np.ndarray) -> np.ndarray:
    """T_1(t) of a mass m crossing at V, written by hand: with phi = sin(pi V t / L),
    (mu L/2 + m phi^2) T'' + m phi (2 V phi' T' + V^2 phi'' T) + (mu L/2) omega^2 T = m g phi."""
    L, mu, g = SPAN.L, SPAN.mu, 9.81
    k = math.pi / L
    omega2 = SPAN.frequencies(1)[0] ** 2
    M = 0.5 * mu * L

    def rhs(tt: float, y: np.ndarray) -> list[float]:
        x = V * tt
        phi, dphi, ddphi = math.sin(k * x), k * math.cos(k * x), -(k**2) * math.sin(k * x)
        T, Td = y
        Tdd = (m * g * phi - m * phi * (2 * V * dphi * Td + V**2 * ddphi * T) - M * omega2 * T) / (M + m * phi**2)
        return [Td, Tdd]

    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, 0.0], t_eval=t, rtol=1e-11, atol=1e-14, method="DOP853")
    return sol.y[0]


def test_moving_mass_matches_its_one_mode_equation() -> None:
    m, V = 0.2 * SPAN.mu * SPAN.L, 0.4 * SPAN.critical_speed()
    traffic = Traffic(passages=(Passage(MovingMass(m), V=V),), after=0.0)
    r = simulate_crossing(SPAN, traffic, structure=CrossingStructure(N=1, kinds=("mass",)), solver=IDAS())
    on = r.t <= SPAN.L / V
    ref = one_mode_moving_mass(m, V, r.t[on])
    assert np.max(np.abs(r.T[on, 0] - ref)) < 100 * RTOL * np.max(np.abs(ref))
    assert not r.switches()


def test_mass_against_force_grows_with_the_mass_ratio() -> None:
    """The moving mass deflects the span more than the force of its weight; the difference grows
    with the mass ratio, in proportion for small ratios."""
    V = 0.5 * SPAN.critical_speed()
    gaps = []
    for ratio in (0.025, 0.05, 0.1, 0.2):
        m = ratio * SPAN.mu * SPAN.L
        force = simulate_crossing(SPAN, Traffic(passages=(Passage(MovingForce(m * 9.81), V=V),)), structure=CrossingStructure(N=10, kinds=("force",)))
        mass = simulate_crossing(SPAN, Traffic(passages=(Passage(MovingMass(m), V=V),)), structure=CrossingStructure(N=10, kinds=("mass",)))
        gaps.append(mass.amplification - force.amplification)
    assert all(0 < a < b for a, b in zip(gaps, gaps[1:]))
    assert gaps[1] / gaps[0] == pytest.approx(2.0, rel=0.2)


def test_heavy_fast_mass_loses_contact_near_the_end_of_the_span() -> None:
    m, V = 0.5 * SPAN.mu * SPAN.L, 0.5 * SPAN.critical_speed()
    r = simulate_crossing(SPAN, Traffic(passages=(Passage(MovingMass(m), V=V),)), structure=CrossingStructure(N=10, kinds=("mass",)))
    lift = [e for e in r.switches() if e.name == "lift-off"]
    assert lift
    t = lift[0].t
    assert 0.8 * SPAN.L < V * t < SPAN.L
    i = np.searchsorted(r.t, t)  # the point recorded at the switch, before it: the contact force vanishes
    assert abs(r.signals["R_if_contact"][i, 0]) < 1e-6 * m * 9.81
    assert r.signals["R"][0, 0] == pytest.approx(m * 9.81, rel=1e-9)


def test_plastic_landing_on_the_span() -> None:
    """A mass landing at x = L/3 while another rides the deck: afterwards both move with the deck,
    and the kinetic energy lost is the plastic impact's, 1/2 v^2 / (1/m + 2 / (mu L) phi^T phi) for
    one contact (here solved for two, checked against a dense solve of the impulse equations)."""
    from wheelhop.model.physics.contact import ContactState as CS
    from wheelhop.model.solvers.crossing import crossing_problem

    V = 20.0
    passages = (Passage(MovingMass(4000.0), V=V, entry=0.0), Passage(MovingMass(2000.0), V=V, entry=0.0))
    traffic = Traffic(passages=passages, duration=2.0)
    structure = CrossingStructure(N=6, kinds=("mass", "mass"))
    problem = crossing_problem(structure, traffic.profile)
    base = problem.base_vector((SPAN, 9.81), traffic)
    m = problem.model
    t = SPAN.L / 3 / V  # both at L/3 would be degenerate: move the second one back
    base[m.vehicle_offsets[1] + 1] = SPAN.L / 3 + 2.0 - V * t  # x0 of vehicle 1: at L/3 + 2 m
    rng = np.random.default_rng(1)
    x = np.zeros(m.nx)
    x[: m.N] = 1e-3 * rng.standard_normal(m.N)
    x[m.N : 2 * m.N] = 1e-2 * rng.standard_normal(m.N)
    phi, wt, wx = (np.array(a) for a in m.kinematics(t, x, base))
    deck_v = wt.ravel() + V * wx.ravel()
    x[m.state_offsets[0]], x[m.state_offsets[0] + 1] = phi[:, 0] @ x[: m.N] - 1e-9, deck_v[0] + 0.3  # landing at 0.3 m/s
    x[m.state_offsets[1] + 1] = deck_v[1]  # riding
    after = problem.reset(0, (CS.FLIGHT, CS.CONTACT), [CS.CONTACT, CS.CONTACT], t, x, base)
    phi2, wt2, wx2 = (np.array(a) for a in m.kinematics(t, after, base))
    for j in (0, 1):
        assert after[m.state_offsets[j] + 1] == pytest.approx(wt2.ravel()[j] + V * wx2.ravel()[j], abs=1e-12)
    M = SPAN.modal_mass
    masses = np.array([4000.0, 2000.0])

    def kinetic(state: np.ndarray) -> float:
        return 0.5 * M * np.sum(state[m.N : 2 * m.N] ** 2) + 0.5 * sum(mm * state[m.state_offsets[j] + 1] ** 2 for j, mm in enumerate(masses))

    # The dense impact equations: beam M dTd = sum phi_j J_j, masses m_j dz_j = -J_j, velocities matched.
    A = np.zeros((m.N + 4, m.N + 4))
    rhs = np.zeros(m.N + 4)
    A[: m.N, : m.N] = M * np.eye(m.N)
    A[: m.N, m.N + 2 :] = -phi
    for j in (0, 1):
        A[m.N + j, m.N + j] = masses[j]
        A[m.N + j, m.N + 2 + j] = 1.0
        A[m.N + 2 + j, : m.N] = phi[:, j]
        A[m.N + 2 + j, m.N + j] = -1.0
        rhs[m.N + 2 + j] = x[m.state_offsets[j] + 1] - deck_v[j]  # the approach velocity (0 for the riding mass)
    jumps = np.linalg.solve(A, rhs)
    assert np.max(np.abs(after[m.N : 2 * m.N] - x[m.N : 2 * m.N] - jumps[: m.N])) < 1e-12
    assert kinetic(after) < kinetic(x)
    assert after[m.state_offsets[0]] == pytest.approx(phi[:, 0] @ x[: m.N], abs=1e-14)  # put on the surface (it was 1e-9 m in)


def test_a_switch_at_a_stop_goes_to_the_vehicle_whose_guard_vanished() -> None:
    """Two quarter cars, the first leaving a pothole at a kink while the second presses lightly:
    the lift-off at the kink is the first car's, and no other switch happens there."""
    from wheelhop.model.physics.roads import Pothole

    cars = (Passage(Vehicle(), V=20.0, entry=0.5), Passage(Vehicle(m1=400.0, m2=20.0), V=20.0, entry=0.1))
    traffic = Traffic(passages=cars, road=Pothole(depth=0.03, length=1.0, edge=0.05, start=5.0), approach=10.0)
    r = simulate_crossing(SPAN, traffic, structure=CrossingStructure(N=6, kinds=("quarter-car", "quarter-car")))
    at_kink = [e for e in r.switches() if abs(e.t - 0.3) < 1e-9]
    assert [(e.name, e.vehicle) for e in at_kink] == [("lift-off", 0)]
    assert not [e for e in r.switches() if e.vehicle == 1]


def test_only_event_locating_solvers_run_a_crossing() -> None:
    from wheelhop.model import CompiledRK4, GeneralisedAlpha

    for solver in (CompiledRK4(), GeneralisedAlpha()):
        with pytest.raises(ParameterError, match="IDAS, CVODES or Exponential"):
            simulate_crossing(SPAN, Traffic(), solver=solver)


@pytest.mark.parametrize("road", ["flat", "bump"])
def test_the_default_exponential_path_against_idas(road: str) -> None:
    """The quarter car's default is the exponential integrator (the span's modes exact): against
    IDAS at rtol 1e-10, the DAF within 1e-5, the least contact force within 1e-5 of the weight, the
    same switches within 2e-5 s (measured at 20 modes: 5e-6, 5e-7 N/N, 4e-6 s over the bump; here
    8 modes and 0.1 s of free vibration, to keep it short)."""
    from wheelhop.model import Exponential

    profile = Flat() if road == "flat" else ParabolicBump(0.8, 0.08, 12.0)
    traffic = Traffic(passages=(Passage(Vehicle(), V=60 / 3.6),), road=profile, after=0.1)
    structure = CrossingStructure(N=8)
    r = simulate_crossing(Span(zeta=0.02), traffic, structure=structure)
    assert r.stats["scheme"].startswith("exponential") and r.solver["name"] == Exponential.name
    ref = simulate_crossing(Span(zeta=0.02), traffic, structure=structure, solver=IDAS(rtol=1e-10, atol=1e-12))
    assert r.amplification == pytest.approx(ref.amplification, rel=1e-5)
    weight = Parameters().static_load
    assert abs(r.signals["R"].min() - ref.signals["R"].min()) < 1e-5 * weight
    ours, theirs = [e.t for e in r.switches()], [e.t for e in ref.switches()]
    assert len(ours) == len(theirs) and (road == "flat" or ours)
    assert np.max(np.abs(np.array(ours) - np.array(theirs)), initial=0.0) < 2e-5
    # A moving mass couples the modes' inertia: Adams there.
    mass = simulate_crossing(SPAN, Traffic(passages=(Passage(MovingMass(1000.0)),)), structure=CrossingStructure(N=4, kinds=("mass",)))
    assert mass.stats["scheme"].startswith("CVODES, Adams (a moving mass")


# -- the quarter car: the fixed case is today's model --------------------------------------------------


@pytest.mark.parametrize("kmh", [5, 10, 15, 20, 25, 30])
def test_fixed_contact_reproduces_table1(kmh: float) -> None:
    """Contact fixed at mid-span, the road moving beneath: 2 N modes of the general model give the
    paper's N symmetric modes. Switch times, T_LC and the body acceleration agree with today's
    model; the even modes stay at rest; the odd modes are the paper's, less the span's sag under
    its own weight (which the crossing model leaves out)."""
    p = Parameters()
    scenario = Scenario(V=kmh / 3.6)
    paper = simulate(p, scenario, structure=Structure(N=5), solver=IDAS())
    span = Span.from_road(p.road, load_width=p.vehicle.bL)
    traffic = Traffic(passages=(Passage(p.vehicle, V=scenario.V, path="fixed"),), road=scenario.profile, duration=scenario.tmax, dt=scenario.dt)
    general = simulate_crossing(span, traffic, structure=CrossingStructure(N=10), g=p.g, solver=IDAS())
    ours, theirs = [e.t for e in general.switches()], [e.t for e in paper.switches]
    assert len(ours) == len(theirs)
    assert np.max(np.abs(np.array(ours) - np.array(theirs)), initial=0.0) < 1e-7
    t_lc = float(np.sum(np.diff(general.t) * (1.0 - general.s[:-1, 0])))
    assert t_lc == pytest.approx(paper.t_lc, abs=1e-7)
    on_grid = lambda t: np.abs(t / 1e-3 - np.round(t / 1e-3)) < 1e-6  # noqa: E731 - the output grid (no switch points)
    a, b = general.signals["body_acc"][on_grid(general.t), 0], paper.body_acc[on_grid(paper.t)]
    assert a.shape == b.shape
    assert np.max(np.abs(a - b)) < 1e-5 * np.max(np.abs(b))
    assert np.max(np.abs(general.T[:, 1::2])) < 1e-15
    r = p.road
    l = np.arange(1, 6)
    H = r.kS + r.E * r.h**3 / 12 * ((2 * l - 1) * np.pi) ** 4 / r.L**4
    sag = 4 * r.rho * p.g * r.h / ((2 * l - 1) * np.pi) / H
    assert np.max(np.abs(paper.q[-1, 2:] - (general.T[-1, 0::2] + sag))) < 1e-8


# -- energy, patch, inputs ---------------------------------------------------------------------------


@pytest.mark.parametrize("kinds", [("quarter-car",), ("sprung-mass", "force", "mass")])
def test_energy_balance_with_the_convective_work(kinds: tuple[str, ...]) -> None:
    """E(t) - E(0) = -D + W_road + W_patch + W_convective on a sine road with damping (no switch);
    the convective work is a large term, so leaving it out would fail."""
    vehicles = {"quarter-car": Vehicle(), "sprung-mass": SprungMass(c=5000.0), "force": MovingForce(5e4), "mass": MovingMass(3000.0)}
    traffic = Traffic(
        passages=tuple(Passage(vehicles[k], V=100 / 3.6, entry=0.1 * i) for i, k in enumerate(kinds)), road=Sine(0.005, 3.0), approach=10.0
    )
    r = simulate_crossing(Span(zeta=0.02), traffic, structure=CrossingStructure(N=12, kinds=kinds), solver=IDAS())
    assert not r.switches()
    E, c = r.signals["energy"], r.cumulative
    step = np.diff(E - (-c[:, 0] + c[:, 1] + c[:, 2] + c[:, 3]))
    at_stop = np.diff(r.t) == 0.0  # the two limits recorded at a stop
    residual = np.sum(step[~at_stop])
    assert abs(residual) < 1e-5 * np.max(np.abs(c))
    assert abs(r.integral("convective_work")) > 100 * abs(residual)
    # At the edges E may jump: a mass rolling onto a deflected span takes its slope's vertical
    # velocity, 1/2 m (V w_x(0))^2 (the drive's work, which the model does not carry).
    for i in np.nonzero(at_stop)[0]:
        expected = 0.0
        if "mass" in kinds and r.t[i] == pytest.approx(0.2):  # vehicle 2, the mass, enters
            w_x = np.sum(r.T[i] * SPAN.wavenumbers(12))
            expected = 0.5 * 3000.0 * (100 / 3.6 * w_x) ** 2
        if "mass" in kinds and r.t[i] == pytest.approx(0.2 + SPAN.L / (100 / 3.6)):  # and leaves
            w_x = np.sum(r.T[i] * SPAN.wavenumbers(12) * np.cos(np.arange(1, 13) * np.pi))
            expected = -0.5 * 3000.0 * (100 / 3.6 * w_x) ** 2
        assert step[i] == pytest.approx(expected, rel=1e-6, abs=1e-9 * np.max(np.abs(c)))


@pytest.mark.parametrize("law", ["uniform", "parabola", "cosine", "cosine2"])
def test_patch_load_over_the_span_edge(law: str) -> None:
    """psi_k of a patch partly on the span, against a 20001-point trapezoid of the pressure law
    times sin(k pi x / L) over the part on [0, L]; the closed form where it is all on."""
    model = build_crossing_model(CrossingStructure(N=6, pressure_law=law), Flat())
    shape = pressure_law(law)
    L, dC = 25.0, 0.3
    for xc in (-0.1, 0.05, 0.15, 3.0, L - 0.08, L + 0.1):
        xi = np.linspace(-dC / 2, dC / 2, 20001)
        x = xc + xi
        weight = shape.shape(xi, dC) * ((x >= 0) & (x <= L))
        total = np.trapezoid(shape.shape(xi, dC), xi)
        ref = [np.trapezoid(weight * np.sin(k * np.pi * x / L), xi) / total for k in range(1, 7)]
        got = np.array(model.loaded_shape(xc, dC**2, L)).ravel()
        assert np.max(np.abs(got - ref)) < 2e-6


def test_the_closed_patch_form_serves_where_no_patch_straddles_a_span_end() -> None:
    """truck-3 crossing the 25 m span: the right-hand side with every patch in its whole-patch
    closed form equals the general one (the clipped form) bit for bit while no patch is within its
    tyre radius of a span end, and differs while a patch straddles the span's start (the clipped
    integral is then not the whole patch's); the segments keep the clipped form exactly there."""
    import casadi as ca

    from wheelhop.model.physics.vehicle_library import built_in
    from wheelhop.model.solvers.crossing import crossing_problem

    car, V, entry = built_in("truck-3"), 20.0, 0.2
    traffic = Traffic(passages=(Passage(car, V=V, entry=entry),), approach=10.0)
    problem = crossing_problem(CrossingStructure(N=6).fitted(traffic.passages), traffic.profile)
    m = problem.model
    base = problem.base_vector((SPAN, 9.81), traffic)
    x = problem.initial_state((SPAN, 9.81), traffic, base)
    assert m.patched == (0, 1, 2)
    rates = {key: ca.Function("f", [m.t, m.x, m.s, m.u, m.base], [m.expressions(key)["xdot"]]) for key in ((0, 1, 2), ())}
    rate = lambda key, t: np.array(rates[key](t, x, np.ones(3), np.zeros(3), base)).ravel()  # noqa: E731
    half = [0.5 * math.sqrt(dC2) for _, dC2 in car.static_loads(9.81)]  # the static patches' half-lengths (~0.1 m)
    at = lambda position, axle=0: entry + (position + car.offsets()[axle]) / V  # noqa: E731 - when an axle's centre is there
    for t in (0.05, at(2.0), at(12.5), at(12.5, 2), at(SPAN.L + 1.0, 2)):  # every axle farther than r0 = 0.45 m from the ends
        assert np.array_equal(rate((), t), rate((0, 1, 2), t))
    straddling = at(0.5 * half[0])
    assert np.max(np.abs(rate((), straddling) - rate((0, 1, 2), straddling))) > 1e-6 * np.max(np.abs(rate((0, 1, 2), straddling)))
    # The segments of a grid over the crossing: the clipped form of axle i exactly where its centre
    # may be within r0 of an end during a step.
    h, n = 1e-3, 2000
    P = np.concatenate([base, np.zeros(3), np.ones(3), [0.0, n * h]])  # [base, u, s, t0, t1]
    keys = [key for count, key in problem.segments(P, 0.0, h, n) for _ in range(count)]
    for k in range(n):
        for i, d in enumerate(car.offsets()):
            lo, hi = V * (k * h - entry) - d, V * ((k + 1) * h - entry) - d  # the centre's positions over the step
            r0 = car.axles[i].r0
            near = any(lo - r0 - 1e-6 <= end <= hi + r0 + 1e-6 for end in (0.0, SPAN.L))
            assert (i in keys[k]) == near, (k, i)
    assert problem.segments(P, at(0.5 * half[0]) - 0.5 * h, h, 1) == [(1, (0,))]


def test_bad_inputs_name_the_field() -> None:
    with pytest.raises(ParameterError, match="zeta"):
        Span(zeta=-0.1)
    with pytest.raises(ParameterError, match="V"):
        Passage(MovingForce(), V=0.0)
    with pytest.raises(ParameterError, match="duration"):
        Traffic(passages=(Passage(path="fixed"),))
    with pytest.raises(ParameterError, match="vehicle"):
        CrossingStructure(kinds=("bus",))
    with pytest.raises(ParameterError, match="vehicles"):
        simulate_crossing(SPAN, Traffic(), structure=CrossingStructure(kinds=("force",)))
    with pytest.raises(ParameterError, match="approach"):
        from wheelhop.model.physics.roads import TabularProfile

        road = TabularProfile(np.linspace(0, 100, 101), np.zeros(101))
        simulate_crossing(SPAN, Traffic(passages=(Passage(entry=0.5),), road=road))


def test_a_bump_on_the_deck_lifts_the_quarter_car_and_names_it() -> None:
    """A convoy of two quarter cars over a deck bump: every switch is located and named with its
    vehicle, and the guard (the tyre force) vanishes there."""
    cars = (Passage(Vehicle(), V=60 / 3.6), Passage(Vehicle(), V=60 / 3.6, entry=0.4))
    traffic = Traffic(passages=cars, road=ParabolicBump(0.8, 0.08, 12.0))
    r = simulate_crossing(SPAN, traffic, structure=CrossingStructure(N=8, kinds=("quarter-car", "quarter-car")))
    owners = {e.vehicle for e in r.switches()}
    assert owners == {0, 1}
    for e in r.switches():
        i = int(np.searchsorted(r.t, e.t))
        assert abs(r.signals["R_if_contact"][i, e.vehicle]) < 1e-3 * Parameters().static_load or e.name == "touch-down"


# -- a vehicle kind defined here -----------------------------------------------------------------


@dataclass(frozen=True)
class TwinForce(Checked, CrossingVehicle):
    """Two constant forces through two contact points (each its own contact state), the second
    ``d`` behind the first."""

    P1: float = quantity(60e3, "N", "first force")
    P2: float = quantity(40e3, "N", "second force")
    d: float = quantity(0.0, "m", "distance of the second force behind the first", NONNEGATIVE)

    crossing_values: ClassVar[tuple[str, ...]] = ("P1", "P2", "d")
    contact_points: ClassVar[tuple[ContactPoint, ...]] = (ContactPoint("front"), ContactPoint("rear"))

    @classmethod
    def contact_offsets(cls, values):  # type: ignore[no-untyped-def]
        return [0.0, values["d"]]

    @classmethod
    def crossing_block(cls, values, y, points, g):  # type: ignore[no-untyped-def]
        contacts = [ContactOutput(R=values[n] + 0.0 * p.s, R_if=values[n] + 0.0 * p.s, psi=p.phi, guard=ca.SX(1.0), dz=ca.SX(0.0), road_power=ca.SX(0.0))
                    for n, p in zip(("P1", "P2"), points)]  # fmt: skip
        return VehicleBlock(ydot=ca.SX(0, 1), contacts=contacts, body=ca.SX(0.0), axle=ca.SX(0.0),
                            energy=-sum(c.R * p.wC for c, p in zip(contacts, points)), dissipation=ca.SX(0.0))  # fmt: skip

    def static_loads(self, g: float) -> list[tuple[float, float | None]]:
        return [(self.P1, None), (self.P2, None)]


@pytest.mark.parametrize("d", [0.0, 4.0])
def test_a_vehicle_kind_registered_outside_the_package_runs_through_simulate_crossing(registered, d: float) -> None:  # type: ignore[no-untyped-def]
    """A kind defined and registered here, with two contact points d apart, crosses the span as
    Frýba's series of the two forces predicts, the second entering d / V later (8 modes, 8
    terms, and the free vibration after the second leaves); its kind is its registered name."""
    registered(VEHICLES, "twin-force", TwinForce)
    V = 0.5 * SPAN.critical_speed()
    passage = Passage(TwinForce(d=d), V=V)
    assert passage.kind == "twin-force"
    r = simulate_crossing(SPAN, Traffic(passages=(passage,), after=0.1), structure=CrossingStructure(N=8, kinds=("twin-force",)), solver=IDAS())
    assert r.s.shape[1] == 2 and r.signals["R"].shape[1] == 2  # a contact state and a force per contact point
    assert r.contacts == [(0, "front"), (0, "rear")] and r.vehicle_summary(0)["min_contact_force"] == pytest.approx(40e3)
    assert r.t[-1] == pytest.approx((SPAN.L + d) / V + 0.1)  # the window ends after the rear point leaves
    np.testing.assert_allclose(r.signals["position"][:, 0] - r.signals["position"][:, 1], d, atol=1e-9 * SPAN.L)
    ref = fryba_deflection(SPAN.L / 2, r.t, 60e3, SPAN.L, SPAN.EI, SPAN.mu, V, terms=8)
    ref += fryba_deflection(SPAN.L / 2, r.t - d / V, 40e3, SPAN.L, SPAN.EI, SPAN.mu, V, terms=8)
    assert np.max(np.abs(r.w_mid - ref)) / fryba_v0(100e3, SPAN.L, SPAN.EI) < 100 * RTOL
    if d == 0.0:
        assert r.static_deflection == pytest.approx(fryba_static_sum(8) * static_midspan(100e3, SPAN.L, SPAN.EI), rel=1e-9)
    else:
        assert any(e.name == "vehicle 0 (rear) enters the span" for e in r.events)
    with pytest.raises(ParameterError, match="vehicle = 'twin-forces': must be one of quarter-car, sprung-mass, force, mass, .*twin-force"):
        CrossingStructure(kinds=("twin-forces",))


def test_hermite_peak_finds_a_cubic_maximum_between_points() -> None:
    """On a cubic the Hermite interpolant is exact: its maximum between two output points, and zero
    length steps (a switch's two limits) join nothing."""
    from wheelhop.model.solvers.crossing_result import hermite_peak

    t = np.array([0.0, 0.3, 0.3, 1.0, 2.0])
    y, dy = -((t - 0.55) ** 2) * (t + 1.0), -(2 * (t - 0.55) * (t + 1.0) + (t - 0.55) ** 2)
    value, when = hermite_peak(t, y, dy)
    fine = np.linspace(0, 2, 200001)
    f = -((fine - 0.55) ** 2) * (fine + 1.0)
    assert value[0] == pytest.approx(f.max(), abs=1e-12) and when[0] == pytest.approx(fine[np.argmax(f)], abs=1e-5)


def test_accelerations_between_points_only_where_the_step_resolves_the_modes() -> None:
    """The largest mid-span acceleration against a run at 10 us (every mode resolved): at 0.1 ms
    (the fastest mode turning 1.2 rad per step) found between points, within 2e-3 (the points
    alone 6.5585, 1.3e-3 low; between them 6.5634, against 6.5671); at 1 ms re-integrated around
    the largest points, and said so."""
    runs = {dt: force_run(0.5, 20, after=0.0, dt=dt)[1] for dt in (1e-5, 1e-4, 1e-3)}
    true = runs[1e-5].summary()["max_midspan_acceleration"]
    fine = runs[1e-4]
    assert fine.acceleration_resolved and fine.summary()["max_midspan_acceleration"] == pytest.approx(true, rel=1e-3)
    assert fine.summary()["max_midspan_acceleration"] > np.max(np.abs(fine.signals["acc_mid"]))
    coarse = runs[1e-3]
    assert not coarse.acceleration_resolved and "re-integrated" in coarse.summary()["accelerations_read"]
    # Re-integrated around the largest points (wheelhop.model.solvers.peaks; tests/model/test_peaks.py):
    # 6e-4 high, where the points alone are 9e-3 low.
    assert coarse.summary()["max_midspan_acceleration"] == pytest.approx(true, rel=2e-3)
    assert np.max(np.abs(coarse.signals["acc_mid"])) < (1 - 2e-3) * true


def test_the_moving_mass_contact_force_is_as_accurate_as_the_displacements() -> None:
    """The default solver's contact force of a moving mass against tight IDAS (rtol 1e-12): within
    1e-6 m g (measured 1.6e-7; before atol was tightened for it, 2.6e-3 m g), the deflection within
    1e-6 of its peak."""
    mass = MovingMass()
    traffic = Traffic(passages=(Passage(mass),), after=0.1)
    structure = CrossingStructure(N=20, kinds=("mass",))
    r = simulate_crossing(SPAN, traffic, structure=structure)
    assert "contact force" in r.stats["scheme"]
    ref = simulate_crossing(SPAN, traffic, structure=structure, solver=IDAS(rtol=1e-12, atol=1e-16))
    assert r.t.shape == ref.t.shape
    assert np.max(np.abs(r.signals["R"] - ref.signals["R"])) < 1e-6 * mass.weight(9.81)
    assert np.max(np.abs(r.w_mid - ref.w_mid)) < 1e-6 * ref.max_deflection


@pytest.mark.slow  # 20 s: a hundred landings (with N = 6 none has a negative right limit to catch)
def test_no_negative_contact_force_under_unilateral_contact() -> None:
    """Under unilateral contact no reported contact force is negative beyond the switch location's
    rounding (1e-4 of the weight): a mass behind a quarter car over a bump bounces on the excited
    deck, and a plastic landing after which the deck pulls away faster than g lifts off at once
    (before, the landing's right limit was recorded in contact with the force negative: here
    -28 N; at N = 20 and 0.2 s more, -293 N, 1e-2 of the weight)."""
    cars = (Passage(Vehicle(), V=80 / 3.6), Passage(MovingMass(3000.0), V=80 / 3.6, entry=0.45))
    traffic = Traffic(passages=cars, road=ParabolicBump(0.8, 0.05, 10.0), after=0.0)
    r = simulate_crossing(SPAN, traffic, structure=CrossingStructure(N=10, kinds=("quarter-car", "mass")))
    landings = [e for e in r.switches(1) if e.name == "touch-down"]
    assert len(landings) > 5
    for j, p in enumerate(cars):
        assert r.signals["R"][:, j].min() > -1e-4 * p.vehicle.weight(9.81)
    assert np.all(r.signals["R"][r.s == 0] == 0.0)


def test_leaving_at_the_last_instant_is_an_event() -> None:
    """With after = 0 the run ends as the vehicle leaves: that event is reported all the same."""
    r = simulate_crossing(SPAN, Traffic(passages=(Passage(MovingForce(P)),), after=0.0), structure=CrossingStructure(N=2, kinds=("force",)))
    leaves = [e for e in r.events if e.name.endswith("leaves the span")]
    assert len(leaves) == 1 and leaves[0].t == pytest.approx(r.t[-1], abs=1e-12)


def test_body_acceleration_peak_is_the_peak() -> None:
    """``body_acc_peak`` is max |a| on the span; the deviation from the mean is named for what it is."""
    r = simulate_crossing(SPAN, Traffic(passages=(Passage(Vehicle()),), after=0.0), structure=CrossingStructure(N=4))
    acc = r.signals["body_acc"][r.on_span(0), 0]
    s = r.vehicle_summary(0)
    assert s["body_acc_peak"] == np.max(np.abs(acc))
    assert s["body_acc_peak_deviation"] == np.max(np.abs(acc - acc.mean()))
    summary = r.summary()
    assert summary["max_deck_deflection"] >= summary["max_midspan_deflection"] > 0.0
    assert 0.0 <= summary["max_deck_deflection_x"] <= SPAN.L and r.t[0] <= summary["max_midspan_deflection_t"] <= r.t[-1]


def test_no_span_modes_is_the_rigid_road_of_the_quarter_car() -> None:
    """N = 0: the crossing model without span modes is the vehicle alone on the rigid road. The
    paper's quarter car over the paper's bump (met at 0.5 s, 100 km/h) against its own model
    (``simulate``, N = 0), both by IDAS at rtol 1e-10: the same eight switches to 1e-8 s (their
    location's tolerance, 1e-10 s, and the two models' rounding: measured within 1e-10 s); the
    default solver is Adams (no span modes count as fast), its switches within 1e-7 s (its
    default tolerances: measured within 1e-8 s)."""
    V = 100.0 / 3.6
    tight = IDAS(rtol=1e-10, atol=1e-13)
    q = simulate(Parameters(), Scenario(V=V, tmax=2.0), structure=Structure(N=0), solver=tight)
    bump = ParabolicBump(0.8, 0.15, start=20.0 + V * 0.5)
    traffic = Traffic(passages=(Passage(Vehicle(), V=V, entry=10.0),), road=bump, approach=V * 10.0 + 20.0, duration=2.0)
    r = simulate_crossing(SPAN, traffic, structure=CrossingStructure(N=0), solver=tight)
    assert r.x.shape[1] == 4 and np.all(r.signals["position"] < 0.0)
    assert [e.name for e in r.switches()] == [e.name for e in q.switches] and len(q.switches) == 8
    np.testing.assert_allclose([e.t for e in r.switches()], [e.t for e in q.switches], rtol=0.0, atol=1e-8)
    default = simulate_crossing(SPAN, traffic, structure=CrossingStructure(N=0))
    assert default.stats["scheme"].startswith("CVODES, Adams")
    np.testing.assert_allclose([e.t for e in default.switches()], [e.t for e in q.switches], rtol=0.0, atol=1e-7)
