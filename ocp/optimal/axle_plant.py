"""A vehicle with axles on the rigid road as a plant for optimal control, from the one symbolic
crossing model the simulator integrates.

The vehicle (:class:`~wheelhop.model.physics.axles.BodiesOnAxles`) has an actuator at each axle:
the crossing model's input u_i (:attr:`~wheelhop.model.physics.vehicle_kind.DeckPoint.actuator`),
a force between the body and axle i, positive pushing them apart (the quarter car's sign). On the
rigid road (a structure with N = 0) the vehicle is kept on the span's approach
(:func:`axle_run`): off the span the deck is rigid, so the span's modes stay at rest and the
plant's state is the vehicle's own (the bodies' coordinates q, the axles' u_i and their rates). On
the paper's road (N > 0) the vehicle is fixed with its centre of gravity above the middle of the
paper's beam (``Span.from_road``), axle i loading it at L/2 + a_i, the road moving beneath, and the
plant's state is the crossing model's, the beam's 2N modes sin(k pi x / L) first (:func:`axle_run`).
Axle i reads the road d_i / V after the front axle (d_i its distance behind it), the front axle at
xi = V t as the quarter car's wheel.

Its outputs are those of :class:`~wheelhop.ocp.optimal.plant.Plant`, one per axle: ``body_acc``
is the body's acceleration above axle i (C_i q'', down positive: the quarter car's body
acceleration for one axle at the centre of gravity), ``Q`` the tyre force, ``travel`` the
suspension's stroke C_i q - u_i, ``dz`` the tyre deflection, ``s`` the contact state (or its
smooth switch, as the quarter car's plant). The objective of
:func:`~wheelhop.ocp.optimal.problem.build_problem` then sums over the axles; for the decoupled half
car (pitch inertia M a b) it is the sum of the two quarter cars' objectives, exactly.
"""

from __future__ import annotations

import types

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.axle_road import axle_setup
from wheelhop.model.cache import Cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.axles import AXLE_VALUES, BodiesOnAxles
from wheelhop.model.physics.contact import ContactLaw, contact_law
from wheelhop.model.physics.crossing import CrossingStructure, build_crossing_model
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.span import Span
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.crossing import crossing_problem
from wheelhop.model.traffic import Traffic
from wheelhop.ocp.optimal.plant import OUTPUT_NAMES


@checked()
def axle_run(
    vehicle: BodiesOnAxles, scenario: Scenario, params: Parameters | None = None, structure: Structure | None = None
) -> tuple[Span, Traffic, CrossingStructure]:
    """(span, traffic, structure) of the crossing run of a control case, as the simulator's
    (:func:`~wheelhop.model.axle_road.axle_setup`, unilateral contact): the rigid road where the
    structure has N = 0 (or none is given), else the paper's beam of ``params.road`` under the
    structure's pressure law and load width, with all the modes sin(k pi x / L), k = 1..2N, the
    vehicle fixed at mid-span and the road beneath at V."""
    if structure is None or structure.N == 0:
        return axle_setup(vehicle, params or Parameters(), 0, scenario)
    if params is None:
        raise ParameterError("params", None, "must give the paper's road beam for a structure with N > 0")
    return axle_setup(vehicle, params, structure.N, scenario, pressure_law=structure.pressure_law, load_width=structure.load_width)


