"""Frequency responses of vehicles with axles: the decoupled half car against the quarter car's
transfer typed by hand with the exact wheelbase delay, the modes' labels, a time-domain run on a
sine road, and the random-road RMS with correlated inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelhop.model.axle_frequency import frequency_response, modes, random_road_rms
from wheelhop.model.physics.crossing import CrossingStructure
from wheelhop.model.physics.roads import Sine
from wheelhop.model.physics.span import Span
from wheelhop.model.physics.vehicle_library import built_in, half_car
from wheelhop.model.physics.vehicles import Passage
from wheelhop.model.solvers.crossing import simulate_crossing
from wheelhop.model.solvers.idas import IDAS
from wheelhop.model.traffic import Traffic

V = 20.0


def quarter_car_body(m1, k1, c1, m2, k2, c2, w):  # type: ignore[no-untyped-def]
    """The quarter car's body displacement per unit road height, typed by hand (down positive,
    the ground at -height): [[k1 + j w c1 - w^2 m1, -(k1 + j w c1)], [-(k1 + j w c1), k1 + k2 + j w
    (c1 + c2) - w^2 m2]] (u1, u2) = (0, -(k2 + j w c2))."""
    s, t = k1 + 1j * w * c1, k2 + 1j * w * c2
    A = np.array([[s - w**2 * m1, -s], [-s, s + t - w**2 * m2]])
    return np.linalg.solve(A, np.array([0.0, -t]))[0]


def test_the_decoupled_half_car_is_two_delayed_quarter_cars() -> None:
    """J = M a b: the centre of gravity's acceleration is (b/l) front + (a/l) rear, each point a
    quarter car of mass M b / l, M a / l, the rear one e^{-j omega l / V} later (exact delay: a
    Pade approximation would miss by far at l omega / V ~ 10)."""
    car = half_car()
    a, b = car.axles[0].position, -car.axles[1].position
    l, M, x = a + b, car.mass, car.axles[0]
    f = np.linspace(0.2, 25.0, 60)
    r = frequency_response(car, f, V)
    for k, fk in enumerate(f):
        w = 2 * math.pi * fk
        front = quarter_car_body(M * b / l, x.k_suspension, x.c_suspension, x.mass, x.k_tyre, x.c_tyre, w)
        rear = quarter_car_body(M * a / l, x.k_suspension, x.c_suspension, x.mass, x.k_tyre, x.c_tyre, w) * np.exp(-1j * w * l / V)
        expected = -(w**2) * (b * front + a * rear) / l
        assert abs(r.body_acc[k] - expected) <= 1e-10 * abs(expected)
        assert abs(r.point_acc(a)[k] + w**2 * front) <= 1e-10 * abs(w**2 * front)
    assert r.delays == pytest.approx([0.0, l / V], abs=1e-15)


def test_the_modes_are_labelled() -> None:
    labels = [label for _, label in modes(built_in("truck-2"))]
    assert sorted(labels) == ["axle 1 hop", "axle 2 hop", "bounce", "pitch"]
    freqs = [f for f, _ in modes(built_in("truck-2"))]
    assert freqs == pytest.approx(built_in("truck-2").natural_frequencies(), rel=1e-10)
    assert "trailer pitch" in [label for _, label in modes(built_in("tractor-semitrailer"))]


def test_a_sine_road_in_the_time_domain() -> None:
    """truck-2 on a rigid road (kept on the approach), a 1 mm sine of 4 m wavelength at 20 m/s
    (5 Hz), bonded: after the transient, the body's acceleration at the centre of gravity has
    the amplitude and phase of the frequency response (least-squares fit of a sine over the last 6 s of 30 s)."""
    car = built_in("truck-2")
    amplitude, wavelength = 1e-3, 4.0
    traffic = Traffic(passages=(Passage(car, V=V, entry=40.0),), road=Sine(amplitude, wavelength), approach=V * 40.0 + 10.0, duration=30.0, dt=5e-3)
    r = simulate_crossing(
        Span(), traffic, structure=CrossingStructure(N=1, kinds=(Passage(car).kind,), contact="bonded"), solver=IDAS(rtol=1e-10, atol=1e-13)
    )
    w = 2 * math.pi * V / wavelength
    late = r.t > 24.0  # the body modes' transient (damping ratio ~ 3 %) has decayed (measured: 4e-7 of |H| left)
    t, acc = r.t[late], r.signals["body_acc"][late, 0]
    # The front axle reads h = A sin(2 pi (xi0 + V t) / lambda), xi0 = 10 m.
    phase0 = 2 * math.pi * 10.0 / wavelength
    basis = np.column_stack([np.sin(w * t + phase0), np.cos(w * t + phase0), np.ones_like(t)])
    coef = np.linalg.lstsq(basis, acc, rcond=None)[0]
    H = frequency_response(car, np.array([V / wavelength]), V).body_acc[0] * amplitude  # acc = Im(H A e^{j(w t + phase0)})
    assert abs(coef[0] - H.real) < 1e-5 * abs(H) and abs(coef[1] - H.imag) < 1e-5 * abs(H)


def test_the_random_road_rms_uses_the_correlated_inputs() -> None:
    """The decoupled half car's CG acceleration RMS against the integral of the delayed quarter
    cars' closed form, and against the uncorrelated sum (which differs)."""
    car = half_car()
    a, b = car.axles[0].position, -car.axles[1].position
    l, M, x = a + b, car.mass, car.axles[0]
    got = random_road_rms(car, V, 64e-6, 0.5, 30.0, 4000)["body_acc"]
    f = np.linspace(0.5, 30.0, 4000)
    w = 2 * math.pi * f
    front = np.array([quarter_car_body(M * b / l, x.k_suspension, x.c_suspension, x.mass, x.k_tyre, x.c_tyre, wk) for wk in w]) * w**2
    rear = np.array([quarter_car_body(M * a / l, x.k_suspension, x.c_suspension, x.mass, x.k_tyre, x.c_tyre, wk) for wk in w]) * w**2
    S = 64e-6 * (f / V / 0.1) ** -2 / V
    coherent = np.sqrt(np.trapezoid(np.abs(b * front + a * rear * np.exp(-1j * w * l / V)) ** 2 / l**2 * S, f))
    incoherent = np.sqrt(np.trapezoid((np.abs(b * front) ** 2 + np.abs(a * rear) ** 2) / l**2 * S, f))
    assert got == pytest.approx(coherent, rel=1e-10)
    assert abs(got - incoherent) > 0.05 * incoherent
