"""The vehicle with axles against independent references: the half car's M and K typed by hand, its
natural frequencies, the decoupled half car as two quarter cars, the one-axle vehicle as the quarter
car, the static axle loads by hand."""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np
import pytest
import scipy.linalg
from reference_half_car import CAR, A, B, hand_matrices

from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.axles import AXLE_KINDS, Axle, AxleVehicle, axle_vehicle
from wheelhop.model.physics.crossing import CrossingStructure, build_crossing_model
from wheelhop.model.physics.parameters import Vehicle
from wheelhop.model.physics.roads import Flat, ParabolicBump
from wheelhop.model.physics.span import Span
from wheelhop.model.physics.vehicle_library import AXLE_LIBRARY, built_in, half_car
from wheelhop.model.physics.vehicles import VEHICLES, Passage
from wheelhop.model.solvers.crossing import crossing_problem, simulate_crossing
from wheelhop.model.solvers.idas import IDAS
from wheelhop.model.traffic import Traffic

G = 9.81
EPS = np.finfo(float).eps


def test_the_kinds_and_the_library() -> None:
    # One kind for every axle count; the count is the shape, and the shape the structure.
    assert type(CAR).__name__ == "AxleVehicle2" and Passage(CAR).kind == "axles" and Passage(CAR).shape == (2,)
    assert AXLE_KINDS == ("axles",) and VEHICLES["axles"] is AxleVehicle and "axles-2" not in VEHICLES
    assert [AxleVehicle.of_shape((n,)).n_axles for n in (1, 5, 9)] == [1, 5, 9]
    with pytest.raises(ParameterError, match="1 <= n <= 9"):
        AxleVehicle.of_shape((10,))
    assert CrossingStructure(kinds=("axles",), shapes=((3,),)).classes[0].n_axles == 3
    with pytest.raises(ParameterError, match="one shape per kind"):
        CrossingStructure(kinds=("axles",), shapes=((3,), (2,)))
    truck = built_in("truck-3")
    with pytest.raises(ParameterError, match="shapes this problem was built for"):  # a 3-axle truck on the 2-axle structure
        simulate_crossing(Span(), Traffic(passages=(Passage(truck),)), structure=CrossingStructure(N=2, kinds=("axles",), shapes=((2,),)))
    assert set(AXLE_LIBRARY.names()) == {"half-car", "truck-2", "truck-3", "tractor-semitrailer"}
    assert [v.n_axles for v in (built_in("half-car"), built_in("truck-2"), built_in("truck-3"))] == [2, 2, 3]
    with pytest.raises(ParameterError, match="strictly decreasing"):
        axle_vehicle(axles=(Axle(position=-1.0), Axle(position=1.0)))
    with pytest.raises(ParameterError, match="axle_vehicle"):
        AxleVehicle()
    with pytest.raises(ParameterError, match="from 1 to 9"):
        axle_vehicle(axles=())
    with pytest.raises(ParameterError, match="static tyre deflection"):
        axle_vehicle(axles=(Axle(k_tyre=1e4),))


def _jacobian(vehicle: AxleVehicle) -> np.ndarray:
    """The crossing model's Jacobian of the vehicle's state derivative with respect to its states,
    the vehicle in contact off the span (a rigid deck)."""
    passage = Passage(vehicle)
    model = build_crossing_model(CrossingStructure(N=2).fitted((passage,)), Flat())
    problem = crossing_problem(CrossingStructure(N=2).fitted((passage,)), Flat())
    base = problem.base_vector((Span(), G), Traffic(passages=(Passage(vehicle, V=20.0, entry=5.0),), approach=200.0))
    f = ca.Function("J", [model.t, model.x, model.s, model.base], [ca.jacobian(model.xdot, model.x)])
    Jac = np.array(f(0.0, np.zeros(model.nx), np.ones(model.nc), base))
    o = model.state_offsets[0]
    return Jac[o:, o:]