def _energy(cls: type[BodiesOnAxles], values: dict[str, ca.SX], x: ca.SX, g: ca.SX, deck: list[ca.SX]) -> ca.SX:
    """The vehicle's mechanical energy with every tyre in contact and the road at rest [J]:
    kinetic, the springs' and gravity's (the crossing block's energy at r = 0), the tyre i
    compressed by u_i - deck[i] (the deck's deflection under it)."""
    Mq, diagonal, Gv, C = cls.bodies(values)
    nq, n = len(Gv), cls.n_axles
    q, u, dq, du = x[:nq], x[nq : nq + n], x[nq + n : 2 * nq + n], x[2 * nq + n :]
    kinetic = sum(Mq[k] * dq[k] ** 2 for k in range(nq)) if diagonal else sum(Mq[k * nq + l] * dq[k] * dq[l] for k in range(nq) for l in range(nq))
    E = 0.5 * kinetic - g * sum(Gk * q[k] for k, Gk in enumerate(Gv))
    for i in range(n):
        _, m, ks, _, kt, _, _ = (values[f"{v}_{i}"] for v in AXLE_VALUES)
        stroke = sum(C[i][k] * q[k] for k in range(nq)) - u[i]
        E += 0.5 * m * du[i] ** 2 + 0.5 * ks * stroke**2 + 0.5 * kt * (u[i] - deck[i]) ** 2 - g * m * u[i]
    return E


