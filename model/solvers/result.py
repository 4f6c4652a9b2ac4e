"""The result of a hybrid simulation, its summary figures and its files."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from wheelhop.model.arguments import Array, checked, integer_in, optional
from wheelhop.model.errors import ParameterError, SolverError
from wheelhop.model.files import write_text_atomic, write_with_atomic
from wheelhop.model.physics.contact import ContactState
from wheelhop.model.physics.equations import Structure, beam_deflection
from wheelhop.model.physics.parameters import Parameters, to_kmh
from wheelhop.model.scenario import Bump, Scenario
from wheelhop.model.solvers.events import Event, EventKind
from wheelhop.model.solvers.outputs import INTEGRANDS, SIGNALS

if TYPE_CHECKING:  # for the annotations only: the problem imports this module
    from wheelhop.model.solvers.problem import DrivenProblem


@dataclass(frozen=True)
class SimulationResult:
    """Trajectories and summary figures of one run.

    Output points are the output grid (spacing ``scenario.dt``) plus every switch and every
    discontinuity, each of which appears twice: once as the left limit and once as the right one
    (same time and state, different mode or road rate).

    Attributes
    ----------
    t : ndarray, shape (nt,)
        Output times [s].
    x : ndarray, shape (nt, 2n)
        State [q; dq/dt] (m, m/s), n = N + 2.
    qdd : ndarray, shape (nt, n)
        Accelerations d^2q/dt^2 [m/s^2].
    s : ndarray, shape (nt,)
        Contact state (1 contact, 0 flight).
    u : ndarray, shape (nt,)
        Actuator force [N].
    rC, rCd : ndarray, shape (nt,)
        Road input at the patch centre (positive down) [m] and its rate [m/s].
    body_acc, Q, dz, dC, wC : ndarray, shape (nt,)
        Body acceleration [m/s^2], tyre force [N], tyre deflection [m], patch length [m], beam
        deflection under the patch [m].
    Q_if_contact : ndarray, shape (nt,)
        k2 dz + c2 dz' [N]: the tyre force in contact, and what the contact guards test in flight.
    cumulative : ndarray, shape (nt, len(INTEGRANDS))
        Integrals of :data:`~wheelhop.model.solvers.outputs.INTEGRANDS` from 0 to each output time.
    energy : ndarray, shape (nt,)
        Mechanical energy E of :mod:`wheelhop.model.energy` [J].
    events : list of Event
        Switches and discontinuities, in time order.
    params : Parameters
        The physical parameters of the run.
    scenario : Scenario
        What was driven: road, speed, horizon, output step.
    structure : Structure
        Beam modes, pressure law, load width.
    contact : str
        Contact law.
    method : str
        The solver that ran (its name).
    solver : dict
        The solver's settings (:meth:`Solver.describe`).
    stats : dict
        Solver statistics: wall time, integrator calls, chunks redone by the fallback, ...
    """

    t: np.ndarray
    x: np.ndarray
    qdd: np.ndarray
    s: np.ndarray
    u: np.ndarray
    rC: np.ndarray
    rCd: np.ndarray
    body_acc: np.ndarray
    Q: np.ndarray
    dz: np.ndarray
    dC: np.ndarray
    wC: np.ndarray
    Q_if_contact: np.ndarray
    cumulative: np.ndarray
    energy: np.ndarray
    events: list[Event]
    params: Parameters
    scenario: Scenario
    structure: Structure
    contact: str
    method: str
    solver: dict[str, Any] = field(default_factory=dict)
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def road(self) -> dict[str, Any]:
        """Description of the road profile."""
        return self.scenario.profile.describe()

    # -- views -------------------------------------------------------------------------------------

    @property
    def n(self) -> int:
        """Number of generalised coordinates, N + 2."""
        return self.x.shape[1] // 2

    @property
    def q(self) -> np.ndarray:
        """Generalised coordinates [u1, u2, T_1..T_N] [m], shape (nt, n)."""
        return self.x[:, : self.n]

    @property
    def qd(self) -> np.ndarray:
        """Their rates [m/s], shape (nt, n)."""
        return self.x[:, self.n : 2 * self.n]

    @property
    def switches(self) -> list[Event]:
        """The lift-offs and touch-downs."""
        return [e for e in self.events if e.kind is EventKind.SWITCH]

    @property
    def lift_offs(self) -> int:
        """Number of lift-offs."""
        return sum(1 for e in self.switches if e.name == "lift-off")

    @property
    def first_lift_off(self) -> float | None:
        """Time of the first lift-off [s], or None."""
        return next((e.t for e in self.switches if e.name == "lift-off"), None)

    @checked()
    def integral(self, name: str, t_from: float = 0.0, t_to: float | None = None) -> float:
        """Integral of an integrand (see :data:`~wheelhop.model.solvers.outputs.INTEGRANDS`) over
        [t_from, t_to] [s] (``t_to`` None: the end of the run).

        The quadratures are integrated by the solver, so the value does not depend on the output
        grid; between output points it is interpolated linearly (exact at output points).
        """
        if name not in INTEGRANDS:
            raise ParameterError("integrand", name, f"must be one of {', '.join(INTEGRANDS)}")
        t_to = self.t[-1] if t_to is None else t_to
        if not self.t[0] <= t_from <= t_to <= self.t[-1]:
            raise ParameterError("window", (t_from, t_to), f"must lie within [{self.t[0]}, {self.t[-1]}] s")
        column = self.cumulative_of(name)
        return float(np.interp(t_to, self.t, column) - np.interp(t_from, self.t, column))

    @checked()
    def cumulative_of(self, name: str) -> np.ndarray:
        """The integral of the integrand ``name`` from 0 to each output time, shape (nt,)."""
        if name not in INTEGRANDS:
            raise ParameterError("integrand", name, f"must be one of {', '.join(INTEGRANDS)}")
        return self.cumulative[:, list(INTEGRANDS).index(name)]

    @checked()
    def rms(self, signal: str, t_from: float = 0.0, t_to: float | None = None) -> float:
        """RMS of ``"acc"`` (body acceleration, m/s^2) or ``"Q"`` (tyre force, N) over the window
        [t_from, t_to] [s] (``t_to`` None: the end of the run)."""
        names = {"acc": "acc_sq", "Q": "Q_sq"}
        if signal not in names:
            raise ParameterError("signal", signal, "must be 'acc' or 'Q'")
        t_to = self.t[-1] if t_to is None else t_to
        return float(np.sqrt(self.integral(names[signal], t_from, t_to) / (t_to - t_from)))

    @property
    def acc_rms(self) -> float:
        """RMS body acceleration over [0, tmax] [m/s^2]."""
        return self.rms("acc")

    @property
    def Q_rms(self) -> float:
        """RMS tyre force over [0, tmax], static load included [N]."""
        return self.rms("Q")

    @property
    def t_lc(self) -> float:
        """Total time in flight T_LC [s]."""
        return self.integral("flight")

    @property
    def acc_peak(self) -> float:
        """Largest |body acceleration| [m/s^2]."""
        return float(np.max(np.abs(self.body_acc)))

    @property
    def Q_peak(self) -> float:
        """Largest tyre force [N]."""
        return float(np.max(self.Q))

    @property
    def Q_min(self) -> float:
        """Smallest tyre force [N] at the output points (negative only for the bonded law, and for
        ``PaperRK4``, which holds s over a step and so applies the overshoot of the step in which
        the wheel lifts off; switches located by IDAS and CompiledRK4 are at Q = 0, and those
        forced by a road kink at the kink itself)."""
        return float(np.min(self.Q))

    @property
    def travel_max(self) -> float:
        """Largest |suspension travel| from the static state [m]."""
        travel = self.q[:, 0] - self.q[:, 1]
        return float(np.max(np.abs(travel - travel[0])))

    @checked(x=optional(Array(ndim=1)), points=integer_in(minimum=2))
    def beam_field(self, x: np.ndarray | None = None, points: int = 201) -> tuple[np.ndarray, np.ndarray]:
        """Road deflection w(x, t) of Eq. (18) [m], on request.

        Parameters
        ----------
        x : array, optional
            Positions along the beam [m]; default ``points`` positions over [0, L].

        Returns
        -------
        x : ndarray, shape (nx,)
        w : ndarray, shape (nx, nt)
        """
        L = self.params.road.L
        x = np.linspace(0.0, L, points) if x is None else np.asarray(x, dtype=float)
        return x, beam_deflection(self.q[:, 2:].T, x, L)

    def summary(self) -> dict[str, Any]:
        """The figures that ``wheelhop simulate --json`` prints."""
        return {
            "acc_rms": self.acc_rms,
            "Q_rms": self.Q_rms,
            "t_lc": self.t_lc,
            "acc_peak": self.acc_peak,
            "Q_peak": self.Q_peak,
            "Q_min": self.Q_min,
            "travel_max": self.travel_max,
            "lift_offs": self.lift_offs,
            "first_lift_off": self.first_lift_off,
            "events": [e.as_dict() for e in self.switches],
            "contact": self.contact,
            "method": self.method,
            "solver": self.solver,
            "road": self.road,
            "parameters": self.params.as_dict(),
            "structure": dataclasses.asdict(self.structure),
            "scenario": self.scenario_description(),
            "stats": self.stats,
        }

    # -- files ---------------------------------------------------------------------------------------

    def columns(self) -> dict[str, np.ndarray]:
        """Every per-time signal by name, as written to CSV."""
        names = ["u1", "u2"] + [f"T{l}" for l in range(1, self.n - 1)]
        cols: dict[str, np.ndarray] = {"t": self.t, "s": self.s}
        for i, name in enumerate(names):
            cols[name] = self.q[:, i]
        for i, name in enumerate(names):
            cols[f"d{name}"] = self.qd[:, i]
        for i, name in enumerate(names):
            cols[f"dd{name}"] = self.qdd[:, i]
        if self.x.shape[1] > 2 * self.n:  # the static correction's residual deflection
            cols["w_r"] = self.x[:, 2 * self.n]
        cols.update(
            body_acc=self.body_acc, Q=self.Q, Q_if_contact=self.Q_if_contact, dz=self.dz, dC=self.dC, wC=self.wC, rC=self.rC, rCd=self.rCd, u=self.u
        )
        cols["energy"] = self.energy
        for i, name in enumerate(INTEGRANDS):
            cols[f"int_{name}"] = self.cumulative[:, i]
        return cols

    @checked()
    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the result to ``.npz`` (arrays, events, summary) or ``.csv`` (one row per output
        point; events as comment lines), atomically."""
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix == ".npz":
            arrays = {
                **self.columns(),
                "event_t": np.array([e.t for e in self.events], dtype=float),
                "event_kind": np.array([e.kind.value for e in self.events], dtype=str),
                "event_name": np.array([e.name for e in self.events], dtype=str),
                "parameters_toml": np.array(self.params.to_toml()),
                "run_json": np.array(json.dumps(self.run_description(), default=float)),
            }
            write_with_atomic(path, lambda tmp: np.savez_compressed(tmp, **arrays), ".npz")
        elif suffix == ".csv":
            buffer = io.StringIO()
            for e in self.events:
                buffer.write(f"# event t={float(e.t)!r} kind={e.kind.value} name={e.name}\n")
            cols = self.columns()
            writer = csv.writer(buffer, lineterminator="\n")
            writer.writerow(cols)
            writer.writerows(zip(*(c.tolist() for c in cols.values())))
            write_text_atomic(path, buffer.getvalue())
        else:
            raise ParameterError("path", str(path), "must end in .npz or .csv")
        return path

    def scenario_description(self) -> dict[str, Any]:
        """The scenario as run: speed (also in km/h), window and output step; the paper's bump
        fields only where the road is that bump (otherwise ``road`` describes it)."""
        described = self.scenario.as_dict()
        if self.scenario.road is not None:
            for f in dataclasses.fields(Bump):
                described.pop(f.name, None)
        return {"speed_kmh": to_kmh(self.scenario.V), **described}

    def run_description(self) -> dict[str, Any]:
        """What ran: structure, scenario (the road described), contact law and solver."""
        return {
            "structure": dataclasses.asdict(self.structure),
            "scenario": self.scenario_description(),
            "road": self.road,
            "contact": self.contact,
            "solver": self.solver,
        }


