"""The one symbolic problem that the simulator, the OCP, the MPC and the linearisation share.

:class:`Problem` is the model of a structure under a contact law, with **named** signals and
integrands, in the model's symbols (x, s, rC, rCd, u, p). :class:`DrivenProblem` puts it on a road
shape: time t and ``base = [p, theta, V]`` (physical parameters, the road's shape parameters, the
speed) replace the road input, so one driven problem (and every solver built on it) serves every
parameter set, bump position and speed.

Consumers take what they need by name: the simulator the right-hand side, the guard, the
integrands and the output signals; the OCP and the NMPC the right-hand side with the contact
law's smooth switch in place of s; the linearisation the Jacobians of the right-hand side and of
the signals. Solvers (:mod:`wheelhop.model.solvers`) are kept apart from it, as PyBaMM keeps its
models apart from its solvers.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any, Protocol

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache, resolve_cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.native import interruptible
from wheelhop.model.physics.contact import ContactLaw, ContactState, contact_law
from wheelhop.model.physics.energy import energy_terms
from wheelhop.model.physics.equations import MODEL_PARAMETERS, Structure, build_model
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.roads import RoadProfile, symbolic_road_input
from wheelhop.model.physics.statics import StaticState, static_state
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.base import Capability, Need, SchemeFacts
from wheelhop.model.solvers.outputs import INTEGRANDS, LINEAR_OUTPUTS, SIGNALS
from wheelhop.model.solvers.result import SimulationResult, assemble_result

#: The road is evaluated this far [s] inside each solver call's interval.
ROAD_INSET = 1e-13


class Problem:
    """The model of a structure under a contact law, with named signals and integrands.

    Attributes
    ----------
    model : QuarterCarModel
    contact_law : ContactLaw
    xdot : casadi.SX
        First-order right-hand side of Eq. (29).
    signals : dict of casadi.SX
        The model's signals (see :attr:`QuarterCarModel.signals`) plus ``energy`` (the mechanical
        energy of :mod:`wheelhop.model.physics.energy`) and ``qdd`` (the accelerations).
    integrands : dict of casadi.SX
        The integrands of :data:`INTEGRANDS`.
    guard : casadi.SX
        The contact law's guard, positive while the state s holds.
    """

    ARGS = ("x", "s", "rC", "rCd", "u", "p")

    def __init__(self, structure: Structure, law: ContactLaw, cache: Cache | None = None) -> None:
        self.cache = resolve_cache(cache)
        m = build_model(structure, self.cache)
        self.model = m
        self.structure = structure
        self.contact_law = law
        self.symbols = (m.x, m.s, m.rC, m.rCd, m.u, m.p)
        self.xdot = m.xdot
        terms = energy_terms(m)
        self.signals: dict[str, ca.SX] = {**m.signals, "energy": terms["energy"], "qdd": m.qdd}
        self.integrands: dict[str, ca.SX] = {
            "acc_sq": m.body_acc**2,
            "Q_sq": m.Q**2,
            "flight": 1.0 - m.s,
            "dissipated": terms["dissipation"],
            "road_work": terms["road_power"],
            "actuator_work": terms["actuator_power"],
            "patch_work": terms["patch_power"],
        }
        self.guard = law.guard(m)

    def function(self, name: str, outputs: Sequence[str]) -> ca.Function:
        """A Function of (x, s, rC, rCd, u, p) giving the named signals (``"xdot"`` included)."""
        exprs = [self.xdot if o == "xdot" else self.signals[o] for o in outputs]
        return ca.Function(name, list(self.symbols), exprs, list(self.ARGS), list(outputs))

    @functools.cached_property
    def jacobians(self) -> ca.Function:
        """``(A, B_rC, B_rCd, B_u, C, D_rC, D_rCd, D_u) = jacobians(x, s, rC, rCd, u, p)``: the
        Jacobians of xdot and of :data:`LINEAR_OUTPUTS` with respect to x, rC, rCd and u."""
        m = self.model
        y = ca.vertcat(*(self.signals[name] for name in LINEAR_OUTPUTS))
        blocks = interruptible(lambda: [ca.jacobian(e, v) for e in (self.xdot, y) for v in (m.x, m.rC, m.rCd, m.u)])
        return ca.Function("jacobians", list(self.symbols), blocks, list(self.ARGS), ["A", "B_rC", "B_rCd", "B_u", "C", "D_rC", "D_rCd", "D_u"])

    def static(self, params: Parameters) -> StaticState:
        """The static state of section 3.4 for ``params``, solved once per parameter set (kept in
        the problem's cache, keyed by the structure and the parameters): a run's solver choice, its
        initial state and its linear part share it."""
        return self.cache.get(("static", self.structure, params), lambda: static_state(params, self.model))

    def eigenvalues(self, params: Parameters) -> np.ndarray:
        """Eigenvalues [1/s] of the state Jacobian at the static state, in contact."""
        x0 = self.static(params).x0
        A = np.array(self.jacobians(x0, 1.0, 0.0, 0.0, 0.0, self.model.parameter_vector(params))[0])
        return np.linalg.eigvals(A)

    def spectral_radius(self, params: Parameters) -> float:
        """Largest |eigenvalue| [1/s] of the state Jacobian at the static state, in contact."""
        return float(np.max(np.abs(self.eigenvalues(params))))

    def smooth_state(self, eps: ca.SX) -> ca.SX:
        """The contact law's smooth switch s_eps(x) of width ``eps`` [N]."""
        return self.contact_law.smooth_state(self.model, eps)

    def driven(self, road: RoadProfile, cache: Cache | None = None) -> DrivenProblem:
        """This problem on the shape of ``road`` (built once per shape, kept in ``cache``; None:
        the default cache)."""
        key = ("driven", self.structure, self.contact_law, road.key, road.theta.size)
        return resolve_cache(cache).get(key, lambda: DrivenProblem(self, road))


@checked()
def problem_for(structure: Structure | None, law: str | ContactLaw = "unilateral", cache: Cache | None = None) -> Problem:
    """The problem of a structure and contact law, built once per pair and kept in ``cache``
    (None: the default cache)."""
    structure = structure or Structure()
    if not isinstance(structure, Structure):
        raise ParameterError("structure", type(structure).__name__, "must be a Structure")
    law = contact_law(law)
    cache = resolve_cache(cache)
    return cache.get(("problem", structure, law), lambda: Problem(structure, law, cache))


class HybridProblem(Protocol):
    """What the hybrid driver loop (:mod:`wheelhop.model.solvers.loop`) and the steppers ask of a
    problem: the quarter car's :class:`DrivenProblem` and the crossing's
    :class:`~wheelhop.model.solvers.crossing.CrossingProblem` both give it.

    Its steppers' parameter vector is P = [base, u, s, t0, t1], s one entry per contact.
    """

    x: ca.SX
    t: ca.SX
    #: Whether any contact can switch.
    switching: bool
    #: The contact states at t = 0.
    initial_contact: tuple[ContactState, ...]
    n_integrands: int
    #: What fixes the problem's shape, for the steppers' cache keys.
    key: tuple[Any, ...]
    #: What it asks of a solver (:class:`~wheelhop.model.solvers.base.Need`).
    needs: tuple[Need, ...]

    def scheme_facts(self, params: Any, dt: float) -> SchemeFacts: ...

    def interval_dynamics(self) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]: ...

    @property
    def signal_function(self) -> ca.Function: ...

    def base_vector(self, params: Any, scenario: Any) -> np.ndarray: ...

    def initial_state(self, params: Any, scenario: Any, base: np.ndarray) -> np.ndarray: ...

    def load_scale(self, params: Any, scenario: Any) -> float: ...

    def window(self, params: Any, scenario: Any) -> tuple[float, float]: ...

    def stops(self, scenario: Any, params: Any) -> list[tuple[float, str]]: ...

    def switching_contact(self, t: float, x: np.ndarray, P: np.ndarray) -> int: ...

    def reset(
        self, which: int, before: tuple[ContactState, ...], after: list[ContactState], t: float, x: np.ndarray, base: np.ndarray
    ) -> np.ndarray: ...

    def at_stop(self, t: float, x: np.ndarray, states: tuple[ContactState, ...], base: np.ndarray) -> np.ndarray: ...

    def assemble(self, signals: Any, **parts: Any) -> Any: ...

    # The exponential integrator (wheelhop.model.solvers.exponential) also asks for:

    def linear_key(self, P: np.ndarray) -> Any: ...

    def linear_part(self, P: np.ndarray) -> np.ndarray: ...


