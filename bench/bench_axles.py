"""Vehicles with axles (issue 21): one crossing of the classic 25 m span at 100 km/h with N = 20
modes, the quarter car against the half car, truck-2, truck-3, a five-axle rigid vehicle and the
tractor-semitrailer, on the default path; the half car over the paper's bump (100 km/h, 5 s) on a
rigid road (kept on the approach) and on the paper's road with N = 5 beam modes (fixed at
mid-span, the road beneath), against the quarter car through the same crossing model and on its
own default path (``simulate``, N = 0 and N = 5), in the same run, with the issue's targets on the
CPU-time ratios (<= 2x rigid, <= 3x with N = 5); and the tractor-semitrailer's 60-speed
amplification curve on 2 workers. CPU and wall time, median of repeats.

Run: ``python bench/bench_axles.py [--no-curve]``; the figures go to ``bench/results/bench_axles.json``.
"""

from __future__ import annotations

import dataclasses
import statistics
import sys
import time

from common import Results, cpu_time, machine

from wheelhop.model.axle_road import axle_setup
from wheelhop.model.physics.axles import Axle, BodiesOnAxles, axle_vehicle
from wheelhop.model.physics.crossing import CrossingStructure
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters, Road, Vehicle
from wheelhop.model.physics.roads import ParabolicBump
from wheelhop.model.physics.span import Span
from wheelhop.model.physics.vehicle_library import built_in
from wheelhop.model.physics.vehicles import Passage
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.crossing import simulate_crossing
from wheelhop.model.solvers.exponential import Exponential
from wheelhop.model.solvers.simulate import simulate
from wheelhop.model.traffic import Traffic

V = 100 / 3.6


def five_axles():  # type: ignore[no-untyped-def]
    """A five-axle rigid vehicle for the timing (composed: truck-3's front axle and four rear axles
    with VBI-2D's semitrailer axle values)."""
    front = built_in("truck-3").axles[0]
    rear = tuple(Axle(position=p, mass=750.0, k_suspension=750e3, c_suspension=10e3, k_tyre=3500e3, c_tyre=3e3) for p in (-1.0, -2.3, -5.0, -6.3))
    return axle_vehicle(mass=32000.0, pitch_inertia=400000.0, axles=(front, *rear))


def timed(fn, repeat: int = 5) -> tuple[float, float, object]:  # type: ignore[no-untyped-def]
    result = fn()  # warm-up: builds and caches the model
    cpu, wall = [], []
    for _ in range(repeat):
        c, w = time.process_time(), time.perf_counter()
        result = fn()
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - w)
    return statistics.median(cpu), statistics.median(wall), result


def crossing(vehicle, N: int = 20):  # type: ignore[no-untyped-def]
    traffic = Traffic(passages=(Passage(vehicle, V=V, entry=0.2),), road=ParabolicBump(0.5, 0.02, start=12.0), approach=8.0)
    return lambda: simulate_crossing(Span(zeta=0.02), traffic, structure=CrossingStructure(N=N, kinds=(Passage(vehicle).kind,)))


def rigid_road(vehicle):  # type: ignore[no-untyped-def]
    """The rigid road as the simulator's commands run it (model/axle_road.py ``axle_setup``, N = 0:
    no span modes, the vehicle alone on the approach): the paper's bump met at t = 0.5 s, 5 s."""
    if isinstance(vehicle, BodiesOnAxles):
        span, traffic, structure = axle_setup(vehicle, Parameters(), 0, Scenario(V=V, tmax=5.0))
    else:
        span, traffic, structure = rigid_quarter_car(vehicle)
    return lambda: simulate_crossing(span, traffic, structure=structure)


def rigid_quarter_car(vehicle):  # type: ignore[no-untyped-def]
    # The paper's bump (L_E, h_E), met at t = 0.5 s: the vehicle starts V entry before the span, at xi = approach - V entry = 20 m.
    bump = ParabolicBump(0.8, 0.15, start=20.0 + V * 0.5)
    traffic = Traffic(passages=(Passage(vehicle, V=V, entry=10.0),), road=bump, approach=V * 10.0 + 20.0, duration=5.0)
    return Span(), traffic, CrossingStructure(N=0, kinds=(Passage(vehicle).kind,))


def paper_road(vehicle, N: int = 5):  # type: ignore[no-untyped-def]
    """The paper's deformable road (its beam, the paper's load width), the vehicle fixed at mid-span
    with the road beneath: the paper's bump met by the front axle at t = 0.5 s, 5 s."""
    traffic = Traffic(passages=(Passage(vehicle, V=V, path="fixed"),), road=ParabolicBump(0.8, 0.15, start=V * 0.5), duration=5.0)
    span = Span.from_road(Road(), load_width=Vehicle().bL)
    return lambda: simulate_crossing(span, traffic, structure=CrossingStructure(N=N, kinds=(Passage(vehicle).kind,)))


def quarter_car_default(N: int):  # type: ignore[no-untyped-def]
    """The quarter car on its own default path: ``simulate`` over the paper's bump at the same speed."""
    return lambda: simulate(None, Scenario(V=V), structure=Structure(N=N))


