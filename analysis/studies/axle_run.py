"""One run of a vehicle with axles on the road a quarter-car command describes.

The quarter car's commands (``simulate``, ``sweep``, ``liftoff-map``) describe a road by a
:class:`~wheelhop.analysis.studies.config.Config` (the paper's beam, N, the speed, the window) and
a road profile. A vehicle with axles runs on it through the crossing model
(:func:`~wheelhop.model.solvers.crossing.simulate_crossing`):

- N = 0, the rigid road: the vehicle drives the profile, the front axle reading it at V t and
  axle i at V t - d_i (d_i its distance behind the front axle), so each axle meets a bump at its
  own time (a road sampled from xi = 0, as ISO 8608's, is read from the last axle's start: the
  front axle at d_n + V t, :func:`road_lead`). The crossing model has no rigid road of its own (it needs a span): the vehicle is kept
  on the rigid approach of a span it never reaches, whose one mode stays at rest.
- N > 0, the paper's deformable road: the beam of length L (the paper's section, foundation and
  load width) under the vehicle, its centre of gravity fixed above mid-span, axle i's patch loading
  the beam at L/2 + its position, the road moving beneath. ``N`` counts the paper's symmetric modes
  (as for the quarter car); an axle off mid-span also loads the antisymmetric ones between them, so
  the beam carries all the modes sin(k pi x / L), k = 1..2N.

:func:`axle_summary` gives the ``simulate --json`` figures: the quarter car's keys with the
vehicle's meaning, ``pitch_acc_rms`` and a list ``axles``, front first (the bridge command's
per-axle summary, :meth:`~wheelhop.model.physics.axles.BodiesOnAxles.crossing_summary`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from wheelhop.analysis.studies.roads import RoadSpec
from wheelhop.model.arguments import checked
from wheelhop.model.axle_road import axle_setup, check_axle_vehicle, road_lead
from wheelhop.model.physics.axles import BodiesOnAxles
from wheelhop.model.physics.iso8608 import ISO8608
from wheelhop.model.physics.parameters import Parameters, Vehicle
from wheelhop.model.physics.vehicle_library import axles_from_table
from wheelhop.model.physics.vehicles import Passage
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.crossing import simulate_crossing
from wheelhop.model.solvers.crossing_result import CrossingResult


@checked()
def axle_scenario(road: RoadSpec, scenario: Scenario, iso: ISO8608 | None, vehicle: BodiesOnAxles) -> Scenario:
    """``scenario`` driving ``road`` (:meth:`RoadSpec.scenario`), a sampled road built long enough
    for the front axle's lead (:func:`road_lead`)."""
    driven = road.scenario(scenario, iso)
    lead = road_lead(vehicle, driven.profile)
    if lead == 0.0:
        return driven
    longer = dataclasses.replace(scenario, tmax=scenario.tmax + lead / scenario.V)
    return dataclasses.replace(scenario, road=road.profile_for(longer, iso))


@checked()
def run_axles(vehicle: BodiesOnAxles, params: Parameters, N: int, scenario: Scenario, *, pressure_law: str = "uniform", load_width: str = "paper",
              contact: str = "unilateral", solver: Any = None, progress: Any = None) -> CrossingResult:  # fmt: skip
    """Simulate ``vehicle`` on the quarter car's road (:func:`axle_setup`) from its static state."""
    span, traffic, structure = axle_setup(vehicle, params, N, scenario, pressure_law=pressure_law, load_width=load_width, contact=contact)
    return simulate_crossing(span, traffic, structure=structure, g=params.g, solver=solver, progress=progress)


def _states(result: CrossingResult) -> np.ndarray:
    return result.x[:, 2 * result.N :]


@checked()
def pitch_acceleration(result: CrossingResult) -> np.ndarray:
    """The (first) body's pitch acceleration at the output points [rad/s^2] (nose down positive)."""
    vehicle = result.traffic.passages[0].vehicle
    check_axle_vehicle(vehicle)
    return vehicle.pitch_acceleration(_states(result))


@checked()
def suspension_travel(result: CrossingResult) -> np.ndarray:
    """Each axle's suspension travel from its static value (n, axles) [m]: the body over the axle
    (its bounce, and its pitch times the axle's position) less the axle."""
    vehicle = result.traffic.passages[0].vehicle
    check_axle_vehicle(vehicle)
    M, _, K = vehicle.matrices()
    n = vehicle.n_axles
    q = _states(result)[:, : M.shape[0]]
    # The suspension spring of axle i is the row of K coupling the bodies to u_i: its deflection is
    # -(K[u_i, bodies] . q_bodies) / k_s,i + u_i.
    ks = np.array([a.k_suspension for a in vehicle.all_axles()])
    nq = M.shape[0] - n
    body = -(q[:, :nq] @ K[nq:, :nq].T) / ks
    travel = body - q[:, nq:]
    return travel - travel[0]


def _rms(t: np.ndarray, y: np.ndarray) -> float:
    span = t[-1] - t[0]
    return float(np.sqrt(np.trapezoid(y * y, t) / span)) if span > 0 else math.nan


