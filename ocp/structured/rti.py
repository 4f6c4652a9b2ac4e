"""The real-time iteration: an optimal control problem re-solved at every sample, split into a
preparation phase and a feedback phase.

Per sample, one Gauss-Newton SQP iteration on the structured problem
(:class:`~wheelhop.ocp.structured.sqp.StructuredProblem`):

preparation (before the measurement)
    the previous solution shifted by one interval (stage k takes stage k + 1, the last stage
    repeated, its end state the previous end state) and the stage Functions evaluated there:
    the QP's blocks do not depend on the new initial state;
feedback (after the measurement)
    the structured QP with the measured state as the bound of the first state, the step taken in
    full, the first control returned; with ``iterations > 1``, further linearisations and QPs at
    the same sample (SQP iterations, all after the measurement, so all counted in the feedback).

The next sample's preparation runs right after a feedback, so that the latency from measurement
to control is the feedback alone. Both phases are timed in CPU time (``time.process_time``: the
machine may be shared) and in wall time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from wheelhop.model.errors import ParameterError
from wheelhop.ocp.optimal.discretisation import Discretisation
from wheelhop.ocp.optimal.optimal_control import OptimalControl
from wheelhop.ocp.structured.sqp import StructuredProblem

#: HPIPM's residual tolerances per sample: one Gauss-Newton step is taken whatever the QP's
#: accuracy, so its tolerances need not be tighter than the linearisation is exact.
QP_TOLERANCE = 1e-6
#: The phases timed, and the clocks.
PHASES = ("prep", "feedback", "step")
CLOCKS = {"cpu": time.process_time, "wall": time.perf_counter}


def _figures(values: list[float]) -> dict[str, float]:
    a = np.array(values) if values else np.zeros(1)
    return {"median": float(np.median(a)), "p95": float(np.percentile(a, 95)), "max": float(np.max(a))}


@dataclass
class HorizonStats:
    """Per-sample records: phase times [s] on each clock, SQP iterations and QP iterations, the
    largest slack of the soft constraints (relative to each constraint's scale)."""

    times: dict[str, dict[str, list[float]]] = field(default_factory=lambda: {c: {p: [] for p in PHASES} for c in CLOCKS})
    iterations: list[int] = field(default_factory=list)
    qp_iterations: list[int] = field(default_factory=list)
    qp_failures: int = 0
    max_slack: list[float] = field(default_factory=list)

    def timings(self, clock: str = "cpu") -> dict[str, dict[str, float]]:
        """{"prep": {...}, "feedback": {...}, "step": {...}}, each {"median", "p95", "max"} [s]."""
        return {phase: _figures(self.times[clock][phase]) for phase in PHASES}

    def summary(self, tolerance: float = 1e-6) -> dict[str, float | int]:
        """Step figures (CPU time) and the soft constraints' relaxation, flat, for tables."""
        step = self.timings()["step"]
        slack = np.array(self.max_slack) if self.max_slack else np.zeros(1)
        return {
            "steps": len(self.iterations),
            "step_median_s": step["median"], "step_p95_s": step["p95"], "step_max_s": step["max"],
            "feedback_median_s": self.timings()["feedback"]["median"],
            "soft_violation_max": float(slack.max()),
            "soft_violation_samples": int(np.sum(slack > tolerance)),
            "qp_failures": self.qp_failures,
        }  # fmt: skip


class RecedingHorizon:
    """An optimal control problem re-solved at every sample by the real-time iteration (module
    docstring).

    Parameters
    ----------
    ocp : OptimalControl
        The problem over one horizon, its grid relative to the sample time; its first interval is
        the sample time.
    discretisation : Discretisation, optional
        Default ``MultipleShooting()``.
    iterations : int
        Gauss-Newton SQP iterations per sample (1: the real-time iteration).
    compiled : bool or None
        Compile the stage Functions (cached on disk); ``None``: where a C compiler exists.
    qp_tolerance : float or None
        HPIPM's residual tolerances (default :data:`QP_TOLERANCE`).
    """

    def __init__(self, ocp: OptimalControl, discretisation: Discretisation | None = None, iterations: int = 1,
                 compiled: bool | None = None, qp_tolerance: float | None = QP_TOLERANCE) -> None:  # fmt: skip
        if isinstance(iterations, bool) or not isinstance(iterations, int) or iterations < 1:
            raise ParameterError("iterations", iterations, "must be an integer >= 1")
        self.ocp = ocp
        self.iterations = iterations
        self.problem = StructuredProblem(ocp, discretisation, compiled, qp_tolerance)
        self.interval = float(ocp.grid[1] - ocp.grid[0])
        self.stats = HorizonStats()
        self.reset()

    @property
    def method(self) -> str:
        """``"rti"`` (one iteration per sample) or ``"sqp"``."""
        return "rti" if self.iterations == 1 else "sqp"

    def reset(self) -> None:
        """Forget the previous solution (the next step starts cold)."""
        self._w: np.ndarray | None = None
        self._lin: dict | None = None
        self._prepared_at: float | None = None
        self._prep_times = {c: 0.0 for c in CLOCKS}

    def prepare(self, t: float, x_guess: np.ndarray | None = None) -> None:
        """The preparation for the sample at ``t``: shift, linearise (``x_guess`` is the state of a
        cold start, where there is no previous solution)."""
        start = {c: clock() for c, clock in CLOCKS.items()}
        p = self.problem
        if self._w is None:
            x = self.ocp.x0 if x_guess is None else np.asarray(x_guess, dtype=float)
            w = p.initial(np.repeat(x[:, None], p.K + 1, axis=1))
        else:
            w = self._shifted(self._w)
        self._lin = p.linearise(w, None, t)
        self._prepared_at = t
        self._prep_times = {c: clock() - start[c] for c, clock in CLOCKS.items()}

    def feedback(self, x: np.ndarray) -> np.ndarray:
        """The feedback from the measured state ``x``: the first control of the horizon."""
        start = {c: clock() for c, clock in CLOCKS.items()}
        p, lin = self.problem, self._lin
        if lin is None:
            raise ParameterError("feedback", "before prepare", "a sample must be prepared before its feedback")
        w, qp_iterations = lin["w"], 0
        for i in range(self.iterations):
            if i:
                lin = p.linearise(w, None, self._prepared_at)
            step = p.qp_step(lin, x)
            qp_iterations += step["iterations"]
            if not step["success"]:
                self.stats.qp_failures += 1
            w = w + step["dw"]
        self._w = w
        elapsed = {c: clock() - start[c] for c, clock in CLOCKS.items()}
        for c in CLOCKS:
            self.stats.times[c]["prep"].append(self._prep_times[c])
            self.stats.times[c]["feedback"].append(elapsed[c])
            self.stats.times[c]["step"].append(self._prep_times[c] + elapsed[c])
        self.stats.iterations.append(self.iterations)
        self.stats.qp_iterations.append(qp_iterations)
        self.stats.max_slack.append(self._largest_slack(w))
        return p.unpack(w)[1][:, 0]

    def step(self, x: np.ndarray, t: float) -> np.ndarray:
        """The first control of the horizon starting at time ``t`` from state ``x``; the next
        sample (one interval on) is prepared before returning."""
        if self._prepared_at is None or abs(self._prepared_at - t) > 1e-9 * max(1.0, abs(t)):
            self.prepare(t, x)
        u = self.feedback(x)
        self.prepare(t + self.interval)
        return u

    def _shifted(self, w: np.ndarray) -> np.ndarray:
        p = self.problem
        ns, K = p.ns, p.K
        stages = w[: ns * K].reshape(K, ns)
        tail = w[ns * K :]
        shifted = np.vstack([stages[1:], stages[-1:]])
        shifted[-1, : self.ocp.nx] = tail[: self.ocp.nx]
        return np.concatenate([shifted.ravel(), tail])

    def _largest_slack(self, w: np.ndarray) -> float:
        p = self.problem
        if not p.n_soft:
            return 0.0
        start = self.ocp.nx + self.ocp.nu + p.nz
        return float(w[: p.ns * p.K].reshape(p.K, p.ns)[:, start : start + p.n_soft].max(initial=0.0))