def test_the_half_cars_matrices_typed_by_hand() -> None:
    """The model's matrices and the linearised crossing block on a rigid deck, both against M, C, K
    typed by hand: the block is [[0, I], [-M^-1 K, -M^-1 C]]."""
    M, C, K = hand_matrices()
    Mm, Cm, Km = CAR.matrices()
    np.testing.assert_array_equal(Mm, M)
    np.testing.assert_allclose(Km, K, rtol=4 * EPS, atol=0.0)
    np.testing.assert_allclose(Cm, C, rtol=4 * EPS, atol=0.0)
    Jac = _jacobian(CAR)
    n = 4
    np.testing.assert_array_equal(Jac[:n, :n], 0.0)
    np.testing.assert_array_equal(Jac[:n, n:], np.eye(n))
    scale = np.abs(np.linalg.solve(M, K)).max()
    np.testing.assert_allclose(Jac[n:, :n], -np.linalg.solve(M, K), rtol=0.0, atol=16 * EPS * scale)
    np.testing.assert_allclose(Jac[n:, n:], -np.linalg.solve(M, C), rtol=0.0, atol=16 * EPS * np.abs(np.linalg.solve(M, C)).max())


def test_natural_frequencies_are_the_hand_matrices_eigenvalues() -> None:
    M, _, K = hand_matrices()
    expected = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True)) / (2.0 * math.pi)
    np.testing.assert_allclose(CAR.natural_frequencies(), np.sort(expected), rtol=1e-12)


def test_static_axle_loads_by_hand() -> None:
    """Two axles: the lever rule, W_f = M g b / l + m_f g. Three axles of equal stiffness at
    (2, -1, -2) m (statically indeterminate): with equal springs the body's loads are
    M g (9 + a_i) / 26, from sum k (z + a theta) = M g and sum a k (z + a theta) = 0."""
    l = A - B
    loads = [W for W, _ in CAR.static_loads(G)]
    assert loads[0] == pytest.approx(1400.0 * G * (-B) / l + 40.0 * G, rel=1e-13)
    assert loads[1] == pytest.approx(1400.0 * G * A / l + 55.0 * G, rel=1e-13)
    assert CAR.weight(G) == pytest.approx((1400.0 + 95.0) * G, rel=1e-13)
    three = axle_vehicle(
        mass=20e3, pitch_inertia=5e4, axles=tuple(Axle(position=p, mass=600.0, k_suspension=5e5, k_tyre=2e6) for p in (2.0, -1.0, -2.0))
    )
    np.testing.assert_allclose([W for W, _ in three.static_loads(G)], 20e3 * G * np.array([11.0, 8.0, 7.0]) / 26.0 + 600.0 * G, rtol=1e-13)
    # The patch is the tyre's at its static deflection, as the quarter car's.
    W, dC2 = CAR.static_loads(G)[0]
    dz = W / 250e3
    assert dC2 == pytest.approx(4.0 * (2.0 * 0.3 * dz - dz * dz), rel=1e-13)


def test_the_static_state_is_at_rest() -> None:
    """At the static state on a rigid deck every state derivative of the vehicle is zero."""
    structure = CrossingStructure(N=2).fitted((Passage(CAR),))
    model, problem = build_crossing_model(structure, Flat()), crossing_problem(structure, Flat())
    traffic = Traffic(passages=(Passage(CAR, V=20.0, entry=5.0),), approach=200.0, duration=1.0)
    base = problem.base_vector((Span(), G), traffic)
    x = problem.initial_state((Span(), G), traffic, base)
    xdot = np.array(ca.Function("f", [model.t, model.x, model.s, model.u, model.base], [model.xdot])(0.0, x, np.ones(model.nc), 0.0, base)).ravel()
    assert np.max(np.abs(xdot[model.state_offsets[0] :])) < 64 * EPS * G


def _run(vehicles: tuple, entries: tuple, N: int = 6, solver=None):  # type: ignore[no-untyped-def]
    traffic = Traffic(passages=tuple(Passage(v, V=20.0, entry=e) for v, e in zip(vehicles, entries)), road=ParabolicBump(0.5, 0.06, start=8.0),
                      approach=5.0, after=0.1)  # fmt: skip
    kinds = tuple(Passage(v).kind for v in vehicles)
    return simulate_crossing(Span(), traffic, structure=CrossingStructure(N=N, kinds=kinds), solver=solver)


