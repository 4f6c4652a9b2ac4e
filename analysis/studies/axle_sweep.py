"""Sweeps and lift-off maps of a vehicle with axles: a run set-up and its task for
:mod:`wheelhop.analysis.studies.sweep` and :mod:`wheelhop.analysis.studies.liftoff_map`.

Each run is :func:`~wheelhop.analysis.studies.axle_run.run_axles` on the run's configuration and
vehicle: the values varied are the configuration's fields (``speed`` in km/h, as for the quarter
car) and the vehicle's own, by the names of its table: the body's (``mass``, ``pitch_inertia``; an
articulated vehicle's ``tractor_mass``, ...) and each axle's, suffixed with its number, front first
(``k_tyre_1``, ``position_2``, ...; :func:`vehicle_field_metadata`). A value that breaks a rule tying
several values together (the static tyre deflection below r0, the axles' order) fails its run, as a
quarter car's does. Its row
carries the quarter car's figures with the vehicle's meaning (:func:`~wheelhop.analysis.studies.axle_run.axle_summary`),
``pitch_acc_rms``, ``first_lift_off_axle`` (the axle that leaves the road first, 1 = the front;
empty if none does) and each axle's ``Q_rms_i``, ``Q_min_i``, ``t_lc_i``, ``lift_offs_i``,
``first_lift_off_i`` (i = 1 the front).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from wheelhop.analysis.studies.axle_run import axle_scenario, axle_setup, axle_summary, run_axles
from wheelhop.analysis.studies.config import Config
from wheelhop.analysis.studies.parallel import RESULT_COLUMNS, RunSetup, RunTask, apply_values
from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import checked_fields
from wheelhop.model.physics.axles import BodiesOnAxles
from wheelhop.model.physics.vehicle_library import AXLE_LIBRARY, built_in
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.base import Capability
from wheelhop.model.solvers.crossing_result import CrossingResult

#: Each axle's figures in a row, suffixed _1, _2, ... (front first).
AXLE_COLUMNS = ("Q_rms", "Q_min", "t_lc", "lift_offs", "first_lift_off")
#: The run's status columns (the quarter car's last three).
STATUS = ("status", "error", "seconds")


def _body_fields() -> dict[str, dict[str, Any]]:
    """The body fields of the built-in vehicles' kinds (a rigid body's, an articulated one's)."""
    return {f.name: dict(f.metadata) for name in AXLE_LIBRARY for f in checked_fields(type(built_in(name)))}


def _axle_fields() -> dict[str, dict[str, Any]]:
    """An axle's fields."""
    return {f.name: dict(f.metadata) for f in checked_fields(type(built_in("half-car").all_axles()[0]))}


@checked()
def vehicle_field_metadata(name: str) -> dict[str, Any] | None:
    """The metadata (kind, unit, doc, rule) of a vehicle's value a study can vary: a body field
    (``mass``, ``pitch_inertia``, ``tractor_mass``, ...) or an axle's, ``FIELD_i`` (i = 1 the front
    axle: ``k_tyre_1``); None for another name."""
    body = _body_fields()
    if name in body:
        return body[name]
    head, _, index = name.rpartition("_")
    axle = _axle_fields()
    if head in axle and index.isdigit() and int(index) >= 1:
        return {**axle[head], "doc": f"axle {int(index)}: {axle[head]['doc']}"}
    return None


@checked()
def vehicle_fields(vehicle: BodiesOnAxles) -> tuple[str, ...]:
    """The names of ``vehicle``'s values a study can vary (:func:`vehicle_field_metadata`)."""
    axle = tuple(_axle_fields())
    return (*(f.name for f in checked_fields(type(vehicle))), *(f"{a}_{i + 1}" for i in range(vehicle.n_axles) for a in axle))