class DrivenProblem:
    """A :class:`Problem` on a road shape, in the symbols t, x, s, u and base = [p, theta, V].

    Attributes
    ----------
    problem : Problem
    t, x, s, u, base : casadi.SX
        Time [s], state [q; qd], contact state, actuator force [N], base parameters.
    n_base : int
        Size of ``base``.
    """

    def __init__(self, problem: Problem, road: RoadProfile) -> None:
        self.problem = problem
        self.model = problem.model
        self.contact_law = problem.contact_law
        self.road_key = road.key
        self.n_theta = road.theta.size
        self.n_base = len(MODEL_PARAMETERS) + self.n_theta + 1
        self.t = ca.SX.sym("t")
        self.x = ca.SX.sym("x", self.model.nx)
        self.s = ca.SX.sym("s")
        self.u = ca.SX.sym("u")
        self.base = ca.SX.sym("base", self.n_base)
        self.p = self.base[: len(MODEL_PARAMETERS)]
        theta = self.base[len(MODEL_PARAMETERS) : self.n_base - 1]
        V = self.base[self.n_base - 1]
        # The road shape as a Function of (time, speed, shape parameters), inlined on every call.
        tt, vv, th = ca.SX.sym("t"), ca.SX.sym("V"), ca.SX.sym("theta", self.n_theta)
        self._road = ca.Function("road", [tt, vv, th], list(symbolic_road_input(road, tt, vv, th)))
        self._V, self._theta = V, theta
        self._core = ca.Function("core", list(problem.symbols), [problem.xdot, problem.guard, ca.vertcat(*problem.integrands.values())])

    # -- what the driver loop asks (HybridProblem) ---------------------------------------------------

    initial_contact = (ContactState.CONTACT,)
    n_integrands = len(INTEGRANDS)

    @property
    def switching(self) -> bool:
        return self.contact_law.switching

    @property
    def key(self) -> tuple[Any, ...]:
        return (self.problem.structure, self.contact_law, self.road_key, self.n_theta)

    @property
    def needs(self) -> tuple[Need, ...]:
        """What the problem asks of a solver: the static correction where it is on."""
        structure = self.problem.structure
        if self.model.static_correction:
            return (Need(Capability.STATIC_CORRECTION, "truncation", structure.truncation, "truncation = 'dropped'"),)
        return ()

    def scheme_facts(self, params: Parameters, dt: float) -> SchemeFacts:
        """The linear model's eigenvalues at the static state, in contact, for the solver choice."""
        eig = self.problem.eigenvalues(params)
        decay, frequency = float(np.max(-eig.real, initial=0.0)), float(np.max(np.abs(eig.imag), initial=0.0))
        described = f"fastest real part {decay:.4g} 1/s, fastest frequency {frequency:.4g} rad/s, output step {dt:g} s"
        split = "the static correction's residual state has no linear model of its own" if self.model.static_correction else None
        return SchemeFacts(decay, frequency, described, split)

    def initial_state(self, params: Parameters, scenario: Scenario, base: np.ndarray) -> np.ndarray:
        """The static state of section 3.4."""
        return self.problem.static(params).x0

    def load_scale(self, params: Parameters, scenario: Scenario) -> float:
        """The static tyre load [N], the scale of the guard."""
        return params.static_load

    def window(self, params: Parameters, scenario: Scenario) -> tuple[float, float]:
        """(dt, tmax) of a run [s]."""
        return scenario.dt, scenario.tmax

    def stops(self, scenario: Scenario, params: Parameters) -> list[tuple[float, str]]:
        """The road's kinks, where integration restarts."""
        return [(t, "road kink") for t in scenario.kink_times()]

    def switching_contact(self, t: float, x: np.ndarray, P: np.ndarray) -> int:
        return 0

    def reset(self, which: int, before: tuple[ContactState, ...], after: list[ContactState], t: float, x: np.ndarray, base: np.ndarray) -> np.ndarray:
        """The state after a switch: unchanged (the tyre's spring takes up any velocity)."""
        return x

    def at_stop(self, t: float, x: np.ndarray, states: tuple[ContactState, ...], base: np.ndarray) -> np.ndarray:
        """The state just after a stop: unchanged."""
        return x

    def linear_key(self, P: np.ndarray) -> Any:
        """What :meth:`linear_part` depends on: the physical parameters and the contact state."""
        return (np.ascontiguousarray(P[: len(MODEL_PARAMETERS)]).tobytes(), float(P[P.size - 3]))

    def linear_part(self, P: np.ndarray) -> np.ndarray:
        """The Jacobian of the right-hand side at the static state, in P's contact state."""
        p = P[: len(MODEL_PARAMETERS)]
        params = Parameters().with_values(**dict(zip(MODEL_PARAMETERS, (float(v) for v in p))))
        return np.array(self.problem.jacobians(self.problem.static(params).x0, float(P[P.size - 3]), 0.0, 0.0, 0.0, p)[0])

    def assemble(self, signals: Any, **parts: Any) -> SimulationResult:
        """The :class:`~wheelhop.model.solvers.result.SimulationResult` of a run's output points."""
        parts["s"] = parts["s"][:, 0]
        return assemble_result(self, signals, **parts)

    # -- the road ---------------------------------------------------------------------------------

    def road_at(self, t_road: ca.SX) -> tuple[ca.SX, ca.SX]:
        """r_C and dr_C/dt [m, m/s] at road time ``t_road``."""
        rC, rCd = self._road(t_road, self._V, self._theta)
        return rC, rCd

    def check_parameters(self, params: Parameters) -> None:
        """The rules this problem adds to the parameters' own (before any work on them)."""
        if self.model.static_correction and not params.vehicle.c2 > 0.0:
            raise ParameterError(
                "c2", params.vehicle.c2, "must be > 0 with truncation = 'static' (the residual flexibility is in series with the tyre damper)"
            )

    def base_vector(self, params: Parameters, scenario: Scenario) -> np.ndarray:
        """Numeric ``base = [p, theta, V]`` of a run."""
        road = scenario.profile
        self.check_parameters(params)
        if road.key != self.road_key or road.theta.size != self.n_theta:
            raise ParameterError("road", road.name, f"does not have the shape this problem was built for ({self.road_key})")
        return np.concatenate([self.model.parameter_vector(params), road.theta, [scenario.V]])

    # -- what the solvers take -----------------------------------------------------------------

    def dynamics(self, t_road: ca.SX, s: ca.SX | None = None) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(xdot, guard, integrands) with the road evaluated at ``t_road`` and state ``s``."""
        rC, rCd = self.road_at(t_road)
        xdot, guard, quad = self._core(self.x, self.s if s is None else s, rC, rCd, self.u, self.p)
        return xdot, guard, quad

    def interval_dynamics(self) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
        """The dynamics as the solvers call them, over one call's interval [t0, t1].

        Returns P = [base, u, s, t0, t1] and (xdot, guard, integrands) in the symbols t, x and P,
        with the road evaluated strictly inside the interval (:data:`ROAD_INSET`), so that no
        step sees the far side of a kink at the interval's ends.
        """
        t0, t1 = ca.SX.sym("t0"), ca.SX.sym("t1")
        P = ca.vertcat(self.base, self.u, self.s, t0, t1)
        xdot, guard, quad = self.dynamics(ca.fmin(ca.fmax(self.t, t0 + ROAD_INSET), t1 - ROAD_INSET))
        return P, xdot, guard, quad

    def frozen_patch_dynamics(self, t_road: ca.SX, dC2: ca.SX) -> tuple[ca.SX, ca.SX]:
        """(xdot, integrands) with the patch length held at sqrt(dC2) (the paper's procedure)."""
        rC, rCd = self.road_at(t_road)
        args = (self.x, self.s, rC, rCd, self.u, self.p)
        xdot = self.model.rhs_frozen_patch(self.x, self.s, rC, rCd, self.u, dC2, self.p)
        return xdot, self._core(*args)[2]

    def signals_at(self, names: Sequence[str], t_road: ca.SX, s: ca.SX | None = None) -> list[ca.SX]:
        """Named signals of :attr:`Problem.signals` (or ``"xdot"``) at road time ``t_road``."""
        rC, rCd = self.road_at(t_road)
        values = self.problem.function("named", names)(self.x, self.s if s is None else s, rC, rCd, self.u, self.p)
        return list(values) if isinstance(values, (list, tuple)) else [values]

    def guard_function(self) -> ca.Function:
        """``guard(t, x, s, base)``, positive while the state s holds."""
        _, guard, _ = self.dynamics(self.t)
        return ca.Function("guard", [self.t, self.x, self.s, self.base], [guard])

    @functools.cached_property
    def signal_function(self) -> ca.Function:
        """The named output signals at output points: ``signals(t, x, s, u, base)``."""
        own = [n for n in SIGNALS if n not in ("rC", "rCd")]
        exprs = self.signals_at(own, self.t) + list(self.road_at(self.t))
        return ca.Function("signals", [self.t, self.x, self.s, self.u, self.base], exprs, ["t", "x", "s", "u", "base"], own + ["rC", "rCd"])

    def smoothed(self, eps: ca.SX) -> dict[str, ca.SX]:
        """The right-hand side (``"xdot"``) and the signals with s replaced by the contact law's
        smooth switch s_eps(x) (``"s"``), in the symbols (t, x, u, base) and ``eps`` [N]."""
        m, problem = self.model, self.problem
        s_eps = problem.smooth_state(eps)
        names = ["xdot", *problem.signals, "s"]
        exprs = ca.substitute([problem.xdot, *problem.signals.values(), s_eps], [m.s], [s_eps])
        rC, rCd = self.road_at(self.t)
        exprs = ca.substitute(exprs, [m.x, m.rC, m.rCd, m.u, m.p], [self.x, rC, rCd, self.u, self.p])
        return dict(zip(names, exprs))
