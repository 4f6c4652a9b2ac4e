"""Vehicles with axles on the roads: a bridge crossing against a modal solve_ivp reference written
here (bonded tyres with their uniform patches, the axles entering one after the other), the energy
balance with the convective work, and a rigid road with lift-off per axle against a solve_ivp
reference with per-axle switching."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from wheelhop.model.physics.crossing import CrossingStructure
from wheelhop.model.physics.roads import ParabolicBump, Sine
from wheelhop.model.physics.span import Span
from wheelhop.model.physics.vehicle_library import built_in
from wheelhop.model.physics.vehicles import Passage
from wheelhop.model.solvers.crossing import simulate_crossing
from wheelhop.model.solvers.idas import IDAS
from wheelhop.model.traffic import Traffic

G = 9.81
V = 20.0


def axle_arrays(car):  # type: ignore[no-untyped-def]
    f = lambda name: np.array([getattr(a, name) for a in car.axles])  # noqa: E731
    return f("position"), f("mass"), f("k_suspension"), f("c_suspension"), f("k_tyre"), f("c_tyre"), f("r0")


def vehicle_rates(car, y, ground, ground_rate, contact):  # type: ignore[no-untyped-def]
    """The vehicle's state derivative and tyre forces, written from the free-body diagrams: y = (z,
    theta, u, z', theta', u'), ground = deck + road under each axle (down positive)."""
    a, m, ks, cs, kt, ct, _ = axle_arrays(car)
    n = len(a)
    z, th, u, dz, dth, du = y[0], y[1], y[2 : 2 + n], y[2 + n], y[3 + n], y[4 + n :]
    S = ks * (z + a * th - u) + cs * (dz + a * dth - du)
    defl, rate = u - ground, du - ground_rate
    R_if = kt * defl + ct * rate
    R = np.where(contact, R_if, 0.0)
    acc = np.concatenate([[G - S.sum() / car.mass, -(a * S).sum() / car.pitch_inertia], G + (S - R) / m])
    return np.concatenate([y[n + 2 :], acc]), R, R_if, defl


def test_a_bridge_crossing_against_a_modal_reference() -> None:
    """truck-3 (three axles, a tandem) crossing the 25 m span with 4 modes and 2 % damping over a
    sine road, tyres bonded: the model against a modal ODE written here (the uniform patch's load
    in closed form, the deck's rate with its convective term), integrated by DOP853 between the
    axles' entries and exits, from the model's own initial state. Both integrate the same
    equations, so they agree to the solvers' tolerances (IDAS rtol 1e-8: bounds 100 rtol)."""
    car = built_in("truck-3")
    span, N = Span(zeta=0.02), 4
    road = Sine(0.004, 4.0)
    traffic = Traffic(passages=(Passage(car, V=V, entry=0.2),), road=road, approach=10.0, after=0.2)
    r = simulate_crossing(span, traffic, structure=CrossingStructure(N=N, kinds=(Passage(car).kind,), contact="bonded"), solver=IDAS())
    a, *_, r0 = axle_arrays(car)
    d = a[0] - a
    L, kappa, omega = span.L, span.wavenumbers(N), span.frequencies(N)
    damping, modal_mass = 2.0 * span.damping_ratios(N) * omega, 0.5 * span.mu * L
    nv = 2 * (len(a) + 2)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        T, Td, yv = y[:N], y[N : 2 * N], y[2 * N :]
        x = -V * 0.2 + V * t - d
        on = (x >= 0.0) & (x <= L)
        phi = np.where(on[:, None], np.sin(np.outer(x, kappa)), 0.0)
        dphi = np.where(on[:, None], kappa * np.cos(np.outer(x, kappa)), 0.0)
        xi = x + 10.0
        h = np.where(xi >= 0.0, 0.004 * np.sin(2 * math.pi * xi / 4.0), 0.0)
        dh = np.where(xi >= 0.0, 0.004 * 2 * math.pi / 4.0 * np.cos(2 * math.pi * xi / 4.0), 0.0)
        ground = phi @ T - h
        ground_rate = phi @ Td + V * dphi @ T - V * dh
        dyv, R, _, defl = vehicle_rates(car, yv, ground, ground_rate, np.ones(len(a), bool))
        half = 0.5 * np.sqrt(np.maximum(4.0 * np.maximum(2.0 * r0 * defl - defl**2, 0.0), 1e-16))
        lo, hi = np.maximum(-half, -x), np.minimum(half, L - x)
        psi = np.where((hi > lo)[:, None], (np.cos(np.outer(x + lo, kappa)) - np.cos(np.outer(x + hi, kappa))) / (2.0 * half[:, None] * kappa), 0.0)
        Tdd = -damping * Td - omega**2 * T + psi.T @ R / modal_mass
        return np.concatenate([Td, Tdd, dyv])

    t, first = np.unique(r.t, return_index=True)
    stops = sorted({0.2 + di / V for di in d} | {0.2 + (L + di) / V for di in d} | {t[-1]})
    y, ref = r.x[0], [r.x[0]]
    start = 0.0
    for stop in stops:
        inside = t[(t > start) & (t <= stop)]
        sol = solve_ivp(rhs, (start, stop), y, method="DOP853", t_eval=inside, rtol=1e-11, atol=1e-14, dense_output=True)
        ref += list(sol.y.T)
        y, start = sol.sol(stop), stop
    ref = np.array(ref)
    assert ref.shape == (t.size, 2 * N + nv)
    X = r.x[first]
    w_mid = ref[:, :N] @ np.sin(kappa * L / 2.0)
    assert np.max(np.abs(r.w_mid[first] - w_mid)) < 100 * IDAS().rtol * np.max(np.abs(w_mid))
    scale = np.max(np.abs(ref[:, 2 * N :]), axis=0)
    assert np.all(np.max(np.abs(X[:, 2 * N :] - ref[:, 2 * N :]), axis=0) <= 100 * IDAS().rtol * scale + 1e-12)
    assert np.max(np.abs(r.w_mid)) > 1e-3  # the span is loaded
    np.testing.assert_allclose(np.diff(r.signals["position"][0]), -np.diff(d), rtol=1e-12)  # each axle d_i behind the front


