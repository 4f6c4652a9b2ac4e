"""Exponential integration: the linear model's modes integrated exactly, the rest by fourth order.

The model is split as x' = A x + N(x, t), A the problem's linear part (the quarter car's: the
Jacobian of the right-hand side at the static state in the current contact state; a crossing's:
the span's free modes and each vehicle on a rigid road), N the remainder (the road input, the
patch length's variation, gravity, the actuator; on a crossing, the coupling as the vehicles move). Cox & Matthews' ETDRK4 (J. Comput. Phys. 176, 2002) advances it:

    a = E2 x + Q N(x, t)                  b = E2 x + Q N(a, t + h/2)
    c = E2 a + Q (2 N(b, t + h/2) - N(x, t))
    x+ = E x + f1 N(x, t) + 2 f2 (N(a) + N(b)) + f3 N(c, t + h),

E = exp(hA), E2 = exp(hA/2), Q = h/2 phi1(hA/2), f1 = h (phi1 - 3 phi2 + 4 phi3), f2 = h (phi2 -
2 phi3), f3 = h (4 phi3 - phi2), phi_k(hA). A linear oscillator is integrated exactly whatever
its frequency, so the beam's fast, almost undamped modes, which hold an explicit method to steps
of 1 / omega_N and an implicit one near the imaginary axis, cost no more than the slow ones: the
step follows the remainder, which the bump's kinks (integration restarts there) and the contact's
switches (located by the driver loop) keep smooth.

The phi-functions are computed for each block of A (its connected components: the vehicle and
the beam decouple in flight) from its eigen-decomposition where that is well conditioned (the
damped modes), else from the exponential of an augmented matrix (the free fall's double zero
eigenvalue), once per parameter set, contact state and step length, and kept in a small cache of
the stepper. The integrals ride along with RK4's weights on the stages: exact for the slow
integrands, but a mode turning more than about pi per step is not followed in them, so the
integrals of fast-ringing quantities are less accurate than the state (measured at N = 20 against
IDAS: acc^2 1e-9, Q^2 1.3e-7, the dissipated, road and patch works 2e-6 to 7e-6; at N = 50: Q^2
2.6e-5, the works 3.5e-4 to 4.9e-3, the state within 9e-9). Switches are found on the output
grid, as on the compiled paths.
"""

from __future__ import annotations

import functools
import math
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any, ClassVar

import casadi as ca
import numpy as np
import scipy.linalg
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from wheelhop.model.arguments import checked
from wheelhop.model.fields import integer
from wheelhop.model.solvers.base import Capability, Run, Stepper
from wheelhop.model.solvers.buffered import Blocks, Buffered, signal_blocks
from wheelhop.model.solvers.hybrid import HybridSolver

#: An eigenvector basis with a condition number above this is not used (the augmented exponential is).
CONDITION_LIMIT = 1e7
#: Below this |z| the phi-functions are summed as their Taylor series (no cancellation).
SERIES_BELOW = 0.2
#: Operator sets (per parameter set, contact state and step) a stepper keeps.
OPERATORS_KEPT = 16
#: Above this many states a chunk runs as numpy's (BLAS) products in a Python loop, below as one
#: CasADi Function (its dense products are plain C loops). Measured per step: 17 / 96 us at N = 5,
#: 63 / 119 us at N = 20, 282 / 180 us at N = 50 (CasADi / numpy).
NUMPY_ABOVE = 80
#: Right-hand sides (one per segment key of the problem) a stepper keeps.
RATES_KEPT = 32


@dataclass(frozen=True)
class Exponential(HybridSolver):
    """ETDRK4 on the linear model's exact exponential (see the module docstring).

    Parameters
    ----------
    substeps : int
        Steps per output step (default 2; the error is fourth order in the step).
    """

    name: ClassVar[str] = "exponential"
    capabilities: ClassVar[frozenset[Capability]] = frozenset({Capability.EVENTS, Capability.LINEAR_PART, Capability.ACTUATOR, Capability.CROSSINGS})
    lacks = {Capability.STATIC_CORRECTION: "its residual state has no linear model of its own"}

    substeps: int = integer(2, "exponential steps per output step", minimum=1, maximum=1024)

    @checked()
    def stepper(self, run: Run) -> Stepper:
        dt = run.dt
        key = ("exponential", *run.problem.key, dt, self.substeps)
        return run.cache.get(key, lambda: ExponentialStepper(run.problem, dt, self.substeps, self.chunk))


