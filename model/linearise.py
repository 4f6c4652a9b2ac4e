"""Linearisation of the vehicle-road model about its static state, as a ``control.StateSpace``.

The Jacobians are CasADi's, of the right-hand side and the named signals of the one symbolic
problem (:class:`~wheelhop.model.solvers.problem.Problem`), in contact (s = 1) or in flight (s = 0). In contact the patch length follows the tyre deflection, so mu_k depends on the state;
its derivative times the static tyre load enters the linear model.

Inputs, outputs and states
--------------------------
The road enters through its vertical **velocity** ``road_velocity`` = dz_r/dt [m/s] (z_r the road
height, positive up), with the height ``z_r`` carried as a state: every output, the tyre force
included, is then proper. The second input is the actuator force ``u`` [N] between body and wheel
(u > 0 pushes the body up). Outputs follow the paper's sign convention (positive down) and are
deviations from the static state:

``body_acc``        body acceleration d2u1/dt2 [m/s^2]
``Q_dyn``           dynamic tyre force Q - Q0 [N]
``travel``          suspension travel (u1 - u2) - static [m], positive in compression
``tyre_deflection`` dz - dz0 [m]
``wC``              beam deflection under the patch w_C - w_C0 [m]
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache, resolve_cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.contact import ContactState
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.statics import static_state
from wheelhop.model.solvers.problem import problem_for

if TYPE_CHECKING:  # python-control is imported where a StateSpace is built: a second to load (scipy.signal, matplotlib)
    import control

INPUTS = ("road_velocity", "u")
OUTPUTS = ("body_acc", "Q_dyn", "travel", "tyre_deflection", "wC")


@checked()
def linearise(
    params: Parameters,
    structure: Structure | None = None,
    state: ContactState = ContactState.CONTACT,
    cache: Cache | None = None,
) -> control.StateSpace:
    """Linear model about the static state.

    Parameters
    ----------
    params : Parameters
        Physical parameters.
    structure : Structure, optional
        N (0: rigid road), pressure law and load width; default :class:`Structure`.
    state : ContactState
        Linearise the contact equations (s = 1, default) or the flight equations (s = 0, where the
        beam decouples from the car).
    cache : Cache, optional
        Where the symbolic problem is kept; None (default): the default cache.

    Returns
    -------
    control.StateSpace
        States u1, u2, T1..TN, their rates, and the road height z_r; inputs ``road_velocity``
        [m/s] and ``u`` [N]; outputs ``body_acc``, ``Q_dyn``, ``travel``, ``tyre_deflection``,
        ``wC`` (see the module docstring).
    """
    import control

    A, B, C, D, states = linear_matrices(params, structure, state, cache)
    return control.ss(A, B, C, D, states=states, inputs=list(INPUTS), outputs=list(OUTPUTS), name="wheelhop")


@checked()
def linear_matrices(
    params: Parameters,
    structure: Structure | None = None,
    state: ContactState = ContactState.CONTACT,
    cache: Cache | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """The matrices of :func:`linearise` without python-control: ``(A, B, C, D, states)``, inputs
    :data:`INPUTS` and outputs :data:`OUTPUTS` in their order (for the linear controllers, which
    need no StateSpace)."""
    if not isinstance(params, Parameters):
        raise ParameterError("params", type(params).__name__, "must be a Parameters")
    if not isinstance(state, ContactState):
        raise ParameterError("state", state, "must be ContactState.CONTACT or ContactState.FLIGHT")
    problem = problem_for(structure, "bonded", resolve_cache(cache))
    problem.structure.refuse_static_correction("linearise")
    model = problem.model
    st = static_state(params, model)
    A, Br, Brd, Bu, C, Dr, Drd, Du = (np.array(v) for v in problem.jacobians(st.x0, float(state), 0.0, 0.0, 0.0, model.parameter_vector(params)))
    nx = A.shape[0]
    # r_C = -z_r (r_C is positive down) and dr_C/dt = -road_velocity.
    A_aug = np.zeros((nx + 1, nx + 1))
    A_aug[:nx, :nx] = A
    A_aug[:nx, nx] = -Br.ravel()
    B_aug = np.zeros((nx + 1, 2))
    B_aug[:nx, 0] = -Brd.ravel()
    B_aug[:nx, 1] = Bu.ravel()
    B_aug[nx, 0] = 1.0
    C_aug = np.column_stack([C, -Dr])
    D_aug = np.column_stack([-Drd, Du])
    states = model.state_names() + ["z_r"]
    return A_aug, B_aug, C_aug, D_aug, states


@checked()
def mechanical_part(sys: control.StateSpace) -> np.ndarray:
    """The state matrix without the road-height state (whose pole at 0 is the road's integrator)."""
    return np.asarray(sys.A)[:-1, :-1]