def test_energy_balance_with_the_convective_work() -> None:
    """E(t) - E(0) = -D + W_road + W_patch + W_convective for truck-2 over a damped span and a sine
    road (bonded, no switch); the convective work is large, so leaving it out would fail."""
    car = built_in("truck-2")
    traffic = Traffic(passages=(Passage(car, V=25.0, entry=0.1),), road=Sine(0.004, 3.0), approach=10.0)
    r = simulate_crossing(Span(zeta=0.02), traffic, structure=CrossingStructure(N=8, kinds=(Passage(car).kind,), contact="bonded"), solver=IDAS())
    E, c = r.signals["energy"], r.cumulative
    step = np.diff(E - (-c[:, 0] + c[:, 1] + c[:, 2] + c[:, 3]))
    residual = np.sum(step)
    assert abs(residual) < 1e-5 * np.max(np.abs(c))
    assert abs(r.integral("convective_work")) > 100 * abs(residual)


@pytest.mark.parametrize("N", [0, 1])
def test_a_rigid_road_with_lift_off_per_axle_against_a_reference(N: int) -> None:
    """truck-2 over a 6 cm bump on a rigid road (N = 0: no span modes, the vehicle alone, as
    ``axle_setup`` runs the rigid road; N = 1: kept on the approach of a span, off which the deck
    is rigid), unilateral tyres: both axles lift off, each on its own, the rear one V / l later. The
    model against the vehicle's ODE written here with one contact state per axle, switched at
    events by solve_ivp (lift-off at R = 0, touch-down when the tyre is compressed and pressing);
    both to tolerance 1e-10."""
    car = built_in("truck-2")
    a, *_ = axle_arrays(car)
    d = a[0] - a
    start, length, height = 20.0 + V * 0.2, 0.5, 0.06
    traffic = Traffic(passages=(Passage(car, V=V, entry=10.0),), road=ParabolicBump(length, height, start=start), approach=V * 10.0 + 20.0,
                      duration=1.2)  # fmt: skip
    r = simulate_crossing(Span(), traffic, structure=CrossingStructure(N=N, kinds=(Passage(car).kind,)), solver=IDAS(rtol=1e-10, atol=1e-13))
    assert np.all(r.signals["position"] < 0.0) and r.x.shape[1] == 2 * N + 8  # never on the span; the modes' states, then the vehicle's
    y_of = r.x[:, 2 * N :]

    def ground(t: float) -> tuple[np.ndarray, np.ndarray]:
        xi = 20.0 - d + V * t
        e = 2.0 * (xi - start) / length - 1.0
        inside = (xi >= start) & (xi <= start + length)
        return -np.where(inside, height * (1 - e * e), 0.0), -np.where(inside, height * (-2 * e) * 2 / length * V, 0.0)

    def guards(t: float, y: np.ndarray, contact: np.ndarray) -> np.ndarray:
        _, _, R_if, defl = vehicle_rates(car, y, *ground(t), contact)
        return np.where(contact, R_if, np.minimum(np.array([x.k_tyre for x in car.axles]) * defl, R_if))

    contact = np.ones(2, bool)
    t_end, y, t0 = 1.2, y_of[0], 0.0
    kinks = sorted({(start - 20.0 + di) / V for di in d} | {(start + length - 20.0 + di) / V for di in d})
    switches: list[tuple[float, int, str]] = []
    T = []
    while t0 < t_end:
        now = contact.copy()
        events = []
        for i in range(2):
            ev = lambda t, y, i=i, c=now: guards(t, y, c)[i]  # noqa: E731
            ev.terminal, ev.direction = True, (-1.0 if contact[i] else 1.0)
            events.append(ev)
        stop = min([k for k in kinks if k > t0 + 1e-12] + [t_end])
        sol = solve_ivp(lambda t, y, c=now: vehicle_rates(car, y, *ground(t), c)[0], (t0, stop), y, method="DOP853", events=events,
                        rtol=1e-11, atol=1e-14, dense_output=True)  # fmt: skip
        T.append(sol)
        hit = [(te[0], i) for i, te in enumerate(sol.t_events) if te.size]
        if hit:
            te, i = min(hit)
            switches.append((te, i, "lift-off" if contact[i] else "touch-down"))
            contact[i] = not contact[i]
            y, t0 = sol.sol(te), te
        else:
            y, t0 = sol.sol(stop), stop
    got = [(e.t, int(e.contact[-1]) - 1, e.name) for e in r.switches()]
    assert {i for _, i, name in switches if name == "lift-off"} == {0, 1}  # each axle lifts off
    assert [(i, n) for _, i, n in got] == [(i, n) for _, i, n in switches]
    np.testing.assert_allclose([g[0] for g in got], [s[0] for s in switches], rtol=0.0, atol=1e-9)
    # The states at the output points, from the pieces of the reference.
    scale = np.max(np.abs(y_of), axis=0)
    for k in range(0, r.t.size, 50):
        piece = next(s for s in T if s.t[0] <= r.t[k] <= s.t[-1])
        assert np.all(np.abs(y_of[k] - piece.sol(r.t[k])) <= 1e-6 * scale)