@checked()
def axle_summary(result: CrossingResult, contact: str = "unilateral", road: dict[str, Any] | None = None, name: str | None = None) -> dict[str, Any]:
    """The ``simulate --json`` figures of a vehicle with axles over the whole window.

    ``acc_rms``, ``acc_peak``: the body's acceleration at its centre of gravity [m/s^2];
    ``pitch_acc_rms`` [rad/s^2]; ``Q_rms``: the RMS of the axles' summed tyre force (the road's
    load, static included), ``Q_peak``, ``Q_min``: the largest and least tyre force of any axle
    [N]; ``t_lc``: the axles' times in flight summed [s]; ``travel_max``: the largest suspension
    travel of any axle from its static value [m]; ``lift_offs`` (all axles) and
    ``first_lift_off`` (the earliest) [s]; ``axles``, front first (the bridge's per-axle summary);
    ``events``: the switches, each with its axle (``axle``, 1 = the front); ``vehicle``: its values,
    its kind and ``name`` (as given, e.g. the built-in name).
    """
    vehicle = result.traffic.passages[0].vehicle
    check_axle_vehicle(vehicle)
    t, R = result.t, result.signals["R"][:, result.contact_columns(0)]
    axles = vehicle.crossing_summary(result, 0)["axles"]
    names = [p.name for p in vehicle.contact_points]
    # A vehicle of one contact point has its switches unnamed (contact None): its one axle's.
    events = [{**e.as_dict(), "axle": names.index(e.contact) + 1 if e.contact in names else 1} for e in result.switches(0)]
    lifts = [a["first_lift_off"] for a in axles if a["first_lift_off"] is not None]
    acc = result.signals["body_acc"][:, 0]
    return {
        "acc_rms": _rms(t, acc),
        "Q_rms": _rms(t, R.sum(axis=1)),
        "t_lc": float(sum(a["t_lc"] for a in axles)),
        "acc_peak": float(np.max(np.abs(acc))),
        "Q_peak": float(np.max(R)),
        "Q_min": float(np.min(R)),
        "travel_max": float(np.max(np.abs(suspension_travel(result)))),
        "lift_offs": int(sum(a["lift_offs"] for a in axles)),
        "first_lift_off": min(lifts) if lifts else None,
        "pitch_acc_rms": _rms(t, pitch_acceleration(result)),
        "axles": axles,
        "events": events,
        "contact": contact,
        "method": result.solver.get("name", ""),
        "solver": result.solver,
        "road": road if road is not None else result.traffic.profile.describe(),
        "vehicle": {"name": name or Passage(vehicle).kind, "kind": Passage(vehicle).kind, **dataclasses.asdict(vehicle)},
        "structure": {"N": 0 if _rigid(result) else result.N // 2, "beam_modes": 0 if _rigid(result) else result.N},
        "scenario": {"V": result.traffic.passages[0].V, "tmax": float(result.t[-1]), "dt": result.traffic.dt},
        "stats": result.stats,
    }


def _rigid(result: CrossingResult) -> bool:
    return result.traffic.passages[0].path != "fixed"


@checked()
def quarter_car_axles(vehicle: Vehicle) -> BodiesOnAxles:
    """The quarter car ``vehicle`` as the vehicle of one axle under its centre of gravity, built
    from its table (:func:`~wheelhop.model.physics.vehicle_library.axles_from_table`): body m1,
    axle m2, suspension k1, c1, tyre k2, c2, r0, bL. Its pitch inertia (m1 x 1 m^2) is immaterial:
    the pitch is free (no spring acts on it) and stays at rest."""
    v = vehicle
    axle = {"position": 0.0, "mass": v.m2, "k_suspension": v.k1, "c_suspension": v.c1, "k_tyre": v.k2, "c_tyre": v.c2, "r0": v.r0, "bL": v.bL}
    return axles_from_table({"mass": v.m1, "pitch_inertia": v.m1 * 1.0, "axles": [axle]}, "the quarter car")


#: The figures of a run as printed: name, unit, decimals (the quarter car's, and the pitch).
FIGURES = (("acc_rms", "m/s^2", 4), ("pitch_acc_rms", "rad/s^2", 4), ("Q_rms", "N", 1), ("t_lc", "s", 4), ("acc_peak", "m/s^2", 4),
           ("Q_peak", "N", 1), ("Q_min", "N", 1), ("travel_max", "m", 4), ("lift_offs", "", 0))  # fmt: skip


@checked()
def format_axle_run(summary: dict[str, Any]) -> str:
    """The summary figures (:func:`axle_summary`), each axle's, and the switches with their axles."""
    s = summary
    where = "rigid road" if s["structure"]["N"] == 0 else f"the paper's road, N = {s['structure']['N']}"
    lines = [f"{s['vehicle']['name']} on {s['road'].get('road', 'the road')}, {where}, at {3.6 * s['scenario']['V']:.1f} km/h, "
             f"{s['contact']} contact, {s['method']}"]  # fmt: skip
    for key, unit, digits in FIGURES:
        value = s[key]
        text = f"{value:d}" if isinstance(value, int) else f"{value:.{digits}f}"
        lines.append(f"  {key:>13} = {text.lstrip('-') if float(text) == 0.0 else text} {unit}".rstrip())
    for a in s["axles"]:
        first = "" if a["first_lift_off"] is None else f", first lift-off at t = {a['first_lift_off']:.6f} s"
        lines.append(
            f"  {a['name']}: Q_rms = {a['Q_rms']:.1f} N, Q_min = {a['Q_min']:.1f} N, t_lc = {a['t_lc']:.4f} s, {a['lift_offs']} lift-offs{first}"
        )
    for e in s["events"]:
        lines.append(f"  {e['kind']:>13} of axle {e['axle']} at t = {e['t']:.6f} s")
    return "\n".join(lines)