class Propagator:
    """phi0..phi3 of hA for any step h, from A decomposed once: its blocks (connected components:
    the vehicle and the beam decouple in flight) with well-conditioned eigenvectors (the damped
    modes) gathered in one eigen-decomposition, the others (the free fall's double zero
    eigenvalue) by the exponential of an augmented matrix at each h."""

    def __init__(self, A: np.ndarray) -> None:
        self.A = A
        self.n = A.shape[0]
        count, labels = connected_components(csr_matrix(A != 0.0), directed=True, connection="weak")
        modal: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self.defective: list[tuple[np.ndarray, np.ndarray]] = []
        for block in range(count):
            idx = np.nonzero(labels == block)[0]
            Ab = A[np.ix_(idx, idx)]
            w, V = np.linalg.eig(Ab)
            if np.linalg.cond(V) < CONDITION_LIMIT:
                modal.append((idx, w, V))
            else:
                self.defective.append((idx, Ab))
        self.modal_index = np.concatenate([idx for idx, _, _ in modal]) if modal else np.zeros(0, dtype=int)
        self.w = np.concatenate([w for _, w, _ in modal]) if modal else np.zeros(0)
        V = scipy.linalg.block_diag(*[V for _, _, V in modal]) if modal else np.zeros((0, 0))
        self.V, self.Vinv = V, (np.linalg.inv(V) if modal else V)
        # Where each part goes in the stacked (4, n, n) phi-functions.
        self._modal_at = np.ix_(range(4), self.modal_index, self.modal_index)
        self._defective_at = [np.ix_(range(4), idx, idx) for idx, _ in self.defective]

    def phis(self, h: float) -> list[np.ndarray]:
        """[phi0(hA), phi1(hA), phi2(hA), phi3(hA)], phi0 = exp(hA), phi_k(z) = (phi_{k-1}(z) -
        1/(k-1)!) / z."""
        out = np.zeros((4, self.n, self.n))
        if self.modal_index.size:
            out[self._modal_at] = np.real((self.V[None, :, :] * _scalar_phis(h * self.w)[:, None, :]) @ self.Vinv)
        for at, (_, Ab) in zip(self._defective_at, self.defective):
            out[at] = _augmented_phis(Ab, h)
        return list(out)


def _augmented_phis(A: np.ndarray, h: float) -> np.ndarray:
    """phi0..phi3 of hA (4, n, n) from the exponential of [[hA, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], 0]."""
    n = A.shape[0]
    Z = np.zeros((4 * n, 4 * n))
    Z[:n, :n] = h * A
    for k in range(3):
        Z[k * n : (k + 1) * n, (k + 1) * n : (k + 2) * n] = np.eye(n)
    E = scipy.linalg.expm(Z)
    return np.array([E[:n, k * n : (k + 1) * n] for k in range(4)])


def etdrk4_step(x: Any, t: Any, h: float, ops: tuple[Any, ...], stage: Any, mm: Any) -> tuple[Any, Any]:
    """One ETDRK4 step from (x, t), the same arithmetic in numpy and in CasADi: ``ops`` the
    operators (A, E, E2, Q, f1, f2, f3), ``stage(x, t) -> (N, integrand)`` the remainder and the
    integrands, ``mm`` the matrix-vector product. Returns the state and the integrals' increment
    (RK4's weights on the stages)."""
    _, E, E2, Q, f1, f2, f3 = ops
    N0, j0 = stage(x, t)
    half = mm(E2, x)
    a = half + mm(Q, N0)
    Na, ja = stage(a, t + 0.5 * h)
    b = half + mm(Q, Na)
    Nb, jb = stage(b, t + 0.5 * h)
    c = mm(E2, a) + mm(Q, 2.0 * Nb - N0)
    Nc, jc = stage(c, t + h)
    x_next = mm(E, x) + mm(f1, N0) + 2.0 * mm(f2, Na + Nb) + mm(f3, Nc)
    return x_next, h / 6.0 * (j0 + 2.0 * ja + 2.0 * jb + jc)


#: The Taylor coefficients 1 / (j + k)! of phi_0..phi_3 (rows k), j = 0..13.
_SERIES = np.array([[1.0 / math.factorial(j + k) for j in range(14)] for k in range(4)])


def _scalar_phis(z: np.ndarray) -> np.ndarray:
    """phi_0(z)..phi_3(z) (4, n) for complex z: the closed forms (phi_k = (phi_{k-1} - 1/(k-1)!) / z
    from one exponential), or the Taylor series sum z^j / (j + k)! near 0 (Horner), where
    |z| < :data:`SERIES_BELOW`."""
    small = np.abs(z) < SERIES_BELOW
    zc = np.where(small, 1.0, z)
    closed = [np.exp(zc)]
    for j in range(3):
        closed.append((closed[-1] - 1.0 / math.factorial(j)) / zc)
    out = np.array(closed)
    if small.any():
        zs = z[small]
        series = np.zeros((4, zs.size), dtype=complex)
        for j in range(13, -1, -1):  # Horner
            series = series * zs + _SERIES[:, j : j + 1]
        out[:, small] = series
    return out


