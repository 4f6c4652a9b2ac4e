"""The structured QP of a linearised optimal control problem, solved by HPIPM (a Riccati-based
interior point method).

The QP is in the step dw of the variables, ordered x_0 w_0 x_1 w_1 ... x_K (w_k: the controls,
the scheme's added variables and the slacks, so HPIPM sees them all as stage controls):

    minimise   1/2 dw' H dw + g' dw
    subject to lba <= A dw <= uba,  lbx <= dw <= ubx,

with H block-diagonal by stage and A stage by stage: the gap rows [A_k B_k -I] first, then the
stage's other rows [C_k D_k]. The structure (N, nx, nu, ng) is handed to CasADi's HPIPM interface
explicitly, its infinite bounds replaced by ``inf`` (1e4, in the scaled units: the default 1e8
bounding every state made the first QP run 100 iterations), mode ``speed_abs`` (``robust`` with
collocation, see :class:`StructuredQP`). The stage blocks computed by the mapped stage Function are
placed into the QP's sparse H and A by one precomputed nonzero permutation each (a nonzero gather
inside the linearisation Function, so the matrices reach HPIPM with no conversion in Python).

Also measured and not kept: FATROP's conic interface on the same QP with the same structure
(CasADi 3.8.2) fails on the first QP (return -1).
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from wheelhop.model.native import interruptible, native_stderr_silenced
from wheelhop.ocp.structured.stages import StageLayout

#: HPIPM's iteration bound.
HPIPM_OPTIONS: dict[str, Any] = {"iter_max": 100}
#: HPIPM's residual tolerances for an SQP run to convergence (its defaults in mode speed_abs
#: stopped the full-preview OCP's SQP 3e-6 (relative) off the optimum).
CONVERGED = 1e-10
#: The tightest residual tolerances HPIPM met on the collocation QPs (see :class:`StructuredQP`).
COLLOCATION_TOLERANCE = 1e-8
#: What replaces an infinite bound, in the QP's scaled units.
INF = 1e4


def _placement(blocks: list[tuple[ca.Sparsity, int, int]], shape: tuple[int, int]) -> tuple[ca.Sparsity, np.ndarray]:
    """The sparsity of a matrix made of the given blocks (pattern, row offset, column offset) and
    the permutation taking the blocks' nonzeros, concatenated in order, to its nonzeros."""
    rows, cols = [], []
    for sp, r0, c0 in blocks:
        r, c = sp.get_triplet()
        rows.append(np.asarray(r, dtype=np.int64) + r0)
        cols.append(np.asarray(c, dtype=np.int64) + c0)
    row, col = np.concatenate(rows), np.concatenate(cols)
    marker = ca.DM.triplet(row.tolist(), col.tolist(), ca.DM(np.arange(1.0, row.size + 1)), *shape)
    return marker.sparsity(), np.asarray(marker.nonzeros(), dtype=np.int64) - 1


class StructuredQP:
    """HPIPM on the QP of ``K`` stages of ``layout`` (see the module docstring).

    Parameters
    ----------
    layout : StageLayout
        One stage's sizes and patterns.
    K : int
        Number of stages (intervals).
    tolerance : float or None
        HPIPM's absolute tolerances of the residuals (stationarity, equalities, inequalities,
        complementarity); ``None``: its mode's defaults.
    mode : str, optional
        HPIPM's mode; default ``"speed_abs"``, and ``"robust"`` where the stages carry a scheme's
        variables (collocation states, which have no Hessian of their own), whose tolerances are
        then at least :data:`COLLOCATION_TOLERANCE`. Measured on the full-preview OCP with
        collocation (N = 0 and N = 5): at 1e-10 ``speed_abs`` ran 100 iterations on the first QP
        without converging, ``robust`` 300 at N = 5, ``balance`` failed on the second QP at N = 0;
        ``robust`` at 1e-8 converged every QP (19 iterations on the first).
    """

    def __init__(self, layout: StageLayout, K: int, tolerance: float | None = CONVERGED, mode: str | None = None) -> None:
        nx, nw, ng = layout.nx, layout.nw, layout.ng
        ns, nr = nx + nw, nx + ng
        self.K, self.nv, self.nc = K, ns * K + nx, nr * K
        hess = [(layout.hess, k * ns, k * ns) for k in range(K)] + [(layout.terminal_hess, K * ns, K * ns)]
        self.H_sparsity, self._h_order = _placement(hess, (self.nv, self.nv))
        jac = [(layout.jac, k * nr, k * ns) for k in range(K)]
        self.A_sparsity, self._a_order = _placement(jac, (self.nc, self.nv))
        self.lba = np.tile(layout.lower, K)
        self.uba = np.tile(layout.upper, K)
        hpipm = {**HPIPM_OPTIONS, "mode": mode or ("robust" if layout.nz else "speed_abs")}
        if tolerance is not None and layout.nz:
            tolerance = max(tolerance, COLLOCATION_TOLERANCE)
        if tolerance is not None:
            hpipm.update({f"res_{r}_max": tolerance for r in "gbdm"})
        options = {"N": K, "nx": [nx] * (K + 1), "nu": [nw] * K + [0], "ng": [ng] * K + [0], "inf": INF, "hpipm": hpipm,
                   "error_on_fail": False, "print_problem": False}  # fmt: skip
        with native_stderr_silenced(stdout=True):
            self.solver = interruptible(ca.conic, "structured_qp", "hpipm", {"h": self.H_sparsity, "a": self.A_sparsity}, options)

    def assemble(self, hess: ca.MX, jac: ca.MX) -> tuple[ca.MX, ca.MX]:
        """The QP's sparse H and A from the blocks' nonzeros, stage after stage (the terminal
        Hessian last), by the precomputed permutations (symbolic, for the linearisation Function)."""
        return ca.MX(self.H_sparsity, hess[self._h_order.tolist()]), ca.MX(self.A_sparsity, jac[self._a_order.tolist()])

    def solve(self, H: ca.DM, grad: ca.DM, A: ca.DM, lba: ca.DM, uba: ca.DM, lbx: np.ndarray, ubx: np.ndarray) -> dict[str, Any]:
        """The step dw: H and A with the QP's sparsity (see :meth:`assemble`), the gradient, the
        rows' bounds (their bounds less their values at the linearisation point) and the step's."""
        sol = self.solver(h=H, g=grad, a=A, lba=lba, uba=uba, lbx=lbx, ubx=ubx)
        stats = self.solver.stats()
        return {"dw": np.array(sol["x"]).ravel(), "success": bool(stats.get("success")), "status": str(stats.get("return_status", "")),
                "iterations": int(stats.get("iter_count", -1))}  # fmt: skip