def test_the_one_axle_vehicle_is_the_quarter_car() -> None:
    """The paper's quarter car and the one-axle vehicle of its values over a deck bump, with
    lift-off: the same forces, deflections and switches, to rounding."""
    q = Vehicle()
    one = axle_vehicle(mass=q.m1, pitch_inertia=1000.0, axles=(Axle(0.0, q.m2, q.k1, q.c1, q.k2, q.c2, q.r0, q.bL),))
    a, b = _run((q,), (0.3,)), _run((one,), (0.3,))
    assert a.switches() and len(a.events) == len(b.events)
    np.testing.assert_allclose([e.t for e in b.events], [e.t for e in a.events], rtol=0.0, atol=1e-12)
    assert np.max(np.abs(b.signals["R"] - a.signals["R"])) < 1e-12 * q.m1 * G * 1e3
    assert np.max(np.abs(b.w_mid - a.w_mid)) < 1e-9 * np.max(np.abs(a.w_mid))
    assert np.max(np.abs(b.x[:, -2])) == 0.0 and np.max(np.abs(b.x[:, -5])) == 0.0  # the pitch stays at rest


def test_the_decoupled_half_car_is_two_quarter_cars() -> None:
    """With J = M a b the body above each axle moves as a quarter car of mass M b / l (front) and
    M a / l (rear): the half car against two quarter cars on the same span, the rear one entering
    l / V later, over a deck bump that lifts the wheels. The two runs integrate different
    coordinates of the same equations, so they differ by the integrator's error (measured: 5e-7 W
    at IDAS's rtol 1e-8, 3e-9 W at 1e-10): at rtol 1e-10 the bounds below hold with a margin of 30."""
    car = half_car()
    a, b = car.axles[0].position, -car.axles[1].position
    l, M = a + b, car.mass
    ax = car.axles[0]
    front = Vehicle(m1=M * b / l, k1=ax.k_suspension, c1=ax.c_suspension, m2=ax.mass, k2=ax.k_tyre, c2=ax.c_tyre, r0=ax.r0, bL=ax.bL)
    rear = dataclasses.replace(front, m1=M * a / l)
    tight = IDAS(rtol=1e-10, atol=1e-13)
    h = _run((car,), (0.3,), solver=tight)
    q = _run((front, rear), (0.3, 0.3 + l / 20.0), solver=tight)
    hs, qs = h.switches(), q.switches()
    assert len(hs) >= 2 and {e.contact for e in hs} == {"axle 1", "axle 2"}  # both axles lift off
    assert [(e.name, int(e.contact[-1]) - 1) for e in hs] == [(e.name, e.vehicle) for e in qs]
    np.testing.assert_allclose([e.t for e in hs], [e.t for e in qs], rtol=0.0, atol=1e-9)
    W = car.weight(G)
    assert np.max(np.abs(h.signals["R"] - q.signals["R"])) < 1e-7 * W
    assert np.max(np.abs(h.w_mid - q.w_mid)) < 1e-7 * np.max(np.abs(q.w_mid))


def test_the_per_axle_summary() -> None:
    """The summary's per-axle figures from the run's own signals and events: the half car's pitch
    acceleration against the pitch rate's finite difference, each axle's lift-offs as its events,
    its time in flight as the output points out of contact."""
    r = _run((half_car(),), (0.3,))
    summary = r.summary()["vehicles"][0]
    axles = summary["axles"]
    assert [a["name"] for a in axles] == ["axle 1", "axle 2"]
    o = 2 * r.N
    t, first = np.unique(r.t, return_index=True)
    pitch = half_car().pitch_acceleration(r.x[first, o:])
    rate = r.x[first, o + 5]  # theta'
    np.testing.assert_allclose(np.gradient(rate, t)[5:-5], pitch[5:-5], rtol=0.0, atol=0.02 * np.max(np.abs(pitch)))
    assert summary["pitch_acc_rms"] > 0.0
    for c, a in enumerate(axles):
        lifts = [e.t for e in r.switches(0) if e.contact == a["name"] and e.name == "lift-off"]
        assert a["lift_offs"] == len(lifts) >= 1 and a["first_lift_off"] == lifts[0]
        flight = np.mean(r.s[first, c] < 0.5) * (t[-1] - t[0])
        assert a["t_lc"] == pytest.approx(flight, abs=3 * len(lifts) * 1e-3)
        assert a["Q_min"] == pytest.approx(0.0, abs=1e-6 * half_car().weight(G)) and a["Q_rms"] > 0.5 * half_car().static_loads(G)[c][0]
