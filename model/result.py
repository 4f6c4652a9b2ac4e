"""The result of a hybrid simulation, its summary figures and its files."""

from __future__ import annotations

import csv
import io
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from wheelhop.model.atomic import write_text_atomic, write_with_atomic
from wheelhop.model.equations import beam_deflection
from wheelhop.model.errors import ParameterError
from wheelhop.model.events import Event, EventKind
from wheelhop.model.parameters import Parameters

#: Integrals carried as quadrature states, in order. Each is the integral over [0, t] of:
QUADRATURES = (
    "acc_sq",  # body acceleration squared [m^2/s^3]
    "Q_sq",  # tyre force squared [N^2 s]
    "flight",  # 1 - s: time in flight [s]
    "dissipated",  # dissipated power [J]
    "road_work",  # power of the road profile [J]
    "actuator_work",  # power of the actuator [J]
    "patch_work",  # power of the patch-load mismatch [J]
)


@dataclass(frozen=True)
class SimulationResult:
    """Trajectories and summary figures of one run.

    Output points are the output grid (spacing ``params.run.dt``) plus every switch and every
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
    tyre_force_if_contact : ndarray, shape (nt,)
        k2 dz + c2 dz' [N]: the tyre force in contact, and what the contact guards test in flight.
    cumulative : ndarray, shape (nt, len(QUADRATURES))
        Integrals of :data:`QUADRATURES` from 0 to each output time.
    energy : ndarray, shape (nt,)
        Mechanical energy E of :mod:`wheelhop.model.energy` [J].
    events : list of Event
        Switches and discontinuities, in time order.
    params : Parameters
        The parameters of the run.
    contact : str
        Contact law.
    method : str
        Integration method.
    stats : dict
        Solver statistics: wall time, integrator calls, chunks redone by the fallback, ...
    road : dict
        Description of the road profile.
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
    tyre_force_if_contact: np.ndarray
    cumulative: np.ndarray
    energy: np.ndarray
    events: list[Event]
    params: Parameters
    contact: str
    method: str
    stats: dict[str, Any] = field(default_factory=dict)
    road: dict[str, Any] = field(default_factory=dict)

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
        return self.x[:, self.n :]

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

    def integral(self, name: str, t_from: float = 0.0, t_to: float | None = None) -> float:
        """Integral of a quadrature (see :data:`QUADRATURES`) over [t_from, t_to].

        The quadratures are integrated by the solver, so the value does not depend on the output
        grid; between output points it is interpolated linearly (exact at output points).
        """
        if name not in QUADRATURES:
            raise ParameterError("quadrature", name, f"must be one of {', '.join(QUADRATURES)}")
        t_to = self.t[-1] if t_to is None else t_to
        if not self.t[0] <= t_from <= t_to <= self.t[-1]:
            raise ParameterError("window", (t_from, t_to), f"must lie within [{self.t[0]}, {self.t[-1]}] s")
        column = self.cumulative[:, QUADRATURES.index(name)]
        return float(np.interp(t_to, self.t, column) - np.interp(t_from, self.t, column))

    def rms(self, signal: str, t_from: float = 0.0, t_to: float | None = None) -> float:
        """RMS of ``"acc"`` (body acceleration, m/s^2) or ``"Q"`` (tyre force, N) over a window."""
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
        """Smallest tyre force [N] (negative only for the bonded law)."""
        return float(np.min(self.Q))

    @property
    def travel_max(self) -> float:
        """Largest |suspension travel| from the static state [m]."""
        travel = self.q[:, 0] - self.q[:, 1]
        return float(np.max(np.abs(travel - travel[0])))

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
            "road": self.road,
            "parameters": self.params.as_dict(),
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
        cols.update(body_acc=self.body_acc, Q=self.Q, Q_if_contact=self.tyre_force_if_contact, dz=self.dz, dC=self.dC, wC=self.wC, rC=self.rC, rCd=self.rCd, u=self.u)
        cols["energy"] = self.energy
        for i, name in enumerate(QUADRATURES):
            cols[f"int_{name}"] = self.cumulative[:, i]
        return cols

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
            }
            write_with_atomic(path, lambda tmp: np.savez_compressed(tmp, **arrays), ".npz")
        elif suffix == ".csv":
            buffer = io.StringIO()
            for e in self.events:
                buffer.write(f"# event t={e.t!r} kind={e.kind.value} name={e.name}\n")
            cols = self.columns()
            writer = csv.writer(buffer, lineterminator="\n")
            writer.writerow(cols)
            writer.writerows(zip(*(c.tolist() for c in cols.values())))
            write_text_atomic(path, buffer.getvalue())
        else:
            raise ParameterError("--save", str(path), "must end in .npz or .csv")
        return path
