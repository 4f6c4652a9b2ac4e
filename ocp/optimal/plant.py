"""The vehicle-road model as a plant for optimal control, taken from the one symbolic problem.

The plant is the :class:`~wheelhop.model.solvers.problem.DrivenProblem` that the simulator
integrates, with the contact state s replaced by the contact law's smooth switch s_eps(x)
(:mod:`wheelhop.model.physics.contact`):

``Bonded``
    s = 1: the contact equations. The OCP keeps the wheel on the road by a constraint Q >= Q_min.
``Unilateral``
    s_eps = sigma(Q / eps) sigma(k2 dz / eps), which tends to the unilateral law as eps -> 0.
    Because the model is linear in s, the contact force becomes s_eps Q and the beam load
    s_eps mu Q.

Its Functions take a parameter vector q = [base, eps] (the simulator's base parameters: physical
values, the road's shape parameters and the speed; and the smoothing width eps [N]), so that one
Function, and one compiled library, serves every parameter set, bump and speed of a structure.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from wheelhop.model.cache import Cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.contact import ContactLaw, ContactState, contact_law
from wheelhop.model.physics.equations import MODEL_PARAMETERS, Structure
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.statics import StaticState, static_state
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.problem import problem_for

#: The plant's output signals, in the order of :attr:`Plant.outputs`.
OUTPUT_NAMES = ("body_acc", "Q", "Q_if_contact", "travel", "dz", "s")


class Plant:
    """Dynamics and outputs of the quarter car on its road, for optimal control.

    Parameters
    ----------
    params, scenario, structure :
        The physical values, what is driven and the model's structure.
    contact : str or ContactLaw
        ``"bonded"`` (s = 1) or ``"unilateral"``, whose smooth switch replaces s.
    cache : Cache, optional
        Where built models and problems are kept (default :data:`wheelhop.model.cache.default_cache`).
    static : StaticState, optional
        The static state, if already solved (a :class:`~wheelhop.ocp.case.ControlCase` holds it).

    Attributes
    ----------
    f : casadi.Function
        ``xdot = f(x, u, t, q)``.
    outputs : casadi.Function
        ``(body_acc, Q, Q_if_contact, travel, dz, s) = outputs(x, u, t, q)``; Q is the contact
        force of the plant (s_eps Q_if_contact), travel = u1 - u2.
    static_load : casadi.Function
        ``Q0 = static_load(q)``, (m1 + m2) g [N].
    static_travel : casadi.Function
        ``static_travel(q)``, m1 g / k1 [m]: u1 - u2 at rest.
    road_height : casadi.Function
        ``z_r = road_height(t, q)``: the road's height under the wheel at time t [m] (up +).
    energy : casadi.Function
        ``E = energy(x)`` with the road at rest and s = 1 [J].
    q : ndarray
        The parameter vector of this run, with eps = 1 N (see :meth:`with_eps`).
    x0 : ndarray
        Static state.
    nx, nu : int
        The numbers of states and of actuator forces (one: the quarter car is the one-axle case of
        :class:`~wheelhop.ocp.optimal.axle_plant.AxlePlant`).
    """

    def __init__(
        self,
        params: Parameters,
        scenario: Scenario | None = None,
        structure: Structure | None = None,
        contact: str | ContactLaw = "bonded",
        cache: Cache | None = None,
        static: StaticState | None = None,
    ) -> None:
        law = contact_law(contact)
        if law.name == "paper":
            raise ParameterError("contact", law.name, "the OCP plant takes 'bonded' or 'unilateral'")
        self.params = params
        self.scenario = scenario or Scenario()
        self.structure = structure or Structure()
        self.structure.refuse_static_correction("the OCP plant")
        self.contact_law = law
        problem = problem_for(self.structure, law, cache)
        driven = problem.driven(self.scenario.profile, cache)
        self.model = problem.model
        self.nx = 2 * self.model.n
        self.nu = 1
        self.n_base = driven.n_base
        eps = ca.SX.sym("eps")
        q = ca.vertcat(driven.base, eps)
        smoothed = driven.smoothed(eps)
        x, u, t = driven.x, driven.u, driven.t
        args, names = [x, u, t, q], ["x", "u", "t", "q"]
        self.f = ca.Function("plant", args, [smoothed["xdot"]], names, ["xdot"])
        self.outputs = ca.Function("plant_outputs", args, [smoothed[n] for n in OUTPUT_NAMES], names, list(OUTPUT_NAMES))
        par = {name: driven.p[MODEL_PARAMETERS.index(name)] for name in ("m1", "k1", "m2", "g")}
        self.static_load = ca.Function("static_load", [q], [(par["m1"] + par["m2"]) * par["g"]])
        self.static_travel = ca.Function("static_travel", [q], [par["m1"] * par["g"] / par["k1"]])
        self.road_height = ca.Function("road_height", [t, q], [-driven.road_at(t)[0]])
        self._driven = driven
        p = self.model.parameter_vector(params)
        energy = problem.function("energy", ["energy"])(x, 1.0, 0.0, 0.0, 0.0, p)
        self.energy = ca.Function("plant_energy", [x], [energy], ["x"], ["E"])
        self.q = np.append(driven.base_vector(params, self.scenario), 1.0)
        st = static or static_state(params, self.model)
        self.x0 = st.x0
        self.Q0 = st.Q0
        self.travel0 = float(st.q0[0] - st.q0[1])
        self.E0 = float(self.energy(self.x0))

    def in_state(self, state: ContactState) -> tuple[ca.Function, ca.Function]:
        """``(f, outputs)`` of the exact dynamics with s held at ``state`` (flight: s = 0), in
        the plant's signature (x, u, t, q); the outputs are those of :attr:`outputs` (``s`` the
        state held)."""
        d = self._driven
        x, u, t = d.x, d.u, d.t
        q = ca.vertcat(d.base, ca.SX.sym("eps"))
        s = float(state)
        names = ["xdot", *(n for n in OUTPUT_NAMES if n != "s")]
        values = ca.substitute(d.signals_at(names, t, s=ca.SX(s)), [d.u], [u])
        args, labels = [x, u, t, q], ["x", "u", "t", "q"]
        f = ca.Function(f"plant_{state.label}", args, [values[0]], labels, ["xdot"])
        outputs = ca.Function(f"plant_outputs_{state.label}", args, [*values[1:], ca.SX(s)], labels, list(OUTPUT_NAMES))
        return f, outputs

    def with_eps(self, eps: float) -> np.ndarray:
        """The parameter vector q with the smoothing width ``eps`` [N]."""
        q = self.q.copy()
        q[-1] = eps
        return q

    def evaluate(self, X: np.ndarray, U: np.ndarray, t: np.ndarray, eps: float = 1.0) -> dict[str, np.ndarray]:
        """Outputs at states X (nx, n), forces U (n,) and times t (n,)."""
        values = self.outputs(X, np.asarray(U)[None, :], np.asarray(t)[None, :], self.with_eps(eps))
        return {name: np.array(v).ravel() for name, v in zip(OUTPUT_NAMES, values)}
