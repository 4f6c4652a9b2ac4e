"""One stage of an optimal control problem, linearised: the blocks of its Gauss-Newton QP.

For an :class:`~wheelhop.ocp.optimal.optimal_control.OptimalControl` problem and a
:class:`~wheelhop.ocp.optimal.discretisation.Discretisation`, :func:`stage_functions` builds three
SX Functions, with no number of a particular solve in them (:class:`StageFunctions`):

``core(x, u, z, t, h, p)``
    the interval in physical units (the node state, the controls, the scheme's variables): its
    values (the end state, the scheme's equalities, the raw path values at every point, the raw
    residual at the node) and the nonzeros of their Jacobian with respect to (x, u, z). It holds no
    bound, weight, scale or slack of the problem, so that problems on the same plant,
    discretisation and constraint Functions (the full-preview OCP and the NMPC) have the same
    core, compiled once; it is most of the code.
``stage(x, w, x_next, t, h, p, values, core_jac)``
    for stage k, from the core's outputs at the point: with the scaled node state
    x = x_k / x_scale, the stage's other variables w = [u_k / u_scale, z_k (the scheme's), sigma_k
    (the soft constraints' slacks)] and the next node's scaled state, the nonzeros of the
    Gauss-Newton Hessian 2 J_r' J_r of the stage's least-squares residual with respect to (x, w),
    its gradient, the nonzeros of the Jacobian of the stage's rows (first the gap
    x_end / x_scale - x_next, then the scheme's equalities and the path rows, each side of a soft
    row on its own, rows infinite on both sides dropped) with respect to (x, w, x_next), the rows'
    values, the stage's objective and its unpenalised part. It is written on the core's linear
    model about the point (values + J (y - y_point), differentiated, then taken at the point), so
    its blocks are those of the exact linearisation;
``terminal(x, t, p)``
    the terminal term's value, gradient and Hessian in the scaled last state.

The derivatives are taken with respect to the states and controls only (never p, t or h), once, in
SX, so that generated C is small and fast. Any number of controls and of path rows is taken (the
blocks come from the problem's lists). :class:`StageLayout` records the sparsity patterns and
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


@dataclass(frozen=True)
class StageFunctions:
    """The Functions of one stage (see the module docstring) and their layout.

    Attributes
    ----------
    core : casadi.Function
        ``core(x, u, z, t, h, p) -> (values, jac)``: the interval's values (end state, scheme
        equalities, raw path values, raw residual) and the nonzeros of their Jacobian with respect
        to (x, u, z), in physical units; the same for every problem on the same plant,
        discretisation and constraint Functions, whatever the bounds, weights, scales or slacks.
    stage : casadi.Function
        ``stage(x, w, x_next, t, h, p, values, core_jac)``: the QP blocks from the core's outputs.
    terminal : casadi.Function
        ``terminal(x, t, p)``.
    layout : StageLayout
    """

    core: ca.Function
    stage: ca.Function
    terminal: ca.Function
    layout: StageLayout


@checked()
def stage_functions(ocp: OptimalControl, disc: Discretisation) -> StageFunctions:
    """The core, stage and terminal Functions of ``ocp`` under ``disc``, and their layout."""
    nx, nu = ocp.nx, ocp.nu
    phi, nz, points = _stage_function(ocp, disc)
    xu, uu, zu, t, h, p = phi.sx_in()
    y = ca.vertcat(xu, uu, zu)
    values = ca.vertcat(*phi(xu, uu, zu, t, h, p))
    J = interruptible(ca.jacobian, values, y)
    core = ca.Function("structured_core", [xu, uu, zu, t, h, p], [values, ca.vertcat(*J.nonzeros())],
                       ["x", "u", "z", "t", "h", "p"], ["values", "jac"])  # fmt: skip
    soft = [c for c in ocp.constraints if c.soft is not None]
    n_soft = sum(c.rows for c in soft)
    nw = nu + nz + n_soft
    # The stage's blocks are written as before, on the core's linear model about the point: with
    # symbols y_f for differentiation and the point's y, values(y_f) = values + J (y_f - y); the
    # derivatives taken, y_f is replaced by y (so every block is the one of the exact linearisation).
    xs, w, x1 = ca.SX.sym("x", nx), ca.SX.sym("w", nw), ca.SX.sym("x_next", nx)
    xf, wf, x1f = ca.SX.sym("x_f", nx), ca.SX.sym("w_f", nw), ca.SX.sym("x_next_f", nx)
    vals, jac = ca.SX.sym("values", values.size1()), ca.SX.sym("jac", J.nnz())
    Jm = ca.SX(J.sparsity(), jac)
    D, Du = ca.DM(ocp.x_scale), ca.DM(ocp.u_scale)
    y_point = ca.vertcat(D * xs, Du * w[:nu], *([w[nu : nu + nz]] if nz else []))
    y_free = ca.vertcat(D * xf, Du * wf[:nu], *([wf[nu : nu + nz]] if nz else []))
    linear = vals + ca.mtimes(Jm, y_free - y_point)
    r_size = ocp.residual_weights.size
    x_end, eqs = linear[:nx], linear[nx : nx + nz]
    path, r = linear[nx + nz : values.size1() - r_size], linear[values.size1() - r_size :]
    sigma = wf[nu + nz :]
    stage_rows = _rows([c for _ in range(points) for c in ocp.constraints], soft)
    path_s = path / ca.DM(stage_rows["scale"])
    lo, hi = stage_rows["lo"], stage_rows["hi"]
    rows, lower, upper = [x_end / D - x1f, eqs], [np.zeros(nx), np.zeros(nz)], [np.zeros(nx), np.zeros(nz)]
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
    yf = ca.vertcat(xf, wf)
    Jr = interruptible(ca.jacobian, res, yf)
    H = 2.0 * ca.mtimes(Jr.T, Jr)
    grad = 2.0 * ca.mtimes(Jr.T, res) + interruptible(ca.jacobian, l1, yf).T
    A = interruptible(ca.jacobian, g, ca.vertcat(xf, wf, x1f))
    objective = ca.sumsqr(res) + l1
    outputs = ca.substitute([ca.vertcat(*H.nonzeros()), grad, ca.vertcat(*A.nonzeros()), g, objective, ca.sumsqr(residual)],
                            [xf, wf, x1f], [xs, w, x1])  # fmt: skip
    stage = ca.Function("structured_stage", [xs, w, x1, t, h, p, vals, jac], outputs,
                        ["x", "w", "x_next", "t", "h", "p", "values", "core_jac"], ["hess", "grad", "jac", "g", "objective", "cost"])  # fmt: skip
    xt = ca.SX.sym("x", nx)
    E = ocp.terminal(D * xt, t, p) if ocp.terminal is not None else ca.SX(0)
    HE, gE = interruptible(ca.hessian, E, xt)
    terminal = ca.Function("structured_terminal", [xt, t, p], [E, gE, ca.vertcat(*HE.nonzeros())], ["x", "t", "p"], ["E", "grad", "hess"])
    layout = StageLayout(nx, nw, nz, n_soft, g.size1() - nx, H.sparsity(), A.sparsity(), np.concatenate(lower), np.concatenate(upper),
                         HE.sparsity())  # fmt: skip
    return StageFunctions(core, stage, terminal, layout)