class AxlePlant:
    """Dynamics and outputs of a vehicle with axles on the rigid road, for optimal control (see
    the module docstring), in the interface of :class:`~wheelhop.ocp.optimal.plant.Plant`.

    Parameters
    ----------
    vehicle : BodiesOnAxles
        The vehicle, an actuator at each axle.
    scenario : Scenario
        Road, speed, window.
    contact : str or ContactLaw
        ``"bonded"`` (s = 1) or ``"unilateral"`` (its smooth switch per axle).
    cache : Cache, optional
        Where built models are kept.
    g : float
        Gravitational acceleration [m/s^2].

    Attributes
    ----------
    f, outputs, static_load, static_travel, energy, road_height, q, x0, Q0, travel0, E0, nx, nu
        As :class:`~wheelhop.ocp.optimal.plant.Plant`'s, with (n,) values per axle (``Q0`` the
        static tyre loads, ``static_load(q)`` and ``static_travel(q)`` those of this vehicle).
    ground : casadi.Function
        ``g = ground(t, q)``: the ground under each axle (n,), down positive (minus the road's height) [m].
    pitch_acc : casadi.Function
        ``pitch_acc(x, u, t, q)``: the (first) body's pitch acceleration [rad/s^2].
    span, traffic, structure : the crossing run (:func:`axle_run`).
    offset : int
        Where the vehicle's states start in x (0 on the rigid road; 2 N on the paper's beam, after
        the modes).
    """

    def __init__(self, vehicle: BodiesOnAxles, scenario: Scenario, contact: str | ContactLaw = "bonded", cache: Cache | None = None,
                 g: float = 9.81, params: Parameters | None = None, structure: Structure | None = None) -> None:  # fmt: skip
        if not isinstance(vehicle, BodiesOnAxles):
            raise ParameterError("vehicle", type(vehicle).__name__, "must be a vehicle with axles")
        law = contact_law(contact)
        if law.name not in ("bonded", "unilateral"):
            raise ParameterError("contact", law.name, "the OCP plant takes 'bonded' or 'unilateral'")
        self.vehicle, self.scenario, self.contact_law, self.g = vehicle, scenario, law, float(g)
        self.span, self.traffic, self.structure = axle_run(vehicle, scenario, params, structure)
        beam = structure is not None and structure.N > 0
        model = build_crossing_model(self.structure, scenario.profile, cache)
        problem = crossing_problem(self.structure, scenario.profile, cache)
        self.problem = problem
        n, N = vehicle.n_axles, model.N
        o = 0 if beam else model.state_offsets[0]  # the plant's states in the model's
        self.offset = model.state_offsets[0] - o
        self.nx, self.nu = model.nx - o, n
        x, u, t = ca.SX.sym("x", self.nx), ca.SX.sym("u", n), model.t
        eps = ca.SX.sym("eps")
        q = ca.vertcat(model.base, eps)
        full = x if beam else ca.vertcat(ca.SX.zeros(2 * N), x)
        v = self.offset  # the vehicle's states in the plant's
        values = {name: model.base[model.vehicle_offsets[0] + i] for i, name in enumerate(type(vehicle).crossing_values)}
        sig = model.signals

        def at(exprs: list[ca.SX], s: ca.SX) -> list[ca.SX]:
            return ca.substitute(exprs, [model.x, model.u, model.s], [full, u, s])

        R_if, dz = at([sig["R_if_contact"], sig["dz"]], ca.SX.ones(n))
        if law.name == "bonded":
            s = ca.SX.ones(n)
        else:
            k_tyre = [values[f"k_tyre_{i}"] for i in range(n)]
            s = ca.vertcat(*[law.smooth_state(types.SimpleNamespace(Q_if_contact=R_if[i], dz=dz[i], par={"k2": k_tyre[i]}), eps) for i in range(n)])
        xdot, R = at([model.xdot[o:], sig["R"]], s)
        Mq, diagonal, Gv, C = type(vehicle).bodies(values)
        nq = len(Gv)
        qdd = xdot[v + nq + n : v + 2 * nq + n]
        acc = ca.vertcat(*[sum(C[i][k] * qdd[k] for k in range(nq)) for i in range(n)])
        travel = ca.vertcat(*[sum(C[i][k] * x[v + k] for k in range(nq)) - x[v + nq + i] for i in range(n)])
        args, names = [x, u, t, q], ["x", "u", "t", "q"]
        self.f = ca.Function("axle_plant", args, [xdot], names, ["xdot"])
        self.outputs = ca.Function("axle_plant_outputs", args, [acc, R, R_if, travel, dz, s], names, list(OUTPUT_NAMES))
        self.pitch_acc = ca.Function("axle_plant_pitch", args, [qdd[1]], names, ["pitch_acc"])
        self.road_height = ca.Function("road_height", [t, q], [-sig["rC"][0]])
        self.ground = ca.Function("ground", [t, q], [sig["rC"]])
        base = problem.base_vector((self.span, self.g), self.traffic)
        energy = _energy(type(vehicle), values, x[v:], model.base[model.base_names.index("g")], [0.0] * n)
        if beam:  # the modes' energy, and each tyre on the deck's deflection under it (the axles stand still)
            T, Td = x[:N], x[N : 2 * N]
            omega2, modal_mass = self.span.frequencies(N) ** 2, self.span.modal_mass
            wC = ca.substitute(at([sig["wC"]], ca.SX.ones(n))[0], t, 0.0)
            energy = 0.5 * modal_mass * (ca.sumsqr(Td) + ca.dot(ca.DM(omega2), T * T))
            energy += _energy(type(vehicle), values, x[v:], model.base[model.base_names.index("g")], [wC[i] for i in range(n)])
        self.energy = ca.Function("axle_plant_energy", [x], [ca.substitute(energy, model.base, ca.DM(base))], ["x"], ["E"])
        self.q = np.append(base, 1.0)
        self.x0 = problem.initial_state((self.span, self.g), self.traffic, base)[o:]
        self.Q0 = np.array([W for W, _ in vehicle.static_loads(self.g)])
        Cn = np.array([[float(c) for c in row] for row in vehicle.bodies(vehicle.values())[3]])
        self.travel0 = Cn @ self.x0[v : v + nq] - self.x0[v + nq : v + nq + n]
        self.static_load = ca.Function("static_load", [q], [ca.DM(self.Q0)])
        self.static_travel = ca.Function("static_travel", [q], [ca.DM(self.travel0)])
        self.E0 = float(self.energy(self.x0))
        self.n_positions = nq + n  # the vehicle's position states (from offset)

    def with_eps(self, eps: float) -> np.ndarray:
        """The parameter vector q with the smoothing width ``eps`` [N]."""
        q = self.q.copy()
        q[-1] = eps
        return q

    def evaluate(self, X: np.ndarray, U: np.ndarray, t: np.ndarray, eps: float = 1.0) -> dict[str, np.ndarray]:
        """Outputs at states X (nx, k), forces U (nu, k) and times t (k,): each (nu, k)."""
        values = self.outputs(X, np.atleast_2d(U), np.asarray(t)[None, :], self.with_eps(eps))
        return {name: np.array(v) for name, v in zip(OUTPUT_NAMES, values)}