def half_car_ratios(results: Results) -> None:
    """The issue's targets: the half car over the paper's bump, 5 s, on the rigid road <= 2x the
    quarter car's time on the default path, with N = 5 beam modes <= 3x (CPU time, same run)."""
    print("paper's bump, 100 km/h, 5 s: the half car against the quarter car's default path (simulate)")
    for title, default, half, limit in (
        ("rigid road", quarter_car_default(0), rigid_road(built_in("half-car")), 2.0),
        ("paper's road, N = 5", quarter_car_default(5), paper_road(built_in("half-car")), 3.0),
    ):
        cpu_q, wall_q, rq = timed(default)
        cpu_h, wall_h, rh = timed(half)
        results.time(f"{title}, paper's bump, 5 s: quarter car, default path (simulate)", cpu_q, wall_q, scheme=rq.stats["scheme"].split(",")[0])
        results.time(f"{title}, paper's bump, 5 s: half-car (crossing model)", cpu_h, wall_h, switches=len(rh.switches()))
        results.value(f"{title}, paper's bump, 5 s: half-car / quarter car (default path), CPU", round(cpu_h / cpu_q, 3), "x", f"<= {limit:g}x")
        print(f"  {title:<20} quarter car {cpu_q:6.3f} s CPU ({wall_q:.3f} wall), half car {cpu_h:6.3f} s CPU ({wall_h:.3f} wall):"
              f" {cpu_h / cpu_q:.2f}x  target <= {limit:g}x: {'OK' if cpu_h <= limit * cpu_q else 'MISSED'}")  # fmt: skip
        if limit == 2.0:
            rigid_alternatives(results, cpu_q)


def rigid_alternatives(results: Results, cpu_q: float) -> None:
    """The half car on the rigid road the other ways, against the same quarter car: the
    exponential integrator (Auto's choice while the rigid road carried a span mode), and the
    vehicle kept on a span's approach with one mode at rest (N = 1: the state 10 entries, not 8)."""
    car = built_in("half-car")
    span, traffic, structure = axle_setup(car, Parameters(), 0, Scenario(V=V, tmax=5.0))
    for name, run in (
        ("exponential integrator (N = 0)", lambda: simulate_crossing(span, traffic, structure=structure, solver=Exponential())),
        ("a span mode at rest (N = 1), default solver", lambda: simulate_crossing(span, traffic, structure=dataclasses.replace(structure, N=1))),
    ):
        cpu, wall, r = timed(run)
        results.time(f"rigid road, paper's bump, 5 s: half-car, {name}", cpu, wall, scheme=r.stats["scheme"].split(",")[0])
        results.value(f"rigid road, paper's bump, 5 s: half-car, {name} / quarter car (default path), CPU", round(cpu / cpu_q, 3), "x")
        print(f"    half car, {name:<44} {cpu:6.3f} s CPU ({wall:.3f} wall): {cpu / cpu_q:.2f}x  ({r.stats['scheme'].split(',')[0]})")


def main(results: Results) -> None:
    print(machine())
    print(f"{'case':<58} {'CPU [s]':>8} {'wall [s]':>9} {'ratio':>6}  scheme")
    for title, make in (
        ("25 m span, N = 20, 100 km/h:", crossing),
        ("rigid road, paper's bump, 5 s:", rigid_road),
        ("paper's road, N = 5, paper's bump, 5 s:", paper_road),
    ):
        print(title)
        base = None
        vehicles = [("quarter car", Vehicle()), ("half-car", built_in("half-car"))]
        if make is crossing:
            vehicles += [
                ("truck-2", built_in("truck-2")),
                ("truck-3", built_in("truck-3")),
                ("five-axle rigid", five_axles()),
                ("tractor-semitrailer (1 + 2 + 2)", built_in("tractor-semitrailer")),
            ]
        for name, vehicle in vehicles:
            cpu, wall, r = timed(make(vehicle))
            base = base or cpu
            limited = name.startswith(("five", "tractor"))
            target = "  target <= 1 s: " + ("OK" if wall <= 1.0 else "MISSED") if limited else ""
            results.time(f"{title.rstrip(':')}: {name}", cpu, wall, "<= 1 s" if limited else None, switches=len(r.switches()))
            print(f"  {name:<56} {cpu:8.3f} {wall:9.3f} {cpu / base:6.2f}  {r.stats['scheme'].split(',')[0]}, {len(r.switches())} switches{target}")


def amplification_curve(results: Results) -> None:
    """The tractor-semitrailer's amplification over 60 speeds on 2 workers (start-up included)."""
    from wheelhop.analysis.studies.bridge import speed_sweep
    from wheelhop.analysis.studies.bridge_case import BridgeCase

    base = BridgeCase()
    case = dataclasses.replace(base, passages=(dataclasses.replace(base.passages[0], vehicle=built_in("tractor-semitrailer")),))
    speeds = [10.0 + 5.0 * i for i in range(60)]
    c, w = cpu_time(), time.perf_counter()
    rows = speed_sweep(case, speeds, workers=2, show_progress=False)
    wall, cpu = time.perf_counter() - w, cpu_time() - c
    failed = sum(1 for r in rows if r["status"] != "ok")
    print(f"  tractor-semitrailer, 60 speeds, 2 workers ({failed} failed): wall {wall:.1f} s (CPU {cpu:.1f} s, the workers' included)"
          f"  target <= 60 s: {'OK' if wall <= 60.0 else 'MISSED'}")  # fmt: skip
    results.time("tractor-semitrailer amplification curve, 60 speeds, 2 workers", cpu, wall, "<= 60 s", failed=failed)


if __name__ == "__main__":
    results = Results("bench_axles")
    main(results)
    half_car_ratios(results)
    if "--no-curve" not in sys.argv:
        amplification_curve(results)
    results.write()
