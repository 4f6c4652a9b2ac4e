"""A 4-DOF half car with distinct values everywhere, and its M, C, K typed by hand (the tests'
independent reference)."""

from __future__ import annotations

import numpy as np

from wheelhop.model.physics.axles import Axle, axle_vehicle

# A half car with distinct values everywhere (nothing symmetric to hide a swapped index).
A, B = 1.1, -1.6
CAR = axle_vehicle(mass=1400.0, pitch_inertia=2100.0, axles=(
    Axle(position=A, mass=40.0, k_suspension=30e3, c_suspension=2e3, k_tyre=250e3, c_tyre=100.0, r0=0.3),
    Axle(position=B, mass=55.0, k_suspension=25e3, c_suspension=1.5e3, k_tyre=280e3, c_tyre=150.0, r0=0.32),
))  # fmt: skip


def hand_matrices() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, C, K of the 4-DOF half car in (z, theta, u_f, u_r), typed from the free-body diagrams:
    the suspension strokes z + a theta - u, down positive, theta nose down."""
    m, J, mf, mr = 1400.0, 2100.0, 40.0, 55.0
    kf, kr, cf, cr, ktf, ktr, ctf, ctr = 30e3, 25e3, 2e3, 1.5e3, 250e3, 280e3, 100.0, 150.0
    a, b = A, -B
    M = np.diag([m, J, mf, mr])
    K = np.array([
        [kf + kr, kf * a - kr * b, -kf, -kr],
        [kf * a - kr * b, kf * a**2 + kr * b**2, -kf * a, kr * b],
        [-kf, -kf * a, kf + ktf, 0.0],
        [-kr, kr * b, 0.0, kr + ktr],
    ])  # fmt: skip
    C = np.array([
        [cf + cr, cf * a - cr * b, -cf, -cr],
        [cf * a - cr * b, cf * a**2 + cr * b**2, -cf * a, cr * b],
        [-cf, -cf * a, cf + ctf, 0.0],
        [-cr, cr * b, 0.0, cr + ctr],
    ])  # fmt: skip
    return M, C, K
