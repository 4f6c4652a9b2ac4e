"""Linearisation of the vehicle-road model about its static state, as a ``control.StateSpace``.

The Jacobians are CasADi's, of the symbolic right-hand side in contact (s = 1) or in flight
(s = 0). In contact the patch length follows the tyre deflection, so mu_k depends on the state;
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

import casadi as ca
import control
import numpy as np

from wheelhop.model.equations import QuarterCarModel, Structure, build_model
from wheelhop.model.parameters import Parameters
from wheelhop.model.statics import static_state

INPUTS = ("road_velocity", "u")
OUTPUTS = ("body_acc", "Q_dyn", "travel", "tyre_deflection", "wC")


def _jacobian_function(model: QuarterCarModel) -> ca.Function:
    """(A, B_road, B_roadrate, B_u, C-rows, D-rows) of rhs and outputs at (x, s, rC, rCd, u, p)."""
    m = model
    travel = m.q[0] - m.q[1]
    y = ca.vertcat(m.body_acc, m.Q, travel, m.dz, m.wC)
    xdot = m.xdot
    args = [m.x, m.s, m.rC, m.rCd, m.u, m.p]
    return ca.Function(
        "linearisation",
        args,
        [
            ca.jacobian(xdot, m.x),
            ca.jacobian(xdot, m.rC),
            ca.jacobian(xdot, m.rCd),
            ca.jacobian(xdot, m.u),
            ca.jacobian(y, m.x),
            ca.jacobian(y, m.rC),
            ca.jacobian(y, m.rCd),
            ca.jacobian(y, m.u),
        ],
    )


_JACOBIANS: dict[Structure, ca.Function] = {}


def linearise(params: Parameters, contact: bool = True) -> control.StateSpace:
    """Linear model about the static state.

    Parameters
    ----------
    params : Parameters
        Parameters; ``params.run`` fixes N (0: rigid road), the pressure law and the load width.
    contact : bool
        Linearise the contact-mode equations (s = 1, default) or the flight-mode ones (s = 0,
        where the beam decouples from the car).

    Returns
    -------
    control.StateSpace
        States u1, u2, T1..TN, their rates, and the road height z_r; inputs ``road_velocity``
        [m/s] and ``u`` [N]; outputs ``body_acc``, ``Q_dyn``, ``travel``, ``tyre_deflection``,
        ``wC`` (see the module docstring).
    """
    structure = Structure.of(params)
    model = build_model(structure)
    if structure not in _JACOBIANS:
        _JACOBIANS[structure] = _jacobian_function(model)
    st = static_state(params, model)
    s = 1.0 if contact else 0.0
    A, Br, Brd, Bu, C, Dr, Drd, Du = (
        np.array(v) for v in _JACOBIANS[structure](st.x0, s, 0.0, 0.0, 0.0, model.parameter_vector(params))
    )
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
    return control.ss(
        A_aug, B_aug, C_aug, D_aug, states=states, inputs=list(INPUTS), outputs=list(OUTPUTS), name="wheelhop"
    )


def mechanical_part(sys: control.StateSpace) -> np.ndarray:
    """The state matrix without the road-height state (whose pole at 0 is the road's integrator)."""
    return np.asarray(sys.A)[:-1, :-1]
