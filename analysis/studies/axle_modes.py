"""The modes of a vehicle with axles, on the rigid road or on the paper's beam, labelled.

On the rigid road (N = 0) the linear model is the vehicle's own, every tyre in contact:
M x'' + C x' + K x = 0 (:meth:`~wheelhop.model.physics.axles.BodiesOnAxles.matrices`). On the
paper's road (N > 0) it is the crossing model of :mod:`wheelhop.analysis.studies.axle_run` (the
vehicle fixed above mid-span, 2N beam modes) linearised about its static state: the Jacobian of
its right-hand side, every tyre in contact. Each mode is labelled as the quarter car's are
(:func:`~wheelhop.analysis.studies.modes.modes_of`: by the coordinates' kinetic-energy shares, one
label per coordinate): ``bounce``, ``pitch`` (``trailer pitch``), ``axle i hop`` and ``beam mode k``
(k = 1..2N, sin(k pi x / L)). A one-axle vehicle (the quarter car as a vehicle) has a free pitch:
its rigid-body motion.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from wheelhop.analysis.studies.axle_run import axle_setup
from wheelhop.analysis.studies.modes import Mode, modes_of
from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.native import interruptible
from wheelhop.model.physics.axles import BodiesOnAxles
from wheelhop.model.physics.crossing import build_crossing_model
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.crossing import crossing_problem


@checked()
def coordinate_labels(vehicle: BodiesOnAxles) -> tuple[list[str], list[str]]:
    """The vehicle's coordinates in words and its modes' labels, in its state's order: the
    bodies', then the axles'."""
    M, _, _ = vehicle.matrices()
    n, nq = vehicle.n_axles, M.shape[0] - vehicle.n_axles
    names = ["body bounce", "body pitch", "trailer pitch"][:nq] + [f"axle {i + 1}" for i in range(n)]
    return names, ["bounce", "pitch", "trailer pitch"][:nq] + [f"axle {i + 1} hop" for i in range(n)]


@checked()
def axle_modes(vehicle: BodiesOnAxles, params: Parameters, N: int, *, pressure_law: str = "uniform", load_width: str = "paper") -> list[Mode]:
    """The modes of ``vehicle`` on the rigid road (N = 0) or the paper's beam with 2N modes, by
    frequency (see the module docstring)."""
    if not isinstance(vehicle, BodiesOnAxles):
        raise ParameterError("vehicle", type(vehicle).__name__, "must be a vehicle with axles")
    M, C, K = vehicle.matrices()
    coordinates, labels = coordinate_labels(vehicle)
    if N == 0:
        Minv = np.linalg.inv(M)
        n = M.shape[0]
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
        return modes_of(A, coordinates, lambda q: np.abs(np.conj(q) * (M @ q)), labels, slice(0, 0))
    span, traffic, structure = axle_setup(vehicle, params, N, Scenario(V=1.0), pressure_law=pressure_law, load_width=load_width, contact="bonded")
    road = traffic.profile
    model = build_crossing_model(structure, road)
    problem = crossing_problem(structure, road)
    base = problem.base_vector((span, params.g), traffic)
    x0 = problem.initial_state((span, params.g), traffic, base)
    jacobian = interruptible(lambda: ca.Function("J", [model.t, model.x, model.s, model.base], [ca.jacobian(model.xdot, model.x)]))
    J = np.array(jacobian(0.0, x0, np.ones(model.nc), base))
    nb = structure.N
    nv = M.shape[0]
    # The state is (T, T', the vehicle's positions, its rates): reorder to (positions, rates).
    order = [*range(nb), *range(2 * nb, 2 * nb + nv), *range(nb, 2 * nb), *range(2 * nb + nv, 2 * nb + 2 * nv)]
    A = J[np.ix_(order, order)]
    modal_mass = span.modal_mass

    def energy(q: np.ndarray) -> np.ndarray:
        return np.concatenate([modal_mass * np.abs(q[:nb]) ** 2, np.abs(np.conj(q[nb:]) * (M @ q[nb:]))])

    names = [f"T{k}" for k in range(1, nb + 1)] + coordinates
    return modes_of(A, names, energy, [f"beam mode {k}" for k in range(1, nb + 1)] + labels, slice(0, nb))
