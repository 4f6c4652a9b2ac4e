"""Nonlinear model-predictive control on the simulator's own symbolic problem.

:class:`RecedingHorizon` re-solves an :class:`~wheelhop.ocp.optimal.optimal_control.OptimalControl`
problem at every sample from the measured state, warm started from the previous solution shifted
by one interval. With ``iterations=1`` this is the real-time iteration: one Gauss-Newton SQP step
(one structured QP) per sample, on the NLP built once (the initial state, the time offset and the
parameters are its inputs).

:class:`NMPC` is the active-suspension controller built on it: the plant is the simulator's problem
(:class:`~wheelhop.ocp.optimal.plant.Plant`, contact law "bonded": the patch-length nonlinearity
and the beam modes included), the road is previewed over the horizon (the plant's dynamics carry
the road at absolute time), multiple shooting with RK4, the OCP's cost, and the LQR cost-to-go of
the linear road-relative model as terminal cost. The force is hard-bounded; the travel and
Q >= Q_min are soft (exact L1 penalty plus a quadratic term), so that a sample never fails, and
how much and how often they were relaxed is recorded.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import scipy.linalg

from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.contact import ContactState
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.scenario import Scenario
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.base import SampledController
from wheelhop.ocp.controllers.baselines import output_cost
from wheelhop.ocp.optimal.discretisation import Discretisation, MultipleShooting
from wheelhop.ocp.optimal.optimal_control import OptimalControl
from wheelhop.ocp.optimal.plant import Plant
from wheelhop.ocp.optimal.problem import build_problem
from wheelhop.ocp.settings import ControlLimits, ControllerSettings, ControlWeights
from wheelhop.model.arguments import checked


@dataclass
class HorizonStats:
    """Per-sample statistics: step times [s], SQP iterations, largest slack of the soft constraints
    (relative to each constraint's scale) and the samples where a soft constraint was relaxed."""

    step_times: list[float] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    max_slack: list[float] = field(default_factory=list)

    def summary(self, tolerance: float = 1e-6) -> dict[str, float | int]:
        times = np.array(self.step_times) if self.step_times else np.zeros(1)
        slack = np.array(self.max_slack) if self.max_slack else np.zeros(1)
        return {
            "steps": len(self.step_times),
            "step_median_s": float(np.median(times)),
            "step_p95_s": float(np.percentile(times, 95)),
            "step_max_s": float(np.max(times)),
            "soft_violation_max": float(slack.max()),
            "soft_violation_samples": int(np.sum(slack > tolerance)),
        }


class RecedingHorizon:
    """An optimal control problem re-solved at every sample (see the module docstring).

    Parameters
    ----------
    ocp : OptimalControl
        The problem over one horizon, its grid relative to the sample time.
    discretisation : Discretisation, optional
        Default ``MultipleShooting()``.
    iterations : int
        SQP iterations per sample (1: the real-time iteration).
    compiled : bool
        Compile the interval Function and its Jacobian (cached on disk).
    qpsol : str
        CasADi's QP solver for the SQP step: ``"piqp"`` (default, measured fastest on this
        problem), ``"hpipm"``, ``"qrqp"``, ...
    """

    def __init__(self, ocp: OptimalControl, discretisation: Discretisation | None = None, iterations: int = 1, compiled: bool = False,
                 qpsol: str = "piqp") -> None:  # fmt: skip
        if isinstance(iterations, bool) or not isinstance(iterations, int) or iterations < 1:
            raise ParameterError("iterations", iterations, "must be an integer >= 1")
        self.ocp = ocp
        qp_options: dict[str, object] = {"error_on_fail": False}
        if qpsol == "hpipm":
            qp_options["hpipm"] = {"mode": "speed", "iter_max": 50}
        options = {"qpsol": qpsol, "qpsol_options": qp_options}
        self.nlp = ocp.transcribe(discretisation, max_iter=iterations, compiled=compiled, options=options)
        self.stats = HorizonStats()
        self._w: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the previous solution (the next step starts cold)."""
        self._w = None

    def step(self, x: np.ndarray, t: float) -> np.ndarray:
        """The first control of the horizon starting at time ``t`` from state ``x``."""
        nlp = self.nlp
        if self._w is None:
            w0 = nlp.initial(np.repeat(np.asarray(x, dtype=float)[:, None], nlp.K + 1, axis=1))
        else:
            w0 = self._shifted(self._w)
        started = time.perf_counter()
        raw = nlp.run(w0, x0=x, t_offset=t)
        self.stats.step_times.append(time.perf_counter() - started)
        self.stats.iterations.append(int(raw["stats"].get("iter_count", 0)))
        self.stats.max_slack.append(self._largest_slack(raw["w"]))
        self._w = raw["w"]
        return nlp.unpack(raw["w"])[1][:, 0]

    def _shifted(self, w: np.ndarray) -> np.ndarray:
        """The previous solution one interval on: stage k takes stage k + 1; the last stage
        repeats, its end state is the previous end state."""
        nlp = self.nlp
        ns, K = nlp.ns, nlp.K
        stages = w[: ns * K].reshape(K, ns)
        tail = w[ns * K :]
        shifted = np.vstack([stages[1:], stages[-1:]])
        shifted[-1, : self.ocp.nx] = tail[: self.ocp.nx]
        return np.concatenate([shifted.ravel(), tail])

    def _largest_slack(self, w: np.ndarray) -> float:
        nlp = self.nlp
        if not nlp.n_soft:
            return 0.0
        ns, K = nlp.ns, nlp.K
        start = self.ocp.nx + self.ocp.nu + nlp.nz
        return float(w[: ns * K].reshape(K, ns)[:, start : start + nlp.n_soft].max(initial=0.0))


#: Penalties of the soft constraints (L1, quadratic) on the violation in units of the limit.
SOFT_PENALTY = (1e3, 1e4)


class NMPC(SampledController):
    """Nonlinear MPC with road preview on the simulator's problem (see the module docstring).

    Parameters
    ----------
    params : Parameters
        Vehicle and road beam.
    scenario : Scenario, optional
        The road previewed (and driven), the speed.
    structure : Structure, optional
        Beam modes, pressure law, load width of the controller's model.
    limits : ControlLimits, optional
        Force (hard), travel and tyre force (soft); unset ones derived.
    weights : ControlWeights, optional
        The objective's weights (the OCP's).
    settings : ControllerSettings, optional
        Sample time, ``nmpc_horizon``, ``nmpc_iterations``.
    compiled : bool
        Compile the interval Function and its Jacobian (cached on disk).
    qpsol : str
        CasADi's QP solver of the SQP step (default ``"piqp"``).
    x_scale : array, optional
        State scaling of the NLP (see :class:`OptimalControl`).
    """

    name = "nmpc"

    def __init__(
        self,
        params: Parameters,
        scenario: Scenario | None = None,
        structure: Structure | None = None,
        limits: ControlLimits | None = None,
        weights: ControlWeights | None = None,
        settings: ControllerSettings | None = None,
        compiled: bool = False,
        qpsol: str = "piqp",
        x_scale: np.ndarray | None = None,
    ) -> None:
        settings = settings or ControllerSettings()
        weights = weights or ControlWeights()
        super().__init__(ControlCase.build(params, scenario, structure, limits, weights, settings, compiled))
        limits = self.limits
        steps = int(round(settings.nmpc_horizon / self.Ts))
        if steps < 1:
            raise ParameterError("nmpc_horizon", settings.nmpc_horizon, f"must be at least one sample ({self.Ts} s)")
        plant = Plant(params, self.scenario, self.structure, "bonded")
        self.plant = plant
        grid = self.Ts * np.arange(steps + 1)
        ocp = build_problem(plant, grid, limits, weights, keep_contact=True, soft=SOFT_PENALTY, terminal=self._cost_to_go(plant, weights),
                            p=plant.q, x_scale=x_scale)  # fmt: skip
        substeps = max(2, int(np.ceil(self.Ts * plant_spectral_radius(self) / 1.5)))
        self.horizon = RecedingHorizon(ocp, MultipleShooting(substeps), settings.nmpc_iterations, compiled, qpsol)
        self.substeps = substeps

    def _cost_to_go(self, plant: Plant, weights: ControlWeights) -> ca.Function:
        """(x - x_ref(t))' P (x - x_ref(t)): the discrete LQR cost-to-go of the road-relative linear
        model at the sample time, about the static state moved with the road height z_r(t)."""
        m = self.model
        Ad, Bu, _ = m.sampled(self.Ts)
        Cz, Dz, _ = output_cost(m, weights)
        P = scipy.linalg.solve_discrete_are(Ad, Bu[:, None], Cz.T @ Cz * self.Ts, np.array([[(Dz @ Dz + weights.w_u) * self.Ts]]),
                                            s=(Cz.T @ Dz)[:, None] * self.Ts)  # fmt: skip
        x, t, q = ca.SX.sym("x", plant.nx), ca.SX.sym("t"), ca.SX.sym("q", plant.q.size)
        x_rel = x - ca.DM(m.x0) - plant.road_height(t, q) * ca.DM(m.shift)
        return ca.Function("cost_to_go", [x, t, q], [ca.bilin(ca.DM(P), x_rel, x_rel)])

    def force(self, t: float, x: np.ndarray, state: ContactState) -> float:
        return self.clip(float(self.horizon.step(x, t)[0]))


@checked()
def plant_spectral_radius(controller: SampledController) -> float:
    """The fastest |eigenvalue| of the controller's linear model [1/s]: RK4 substeps keep
    h |lambda| <= 1.5 (RK4 is stable to 2.78)."""
    return float(np.max(np.abs(np.linalg.eigvals(controller.model.A))))
