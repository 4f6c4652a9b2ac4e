"""One stage of an optimal control problem, linearised: the blocks of its Gauss-Newton QP.

For an :class:`~wheelhop.ocp.optimal.optimal_control.OptimalControl` problem and a
:class:`~wheelhop.ocp.optimal.discretisation.Discretisation`, :func:`stage_functions` builds two SX
Functions, with no number of a particular solve in them:

``stage(x, w, x_next, t, h, p)``
    for stage k, the scaled node state x = x_k / x_scale, the stage's other variables
    w = [u_k / u_scale, z_k (the scheme's), sigma_k (the soft constraints' slacks)] and the next
    node's scaled state: the nonzeros of the Gauss-Newton Hessian 2 J_r' J_r of the stage's
    least-squares residual with respect to (x, w), its gradient, the nonzeros of the Jacobian of
    the stage's rows (first the gap x_end / x_scale - x_next, then the scheme's equalities and the
    path rows, each side of a soft row on its own, rows infinite on both sides dropped) with respect
    to (x, w, x_next), the rows' values, the stage's objective and its unpenalised part;
``terminal(x, t, p)``
    the terminal term's value, gradient and Hessian in the scaled last state.

The derivatives are taken with respect to the states and controls only (never p, t or h), once, in
SX, so that generated C is small and fast. :class:`StageLayout` records the sparsity patterns and
the bounds of the rows, from which the structured QP places every block by a precomputed
permutation. The variable layout is :class:`~wheelhop.ocp.optimal.optimal_control.Transcription`'s
(stage by stage [x_k, v_k, z_k, sigma_k], then x_K), so solutions of both are interchangeable.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.native import interruptible
from wheelhop.ocp.optimal.discretisation import Discretisation
from wheelhop.ocp.optimal.optimal_control import OptimalControl, _rows, _stage_function


@dataclass(frozen=True)
class StageLayout:
    """Sizes, sparsity patterns and row bounds of one stage (see the module docstring).

    Attributes
    ----------
    nx, nw : int
        Scaled states and the stage's other variables (controls, scheme variables, slacks).
    nz, n_soft : int
        The scheme's added variables and the slacks, inside w after the controls.
    ng : int
        Rows after the gap (equalities and path rows kept).
    hess, jac : casadi.Sparsity
        Of the stage Hessian (nx + nw square) and of the rows' Jacobian (nx + ng, 2 nx + nw).
    lower, upper : ndarray (nx + ng,)
        Bounds of the stage's rows (gap rows 0).
    terminal_hess : casadi.Sparsity
        Of the terminal Hessian (nx square).
    """

    nx: int
    nw: int
    nz: int
    n_soft: int
    ng: int
    hess: ca.Sparsity
    jac: ca.Sparsity
    lower: np.ndarray
    upper: np.ndarray
    terminal_hess: ca.Sparsity


@checked()
def stage_functions(ocp: OptimalControl, disc: Discretisation) -> tuple[ca.Function, ca.Function, StageLayout]:
    """The stage and terminal Functions of ``ocp`` under ``disc``, and their layout."""
    nx, nu = ocp.nx, ocp.nu
    phi, nz, points = _stage_function(ocp, disc)
    soft = [c for c in ocp.constraints if c.soft is not None]
    n_soft = sum(c.rows for c in soft)
    nw = nu + nz + n_soft
    xs, w, x1 = ca.SX.sym("x", nx), ca.SX.sym("w", nw), ca.SX.sym("x_next", nx)
    t, h, p = ca.SX.sym("t"), ca.SX.sym("h"), ca.SX.sym("p", ocp.p.size)
    D = ca.DM(ocp.x_scale)
    v, z, sigma = w[:nu], w[nu : nu + nz], w[nu + nz :]
    x_end, eqs, path, r = phi(D * xs, ca.DM(ocp.u_scale) * v, z, t, h, p)
    stage_rows = _rows([c for _ in range(points) for c in ocp.constraints], soft)
    path_s = path / ca.DM(stage_rows["scale"])
    lo, hi = stage_rows["lo"], stage_rows["hi"]
    rows, lower, upper = [x_end / D - x1, eqs], [np.zeros(nx), np.zeros(nz)], [np.zeros(nx), np.zeros(nz)]
    if n_soft:
        relaxation = ca.DM(stage_rows["slack_map"]) @ sigma
        keep_lo, keep_hi = np.nonzero(np.isfinite(lo))[0].tolist(), np.nonzero(np.isfinite(hi))[0].tolist()
        rows += [(path_s + relaxation)[keep_lo], (path_s - relaxation)[keep_hi]]
        lower += [lo[keep_lo], np.full(len(keep_hi), -np.inf)]
        upper += [np.full(len(keep_lo), np.inf), hi[keep_hi]]
    else:
        keep = np.nonzero(np.isfinite(lo) | np.isfinite(hi))[0].tolist()
        rows.append(path_s[keep])
        lower.append(lo[keep])
        upper.append(hi[keep])
    g = ca.vertcat(*rows)
    # The least-squares residual, weighted by the node's interval; the slacks' quadratic penalty.
    residual = ca.DM(ocp.residual_weights) * r * ca.sqrt(h)
    penalty = ca.SX(0, 1)
    l1 = ca.SX(0)
    if n_soft:
        rho = np.array([[c.soft[0], c.soft[1]] for c in soft for _ in range(c.rows)])  # type: ignore[index]
        penalty = ca.DM(np.sqrt(rho[:, 1])) * sigma
        l1 = ca.dot(ca.DM(rho[:, 0]), sigma)
    res = ca.vertcat(residual, penalty)
    y = ca.vertcat(xs, w)
    J = interruptible(ca.jacobian, res, y)
    H = 2.0 * ca.mtimes(J.T, J)
    grad = 2.0 * ca.mtimes(J.T, res) + interruptible(ca.jacobian, l1, y).T
    A = interruptible(ca.jacobian, g, ca.vertcat(xs, w, x1))
    objective = ca.sumsqr(res) + l1
    stage = ca.Function("structured_stage", [xs, w, x1, t, h, p],
                        [ca.vertcat(*H.nonzeros()), grad, ca.vertcat(*A.nonzeros()), g, objective, ca.sumsqr(residual)],
                        ["x", "w", "x_next", "t", "h", "p"], ["hess", "grad", "jac", "g", "objective", "cost"])  # fmt: skip
    xt = ca.SX.sym("x", nx)
    E = ocp.terminal(D * xt, t, p) if ocp.terminal is not None else ca.SX(0)
    HE, gE = interruptible(ca.hessian, E, xt)
    terminal = ca.Function("structured_terminal", [xt, t, p], [E, gE, ca.vertcat(*HE.nonzeros())], ["x", "t", "p"], ["E", "grad", "hess"])
    layout = StageLayout(nx, nw, nz, n_soft, g.size1() - nx, H.sparsity(), A.sparsity(), np.concatenate(lower), np.concatenate(upper),
                         HE.sparsity())  # fmt: skip
    return stage, terminal, layout
