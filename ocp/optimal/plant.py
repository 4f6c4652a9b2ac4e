"""The vehicle-road model as a plant for optimal control, taken from the one symbolic problem.

The plant is the :class:`~wheelhop.model.solvers.problem.DrivenProblem` that the simulator
integrates, with the parameter values, the road and the speed fixed, and the contact state s
replaced by the contact law's smooth switch s_eps(x) (:mod:`wheelhop.model.physics.contact`):

``Bonded``
    s = 1: the contact equations. The OCP keeps the wheel on the road by a constraint Q >= Q_min.
``Unilateral``
    s_eps = sigma(Q / eps) sigma(k2 dz / eps), which tends to the unilateral law as eps -> 0.
    Because the model is linear in s, the contact force becomes s_eps Q and the beam load
    s_eps mu Q.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from wheelhop.model.cache import Cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.contact import ContactLaw, contact_law
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.statics import static_state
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
        ``"bonded"`` (s = 1) or a switching law whose smooth switch replaces s.

    Attributes
    ----------
    f : casadi.Function
        ``xdot = f(x, u, t, eps)``.
    outputs : casadi.Function
        ``(body_acc, Q, Q_if_contact, travel, dz, s) = outputs(x, u, t, eps)``; Q is the contact
        force of the plant (s_eps Q_if_contact), travel = u1 - u2.
    energy : casadi.Function
        ``E = energy(x)`` with the road at rest and s = 1 [J].
    x0 : ndarray
        Static state.
    """

    def __init__(
        self,
        params: Parameters,
        scenario: Scenario | None = None,
        structure: Structure | None = None,
        contact: str | ContactLaw = "bonded",
        cache: Cache | None = None,
    ) -> None:
        law = contact_law(contact)
        if law.name == "paper":
            raise ParameterError("contact", law.name, "the OCP plant takes 'bonded' or 'unilateral'")
        self.params = params
        self.scenario = scenario or Scenario()
        self.contact_law = law
        problem = problem_for(structure, law, cache)
        driven = problem.driven(self.scenario.profile, cache)
        self.model = problem.model
        self.nx = 2 * self.model.n
        base = driven.base_vector(params, self.scenario)
        eps = ca.SX.sym("eps")
        smoothed = driven.smoothed(eps)
        fix = lambda e: ca.substitute(e, driven.base, ca.DM(base))  # noqa: E731
        x, u, t = driven.x, driven.u, driven.t
        args, names = [x, u, t, eps], ["x", "u", "t", "eps"]
        self.f = ca.Function("plant", args, [fix(smoothed["xdot"])], names, ["xdot"])
        self.outputs = ca.Function("plant_outputs", args, [fix(smoothed[n]) for n in OUTPUT_NAMES], names, list(OUTPUT_NAMES))
        p = self.model.parameter_vector(params)
        energy = problem.function("energy", ["energy"])(x, 1.0, 0.0, 0.0, 0.0, p)
        self.energy = ca.Function("plant_energy", [x], [energy], ["x"], ["E"])
        st = static_state(params, self.model)
        self.x0 = st.x0
        self.Q0 = st.Q0
        self.travel0 = float(st.q0[0] - st.q0[1])
        self.E0 = float(self.energy(self.x0))

    def evaluate(self, X: np.ndarray, U: np.ndarray, t: np.ndarray, eps: float = 1.0) -> dict[str, np.ndarray]:
        """Outputs at states X (nx, n), forces U (n,) and times t (n,)."""
        values = self.outputs(X, np.asarray(U)[None, :], np.asarray(t)[None, :], eps)
        return {name: np.array(v).ravel() for name, v in zip(OUTPUT_NAMES, values)}
