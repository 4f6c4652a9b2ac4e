"""The vehicle-road model as a plant for control: wheelhop's own symbolic model with the parameter
values, road and speed fixed, as CasADi Functions of (state, actuator force, time).

Two contact models:

``"bonded"``
    s = 1: the contact-mode equations. The OCP keeps the wheel on the road by a constraint Q >= Q_min.
``"smooth"``
    s replaced by a smooth switch of the state, s_eps = sigma(Q / eps) sigma(k2 dz / eps), with
    sigma the logistic function and Q = k2 dz + c2 dz'. As eps -> 0 this is the unilateral law:
    in contact while Q > 0, and flight ending when the wheel touches (dz > 0) and presses (Q > 0).
    (The unilateral law needs no memory of the mode: in contact dz > 0 whenever Q > 0.) Because
    the model is linear in s, the contact force becomes s_eps Q and the beam load s_eps mu Q.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from wheelhop.model.energy import energy_function
from wheelhop.model.equations import Structure, build_model
from wheelhop.model.errors import ParameterError
from wheelhop.model.parameters import Parameters
from wheelhop.model.roads import ParabolicBump, RoadProfile, symbolic_road_input
from wheelhop.model.statics import static_state

CONTACT_MODELS = ("bonded", "smooth")
OUTPUT_NAMES = ("body_acc", "Q", "Q_if_contact", "travel", "dz", "s")


class Plant:
    """Dynamics and outputs of the quarter car on its road for optimal control.

    Attributes
    ----------
    f : casadi.Function
        ``xdot = f(x, u, t, eps)``.
    outputs : casadi.Function
        ``(body_acc, Q, Q_if_contact, travel, dz, s) = outputs(x, u, t, eps)``; Q is the contact
        force of the plant (s Q_if_contact), travel = u1 - u2.
    energy : casadi.Function
        ``E = energy(x)`` with the road at rest [J].
    x0 : ndarray
        Static state.
    """

    def __init__(self, params: Parameters, road: RoadProfile | None = None, contact: str = "bonded") -> None:
        if contact not in CONTACT_MODELS:
            raise ParameterError("contact model", contact, f"must be one of {', '.join(CONTACT_MODELS)}")
        self.params = params
        self.road = road or ParabolicBump.from_parameters(params)
        self.contact = contact
        model = build_model(Structure.of(params))
        self.model = model
        self.nx = 2 * model.n
        p = model.parameter_vector(params)
        x = ca.SX.sym("x", self.nx)
        u = ca.SX.sym("u")
        t = ca.SX.sym("t")
        eps = ca.SX.sym("eps")
        rC, rCd = symbolic_road_input(self.road, t, ca.DM(params.run.V), ca.DM(self.road.theta))
        raw = model.outputs(x, 1.0, rC, rCd, u, p)
        Q_raw, dz = raw[7], raw[2]
        if contact == "bonded":
            s = ca.SX(1.0)
        else:
            k2 = params.vehicle.k2
            # logistic sigma(z) = (1 + tanh(z / 2)) / 2: no overflow for any z, nor in its derivative
            s = 0.25 * (1.0 + ca.tanh(Q_raw / (2.0 * eps))) * (1.0 + ca.tanh(k2 * dz / (2.0 * eps)))
        xdot = model.rhs(x, s, rC, rCd, u, p)
        out = model.outputs(x, s, rC, rCd, u, p)
        args = [x, u, t, eps]
        names = ["x", "u", "t", "eps"]
        self.f = ca.Function("plant", args, [xdot], names, ["xdot"])
        self.outputs = ca.Function("plant_outputs", args, [out[0], out[1], Q_raw, x[0] - x[1], dz, s], names, list(OUTPUT_NAMES))
        energy = energy_function(model)(x, 1.0, 0.0, 0.0, 0.0, p)[0]
        self.energy = ca.Function("plant_energy", [x], [energy], ["x"], ["E"])
        st = static_state(params, model)
        self.x0 = st.x0
        self.Q0 = st.Q0
        self.travel0 = float(st.q0[0] - st.q0[1])
        self.E0 = float(self.energy(self.x0))

    def evaluate(self, X: np.ndarray, U: np.ndarray, t: np.ndarray, eps: float = 1.0) -> dict[str, np.ndarray]:
        """Outputs at states X (nx, n), forces U (n,) and times t (n,)."""
        values = self.outputs(X, np.asarray(U)[None, :], np.asarray(t)[None, :], eps)
        return {name: np.array(v).ravel() for name, v in zip(OUTPUT_NAMES, values)}