def test_the_paper_road_fixed_vehicle_loads_the_beam_at_each_axle() -> None:
    """The paper's deformable road (its beam on the Kelvin foundation), truck-2 fixed with its
    centre of gravity above mid-span and the road moving beneath: axle i loads the beam at
    L/2 + a_i, the rear axle meets the bump (l / V) later than the front, and before the bump the
    vehicle and the beam stay at their static state (so the static loads sit where the dynamic
    ones do)."""
    from wheelhop.model.physics.parameters import Road

    car = built_in("truck-2")
    a, *_ = axle_arrays(car)
    span = Span.from_road(Road())
    traffic = Traffic(passages=(Passage(car, V=V, path="fixed"),), road=ParabolicBump(0.5, 0.02, start=10.0), duration=1.2)
    r = simulate_crossing(span, traffic, structure=CrossingStructure(N=10, kinds=(Passage(car).kind,)), solver=IDAS())
    np.testing.assert_allclose(r.signals["position"], np.broadcast_to(span.L / 2 + a, r.signals["position"].shape), rtol=0.0, atol=1e-12)
    xi = V * r.t[:, None] - (a[0] - a)  # the road under each axle: the rear one l later
    e = 2.0 * (xi - 10.0) / 0.5 - 1.0
    np.testing.assert_allclose(r.signals["rC"], -np.where((xi >= 10.0) & (xi <= 10.5), 0.02 * (1 - e * e), 0.0), rtol=0.0, atol=1e-9 * 0.02)
    assert np.min(r.signals["rC"]) < -0.019
    before = r.t < 10.0 / V - 0.01
    assert np.max(np.abs(r.x[before] - r.x[0])) < 1e-9 * np.max(np.abs(r.x[0]))
    assert np.max(np.abs(r.x[~before] - r.x[0])) > 1e-4  # and the bump moves it