class ExponentialStepper(Stepper):
    """ETDRK4 steps in numpy around the model's compiled-once right-hand side (CasADi's virtual
    machine through the buffer interface)."""

    def __init__(self, problem: Any, dt: float, substeps: int, chunk: int) -> None:
        super().__init__(problem, dt)
        self.substeps = substeps
        self.chunk = chunk
        P, xdot, guard, quad = self.interval
        x, t = problem.x, problem.t
        self.nq = quad.numel()
        self.nP = P.numel()
        #: The right-hand side (Function, and Buffered) per segment key (:meth:`_segments`).
        self._rates: dict[Any, tuple[ca.Function, Buffered]] = {}
        guard_fn = ca.Function("guard", [t, x, P], [guard])
        self._guard = Blocks(Buffered(guard_fn.map("guard_block", "serial", chunk, [2], [])), Buffered(guard_fn), chunk, shared=(2,))
        # Operators of the grid's step, and (apart, so that root finding never evicts them) of
        # the other step lengths.
        self._operators: OrderedDict[Any, tuple[np.ndarray, ...]] = OrderedDict()
        self._other_operators: OrderedDict[Any, tuple[np.ndarray, ...]] = OrderedDict()
        self._linear: dict[Any, Propagator] = {}
        self._kernels: OrderedDict[Any, dict[Any, Any]] = OrderedDict()

    @functools.cached_property
    def _signals(self) -> Blocks:  # type: ignore[override]
        return signal_blocks(self.problem.signal_function)

    # -- segments ----------------------------------------------------------------------------------

    def _segments(self, P: np.ndarray, t0: float, h: float, n: int) -> list[tuple[int, Any]]:
        """n steps of h from t0 as runs ``(count, key)`` of one right-hand side each: the problem's
        ``segments`` where it has them (a crossing: only where a patch may straddle a span end its
        clipped form), else one run of the right-hand side of ``interval_dynamics()`` (key None)."""
        split = getattr(self.problem, "segments", None)
        return [(n, None)] if split is None else split(P, t0, h, n)

    def rate(self, key: Any) -> tuple[ca.Function, Buffered]:
        """The right-hand side and integrands ``(x, t, P)`` of a segment key (None: the one of
        ``interval_dynamics()``), built once per key (at most :data:`RATES_KEPT`; the general one
        serves beyond: the same values)."""
        if key not in self._rates:
            if key is not None and len(self._rates) >= RATES_KEPT:
                return self.rate(None)
            P, xdot, _, quad = self.interval if key is None else self.problem.interval_dynamics(key)
            fn = ca.Function("rate", [self.problem.x, self.problem.t, P], [xdot, quad])
            self._rates[key] = (fn, Buffered(fn))
        return self._rates[key]

    # -- the operators ---------------------------------------------------------------------------

    def _propagator(self, P: np.ndarray) -> Propagator:
        """The propagator of the problem's linear part for the parameters and contact states in P
        (``linear_part`` of :class:`~wheelhop.model.solvers.problem.HybridProblem`), built once
        per ``linear_key``."""
        key = self.problem.linear_key(P)
        if key not in self._linear:
            self._linear[key] = Propagator(self.problem.linear_part(P))
            if len(self._linear) > OPERATORS_KEPT:
                self._linear.pop(next(iter(self._linear)))
        return self._linear[key]

    def operators(self, P: np.ndarray, h: float) -> tuple[np.ndarray, ...]:
        """(A, E, E2, Q, f1, f2, f3) for the parameters and contact states in P and step h."""
        key = (self.problem.linear_key(P), h)
        store = self._operators if h == self.dt / self.substeps else self._other_operators
        if key in store:
            store.move_to_end(key)
            return store[key]
        propagator = self._propagator(P)
        E, p1, p2, p3 = propagator.phis(h)
        E2, q1, _, _ = propagator.phis(h / 2.0)
        ops = (propagator.A, E, E2, 0.5 * h * q1, h * (p1 - 3.0 * p2 + 4.0 * p3), h * (p2 - 2.0 * p3), h * (4.0 * p3 - p2))
        store[key] = ops
        if len(store) > OPERATORS_KEPT:
            store.popitem(last=False)
        return ops

    # -- steps -------------------------------------------------------------------------------------

    def _advance(self, x: np.ndarray, t: float, P: np.ndarray, h: float, count: int) -> tuple[np.ndarray, np.ndarray]:
        """``count`` steps of h from (x, t) in numpy: the end state and the integrals' increment."""
        ops = self.operators(P, h)
        A = ops[0]
        q = np.zeros(self.nq)
        for steps, key in self._segments(P, t, h, count):
            rate = self.rate(key)[1]

            def stage(xs: np.ndarray, ts: float) -> tuple[np.ndarray, np.ndarray]:
                r, j = rate(xs, ts, P)  # noqa: B023 - called within this segment only
                return r.ravel() - A @ xs, j.ravel()

            for _ in range(steps):
                x, dq = etdrk4_step(x, t, h, ops, stage, np.dot)
                q, t = q + dq, t + h
        return x, q

    def grid(self, n: int) -> Any:
        """A callable for n output steps: the output step (``substeps`` ETDRK4 steps, the operators
        as constants) repeated by ``mapaccum``, built once per operator set and n."""
        stepper = self

        def run(x0: np.ndarray, p: np.ndarray) -> dict[str, np.ndarray]:
            P = np.asarray(p, dtype=float)
            x = np.asarray(x0, dtype=float).ravel()
            if stepper.nx > NUMPY_ABOVE:
                t0, h = float(P[stepper.nP - 2]), stepper.dt / stepper.substeps
                X, Qc = np.empty((stepper.nx, n)), np.empty((stepper.nq, n))
                q = np.zeros(stepper.nq)
                for k in range(n):
                    x, dq = stepper._advance(x, t0 + k * stepper.dt, P, h, stepper.substeps)
                    q = q + dq
                    X[:, k], Qc[:, k] = x, q
                return {"xf": X, "qf": Qc}
            t0 = float(P[stepper.nP - 2])
            acc = np.concatenate([x, np.zeros(stepper.nq), [t0]])
            pieces = []
            for steps, key in stepper._segments(P, t0, stepper.dt, n):
                pieces.append(stepper._chunk(P, steps, key)(acc, P)[0])
                acc = pieces[-1][:, -1]  # the run goes on from there: x, the integrals so far, t
            out = pieces[0] if len(pieces) == 1 else np.hstack(pieces)
            return {"xf": out[: stepper.nx], "qf": out[stepper.nx : stepper.nx + stepper.nq]}

        return run

    def _chunk(self, P: np.ndarray, n: int, segment: Any = None) -> Buffered:
        """n output steps of the right-hand side of segment key ``segment``, as one call."""
        h = self.dt / self.substeps
        ops = self.operators(P, h)
        key = self.problem.linear_key(P)
        kernels = self._kernels.setdefault(key, {})
        self._kernels.move_to_end(key)
        if (segment, n) not in kernels:
            if (segment, "one") not in kernels:
                kernels[segment, "one"] = self._output_step(ops, h, segment)
            acc, Pm = ca.MX.sym("acc", self.nx + self.nq + 1), ca.MX.sym("P", self.nP)
            kernels[segment, n] = Buffered(ca.Function(f"etd{n}", [acc, Pm], [kernels[segment, "one"].mapaccum(f"etd_acc{n}", n)(acc, Pm)]))
        if len(self._kernels) > OPERATORS_KEPT:
            self._kernels.pop(next(iter(self._kernels)))
        return kernels[segment, n]

    def _output_step(self, ops: tuple[np.ndarray, ...], h: float, segment: Any = None) -> ca.Function:
        """[x; q; t] -> the same one output step on: ``substeps`` ETDRK4 steps in MX, the
        operators as constants (their products in CasADi's C loops, over the operators' nonzeros:
        the span's modes and the vehicles decouple in the linear part, so each operator is block
        diagonal; the structural zeros skipped add nothing to any sum)."""
        constants = tuple(ca.sparsify(ca.DM(o)) for o in ops)
        A = constants[0]
        nx, nq = self.nx, self.nq
        acc = ca.MX.sym("acc", nx + nq + 1)
        Pm = ca.MX.sym("P", self.nP)
        x, q, t = acc[:nx], acc[nx : nx + nq], acc[nx + nq]
        rate_fn = self.rate(segment)[0]

        def stage(xs: ca.MX, ts: ca.MX) -> tuple[ca.MX, ca.MX]:
            r, j = rate_fn(xs, ts, Pm)
            return r - ca.mtimes(A, xs), j

        for _ in range(self.substeps):
            x, dq = etdrk4_step(x, t, h, constants, stage, ca.mtimes)
            q, t = q + dq, t + h
        return ca.Function("etd_output_step", [acc, Pm], [ca.vertcat(x, q, t)])

    def step(self, x0: np.ndarray, P: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
        """A step of length h from P's t0, as ``substeps`` equal steps."""
        P = np.asarray(P, dtype=float)
        x, q = self._advance(np.asarray(x0, dtype=float).ravel(), float(P[self.nP - 2]), P, h / self.substeps, self.substeps)
        return x, q
