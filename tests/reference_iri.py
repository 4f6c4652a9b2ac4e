"""References for the IRI (used by tests/analysis/test_iri.py and docs/validation_checks.py): the
golden car's steady response to a sine, by hand, and the synthetic five-sine profile driven by
wheelhop's own simulator as the golden car."""

from __future__ import annotations

import math

import numpy as np

from wheelhop.analysis.studies.iri import GoldenCar, smooth
from wheelhop.model import Bonded, Parameters, Scenario, Structure, simulate
from wheelhop.model.physics.roads import TabularProfile


def relative_response(car: GoldenCar, omega: float) -> complex:
    """(z_s - z_u) / y for the golden car at omega, from its two equations by hand."""
    k1, k2, mu, c = car.kt, car.ks, car.mu, car.cs
    s = 1j * omega
    # s^2 zs + (c s + k2)(zs - zu) = 0 ;  mu s^2 zu - (c s + k2)(zs - zu) + k1 (zu - y) = 0
    M = np.array([[s**2 + c * s + k2, -(c * s + k2)], [-(c * s + k2), mu * s**2 + c * s + k2 + k1]])
    zs, zu = np.linalg.solve(M, np.array([0.0, k1]))
    return complex(zs - zu)


def sine_iri(car: GoldenCar, amplitude: float, wavelength: float, dx: float) -> float:
    """The IRI [mm/m] of a sampled sine in steady state: RS = |H_rel(j w)| |slope|, the mean of |cos|
    is 2/pi, and the profile is linear between samples (the secant slope: sinc^2(k dx / 2))."""
    k = 2 * math.pi / wavelength
    sinc = math.sin(k * dx / 2) / (k * dx / 2)
    return 1e3 * (2 / math.pi) * abs(relative_response(car, k * car.iri_speed)) * amplitude * k * sinc**2


def five_sines(dx: float = 0.05, length: float = 300.0) -> tuple[np.ndarray, np.ndarray]:
    """A synthetic profile (x, z) [m]: five sines of 3-21 m at 4 mm with random phases (seed 3),
    faded in over 20-30 m so that the car starts on a zero slope."""
    x = np.arange(0.0, length + dx / 2, dx)
    rng = np.random.default_rng(3)
    z = np.zeros_like(x)
    for lam in (3.0, 5.0, 8.0, 13.0, 21.0):
        z += 0.004 * np.sin(2 * math.pi * x / lam + rng.uniform(0, 2 * math.pi))
    z *= np.clip((x - 20.0) / 10.0, 0.0, 1.0)
    return x, z


def simulated_iri(x: np.ndarray, z: np.ndarray) -> float:
    """The IRI [mm/m] of the profile from wheelhop's simulator driving the golden car (m1 = 250 kg;
    rigid road; bonded; no tyre damping) over the smoothed profile: integral |u1' - u2'| dt / length."""
    car = GoldenCar()
    dx = float(x[1] - x[0])
    p = smooth(z, dx, car.base)
    m1 = 250.0
    params = Parameters().with_values(m1=m1, k1=car.ks * m1, c1=car.cs * m1, m2=car.mu * m1, k2=car.kt * m1, c2=0.0)
    scenario = Scenario(V=car.iri_speed, tmax=(p.size - 1) * dx / car.iri_speed, dt=2e-4, road=TabularProfile(x[: p.size], p))
    result = simulate(params, scenario, structure=Structure(N=0), contact=Bonded())
    return float(1e3 * np.trapezoid(np.abs(result.qd[:, 0] - result.qd[:, 1]), result.t) / ((p.size - 1) * dx))