@checked()
def with_vehicle_values(vehicle: BodiesOnAxles, values: dict[str, Any]) -> BodiesOnAxles:
    """``vehicle`` with the named values set (:func:`vehicle_fields`); its own rules checked."""
    own = vehicle_fields(vehicle)
    for name in values:
        if name not in own:
            raise ParameterError(name, values[name], f"is not a value of this vehicle ({', '.join(own)})")
    body = {k: v for k, v in values.items() if k in {f.name for f in checked_fields(type(vehicle))}}
    changes: dict[int, dict[str, Any]] = {}
    for k, v in values.items():
        if k not in body:
            head, _, index = k.rpartition("_")
            changes.setdefault(int(index), {})[head] = v
    axles = [dataclasses.replace(a, **changes.get(i + 1, {})) for i, a in enumerate(vehicle.all_axles())]
    # The axles sit in the vehicle's tuple fields (a body's, or a tractor's and a semitrailer's), in order.
    groups, start = {}, 0
    for f in dataclasses.fields(vehicle):
        value = getattr(vehicle, f.name)
        if isinstance(value, tuple) and value and all(a in vehicle.all_axles() for a in value):
            groups[f.name] = tuple(axles[start : start + len(value)])
            start += len(value)
    return dataclasses.replace(vehicle, **body, **groups)


@dataclass(frozen=True)
class AxleRunSetup(RunSetup):
    """What every run of a study of a vehicle with axles shares: :class:`RunSetup`'s and the
    vehicle. The solver must run crossings (``auto``, IDAS, CVODES, the exponential integrator)."""

    vehicle: Any = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.vehicle, BodiesOnAxles):
            raise ParameterError("vehicle", type(self.vehicle).__name__, "must be a vehicle with axles")
        if Capability.CROSSINGS not in self.solver.capabilities:
            raise ParameterError("solver", self.solver.name, "does not run a vehicle with axles (choose auto, idas, cvodes or exponential)")

    @checked()
    def scenario(self, config: Config) -> Scenario:
        """The scenario of a run with configuration ``config`` (a sampled road long enough for the
        axles, :func:`~wheelhop.analysis.studies.axle_run.axle_scenario`)."""
        return axle_scenario(self.road, config.scenario, config.iso8608, self.vehicle)

    def validate(self) -> None:
        """The base run's road and the vehicle on it, checked before any run starts."""
        scenario = self.scenario(self.config)
        s = self.config.structure
        axle_setup(self.vehicle, self.config.params, s.N, scenario, pressure_law=s.pressure_law, load_width=s.load_width, contact=self.contact)

    @checked()
    def simulate(self, values: dict[str, float]) -> CrossingResult:
        """The run with ``values`` set."""
        own = set(vehicle_fields(self.vehicle))
        config = apply_values(self.config, {k: v for k, v in values.items() if k not in own})
        vehicle = with_vehicle_values(self.vehicle, {k: v for k, v in values.items() if k in own})
        s = config.structure
        return run_axles(vehicle, config.params, s.N, self.scenario(config), pressure_law=s.pressure_law, load_width=s.load_width,
                         contact=self.contact, solver=self.solver)  # fmt: skip

    def describe(self) -> dict[str, Any]:
        return {**super().describe(), "vehicle": dataclasses.asdict(self.vehicle)}

    def columns(self) -> tuple[str, ...]:
        own = tuple(c for c in RESULT_COLUMNS if c not in STATUS)
        axles = tuple(f"{c}_{i + 1}" for i in range(self.vehicle.n_axles) for c in AXLE_COLUMNS)
        return (*own, "pitch_acc_rms", "first_lift_off_axle", *axles, *STATUS)

    @checked()
    def task(self, id: str, values: tuple[tuple[str, float], ...] = ()) -> RunTask:
        return AxleRunTask(id, self, values)


@dataclass(frozen=True)
class AxleRunTask(RunTask):
    """One run of a vehicle with axles: its row (see the module docstring)."""

    def run(self) -> dict[str, Any]:
        values = dict(self.values)
        summary = axle_summary(self.setup.simulate(values), self.setup.contact)
        row: dict[str, Any] = {"id": self.id, **values, **{k: summary[k] for k in ("acc_rms", "Q_rms", "t_lc", "lift_offs", "first_lift_off")}}
        row["pitch_acc_rms"] = summary["pitch_acc_rms"]
        row["first_lift_off_axle"] = summary["events"][0]["axle"] if summary["lift_offs"] else None
        for i, axle in enumerate(summary["axles"]):
            row.update({f"{c}_{i + 1}": axle[c] for c in AXLE_COLUMNS})
        return row
