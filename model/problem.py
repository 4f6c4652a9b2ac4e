"""The initial-value problem of a run, symbolically: model + road shape + contact law.

The problem is parameterised by ``base = [p (model parameters), theta (road parameters), V]``, the
actuator force u and the contact state s, so that one problem (and the solvers built on it) serves
every parameter set, road position and speed. Solvers (:mod:`wheelhop.model.hybrid` and
:mod:`wheelhop.model.paper_procedure`) are kept apart from it, as PyBaMM keeps its models apart
from its solvers.
"""

from __future__ import annotations

import functools
from typing import Any

import casadi as ca
import numpy as np

from wheelhop.model.energy import energy_function, energy_terms
from wheelhop.model.equations import MODEL_PARAMETERS, QuarterCarModel, Structure, build_model
from wheelhop.model.errors import SolverError
from wheelhop.model.events import ContactLaw, contact_law
from wheelhop.model.parameters import Parameters
from wheelhop.model.result import QUADRATURES, SimulationResult
from wheelhop.model.roads import RoadProfile, symbolic_road_input


#: The road is evaluated this far [s] inside each solver call's interval.
ROAD_INSET = 1e-13


class Problem:
    """Symbolic right-hand side, guard, integrands and output signals of a run.

    Attributes
    ----------
    model : QuarterCarModel
    law : ContactLaw
    t, x, base, u, s : casadi.SX
        Time [s], state [q; qd], base parameters [p, theta, V], actuator force [N], contact state.
    """

    def __init__(self, structure: Structure, road: RoadProfile, law: ContactLaw) -> None:
        model = build_model(structure)
        self.model = model
        self.law = law
        self.road_key = road.key
        self.n_theta = road.theta.size
        self.n_base = len(MODEL_PARAMETERS) + self.n_theta + 1
        self.t = ca.SX.sym("t")
        self.x = ca.SX.sym("x", 2 * model.n)
        self.base = ca.SX.sym("base", self.n_base)
        self.u = ca.SX.sym("u")
        self.s = ca.SX.sym("s")
        p = self.base[: len(MODEL_PARAMETERS)]
        theta = self.base[len(MODEL_PARAMETERS) : self.n_base - 1]
        V = self.base[self.n_base - 1]
        self._p = p
        # The road shape as a Function of (time, speed, road parameters), inlined on every call.
        tt, vv, th = ca.SX.sym("t"), ca.SX.sym("V"), ca.SX.sym("theta", self.n_theta)
        self._road = ca.Function("road", [tt, vv, th], list(symbolic_road_input(road, tt, vv, th)))
        self._V, self._theta = V, theta

        terms = energy_terms(model)
        integrands = ca.vertcat(
            model.body_acc**2,
            model.Q**2,
            1.0 - model.s,
            terms["dissipation"],
            terms["road_power"],
            terms["actuator_power"],
            terms["patch_power"],
        )
        if integrands.numel() != len(QUADRATURES):  # pragma: no cover - two tables kept in step
            raise RuntimeError("the integrands and QUADRATURES disagree")
        self._core = ca.Function(
            "core",
            [model.x, model.s, model.rC, model.rCd, model.u, model.p],
            [model.xdot, law.guard(model), integrands],
        )

    def road_at(self, t_road: ca.SX) -> tuple[ca.SX, ca.SX]:
        """r_C and dr_C/dt [m, m/s] at road time ``t_road``."""
        rC, rCd = self._road(t_road, self._V, self._theta)
        return rC, rCd

    def dynamics(self, t_road: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(xdot, guard, integrands) with the road evaluated at ``t_road``."""
        rC, rCd = self.road_at(t_road)
        xdot, guard, quad = self._core(self.x, self.s, rC, rCd, self.u, self._p)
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
        m = self.model
        xdot = m.rhs_frozen_patch(self.x, self.s, rC, rCd, self.u, dC2, self._p)
        quad = self._core(self.x, self.s, rC, rCd, self.u, self._p)[2]
        return xdot, quad

    def patch_squared(self, t_road: ca.SX) -> ca.SX:
        """d_C^2 at the state [m^2]."""
        rC, rCd = self.road_at(t_road)
        return self.model.outputs(self.x, self.s, rC, rCd, self.u, self._p)[6]

    def guard_function(self) -> ca.Function:
        """``guard(t, x, s, base)``, positive while the mode s holds."""
        _, guard, _ = self.dynamics(self.t)
        return ca.Function("guard", [self.t, self.x, self.s, self.base], [guard])

    def signals(self) -> ca.Function:
        """Output signals at output points: ``signals(t, x, s, u, base)``."""
        m = self.model
        rC, rCd = self.road_at(self.t)
        args = (self.x, self.s, rC, rCd, self.u, self._p)
        outs = m.outputs(*args)
        qdd = m.rhs(*args)[m.n :]
        energy = energy_function(m)(*args)[0]
        return ca.Function(
            "signals",
            [self.t, self.x, self.s, self.u, self.base],
            [qdd, outs[0], outs[1], outs[2], outs[6], outs[4], rC, rCd, energy, outs[7]],
            ["t", "x", "s", "u", "base"],
            ["qdd", "body_acc", "Q", "dz", "dC2", "wC", "rC", "rCd", "energy", "tyre_force_if_contact"],
        )


    def result(
        self,
        t: np.ndarray,
        X: np.ndarray,
        s: np.ndarray,
        u: np.ndarray,
        cumulative: np.ndarray,
        base: np.ndarray,
        t_road: np.ndarray | None = None,
        signals: ca.Function | None = None,
        **info: Any,
    ) -> SimulationResult:
        """A :class:`SimulationResult` from output points, with every signal evaluated.

        Parameters
        ----------
        t : (nt,) times; X : (nt, 2n) states; s, u : (nt,) mode and actuator force;
        cumulative : (nt, nq) integrals; base : the run's base parameters;
        t_road : (nt,) times at which to evaluate the road (left and right limits at kinks);
        signals : a compiled equivalent of :attr:`signal_function`, if any;
        info : the remaining fields of :class:`SimulationResult` (events, params, contact, ...).

        Raises
        ------
        SolverError
            If any state or signal is not finite.
        """
        t_road = t if t_road is None else t_road
        values = (signals or self.signal_function)(t_road[None, :], X.T, s[None, :], u[None, :], base)
        qdd, acc, Q, dz, dC2, wC, rC, rCd, energy, Qc = (np.array(v) for v in values)
        bad = ~(np.isfinite(X).all(axis=1) & np.isfinite(acc.ravel()) & np.isfinite(Q.ravel()))
        if bad.any():
            i = int(np.argmax(bad))
            raise SolverError("non-finite values in the solution", float(t[i]), "contact" if s[i] > 0.5 else "flight")
        return SimulationResult(
            t=t,
            x=X,
            qdd=qdd.T,
            s=s,
            u=u,
            rC=rC.ravel(),
            rCd=rCd.ravel(),
            body_acc=acc.ravel(),
            Q=Q.ravel(),
            dz=dz.ravel(),
            dC=np.sqrt(np.maximum(dC2.ravel(), 0.0)),
            wC=wC.ravel(),
            tyre_force_if_contact=Qc.ravel(),
            cumulative=cumulative,
            energy=energy.ravel(),
            **info,
        )

    @functools.cached_property
    def signal_function(self) -> ca.Function:
        """:meth:`signals`, built once."""
        return self.signals()


def base_vector(params: Parameters, road: RoadProfile, model: QuarterCarModel) -> np.ndarray:
    """Numeric ``base = [p, theta, V]`` of a run."""
    return np.concatenate([model.parameter_vector(params), road.theta, [params.run.V]])


_PROBLEMS: dict[tuple[Any, ...], Problem] = {}


def problem_for(params: Parameters, road: RoadProfile, contact: str) -> Problem:
    """The (cached) problem of a run: one per structure, road shape and contact law."""
    law = contact_law(contact)
    key = (Structure.of(params), road.key, road.theta.size, law.name)
    if key not in _PROBLEMS:
        _PROBLEMS[key] = Problem(Structure.of(params), road, law)
    return _PROBLEMS[key]