@checked()
def assemble_result(
    problem: DrivenProblem,
    signals: Any,
    *,
    t: np.ndarray,
    X: np.ndarray,
    s: np.ndarray,
    u: np.ndarray,
    cumulative: np.ndarray,
    base: np.ndarray,
    params: Parameters,
    scenario: Scenario,
    solver: Any,
    events: list[Event],
    stats: dict[str, Any],
    t_road: np.ndarray | None = None,
) -> SimulationResult:
    """A :class:`SimulationResult` from output points, with every named signal evaluated.

    Parameters
    ----------
    problem : the driven problem; signals : a callable like its ``signal_function`` (compiled or
    not); t : (nt,) times; X : (nt, 2n) states; s, u : (nt,) contact states and actuator forces;
    cumulative : (nt, nq) integrals; base : the run's base parameters; t_road : (nt,) times at
    which to evaluate the road (left and right limits at kinks).

    Raises
    ------
    SolverError
        If any state or signal is not finite.
    """
    t_road = t if t_road is None else t_road
    values = dict(zip(SIGNALS, (np.asarray(v) for v in signals(t_road[None, :], X.T, s[None, :], u[None, :], base))))
    row = {k: v.ravel() for k, v in values.items() if k != "qdd"}
    bad = ~(np.isfinite(X).all(axis=1) & np.isfinite(row["body_acc"]) & np.isfinite(row["Q"]))
    if bad.any():
        i = int(np.argmax(bad))
        raise SolverError("non-finite values in the solution", float(t[i]), ContactState.of(s[i]).label)
    return SimulationResult(
        t=t,
        x=X,
        qdd=values["qdd"].T,
        s=s,
        u=u,
        rC=row["rC"],
        rCd=row["rCd"],
        body_acc=row["body_acc"],
        Q=row["Q"],
        dz=row["dz"],
        dC=np.sqrt(np.maximum(row["dC2"], 0.0)),
        wC=row["wC"],
        Q_if_contact=row["Q_if_contact"],
        cumulative=cumulative,
        energy=row["energy"],
        events=events,
        params=params,
        scenario=scenario,
        structure=problem.problem.structure,
        contact=problem.contact_law.name,
        method=solver.name,
        solver=solver.describe(),
        stats=stats,
    )
