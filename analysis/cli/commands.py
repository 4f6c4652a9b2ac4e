"""The commands: for each, a setup of its options and a handler that runs the study.

Handlers check everything they can (options, output paths, plot format) before any work, write
the files they were asked for, and print through :class:`Output`. The tables they print are
formatted by the studies themselves.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

from wheelhop.analysis.cli.options import (
    METHODS,
    Output,
    add_contact,
    add_road,
    add_run,
    check_not_set,
    check_plot,
    check_size,
    config_from,
    road_from,
    solver_from,
)

# Exit codes: 0 done; 1 the computation failed (some runs of a study, a solver); 2 bad input.
EXIT_FAILED = 1


# -- table1 ------------------------------------------------------------------------------------


def setup_table1(p: argparse.ArgumentParser) -> None:
    p.add_argument("--method", choices=METHODS, default="auto", help="auto (default), idas, cvodes, exponential or paper-rk4")


def run_table1(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.table1 import WHY_YES_DIFFERS, format_table, table1
    from wheelhop.model.errors import ParameterError

    config = config_from(args)
    if any(item.partition("=")[0].strip() in ("V", "speed") for item in args.assignments):
        raise ParameterError("--set", "V", "table1 runs at Table 1's six speeds (5-30 km/h): the speed cannot be set")
    check_plot(args)
    args.compiled, args.events = False, None
    rows = table1(config.params, config.structure, config.scenario, solver=solver_from(args))
    if args.plot:
        from wheelhop.analysis.studies.plots import save_figure, table1_figure

        save_figure(table1_figure(rows), args.plot)
    out.emit(args.json, lambda: {"rows": [r.as_dict() for r in rows], "note": WHY_YES_DIFFERS}, lambda: format_table(rows))
    return 0


# -- simulate ----------------------------------------------------------------------------------


def setup_simulate(p: argparse.ArgumentParser) -> None:
    add_run(p)
    add_contact(p)
    p.add_argument("--save", metavar="FILE", help="write the result to .npz or .csv")
    add_road(p)


def run_simulate(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.progress import time_progress
    from wheelhop.analysis.studies.reports import format_run
    from wheelhop.model.errors import ParameterError
    from wheelhop.model.files import check_writable
    from wheelhop.model.solvers.simulate import simulate

    config = config_from(args)
    road = road_from(args)
    solver = solver_from(args)
    scenario = road.scenario(config.scenario, config.iso8608)
    if args.save:
        if not args.save.lower().endswith((".npz", ".csv")):
            raise ParameterError("--save", args.save, "must end in .npz or .csv")
        check_writable(args.save)
    check_plot(args)
    run = dict(structure=config.structure, solver=solver)
    with time_progress(scenario.tmax, f"simulate ({args.contact})") as progress:
        result = simulate(config.params, scenario, contact=args.contact, progress=progress, **run)
    if args.save:
        result.save(args.save)
    if args.plot:
        from wheelhop.analysis.studies.plots import save_figure, simulation_figure

        bonded = result
        if args.contact != "bonded":
            with time_progress(scenario.tmax, "simulate (bonded, for the figure)") as progress:
                bonded = simulate(config.params, scenario, contact="bonded", progress=progress, **run)
        save_figure(simulation_figure(result, bonded), args.plot)
    out.emit(args.json, lambda: result.summary(), lambda: format_run(result))
    return 0


# -- convergence -------------------------------------------------------------------------------


def setup_convergence(p: argparse.ArgumentParser) -> None:
    p.add_argument("--max-modes", type=int, default=20, metavar="N", help="largest N (default 20)")
    p.add_argument("--speed", type=float, metavar="KMH", help="vehicle speed [km/h] (default 15)")
    add_contact(p, ("unilateral", "paper"))
    p.add_argument("--static-correction", action="store_true", help="also run each N with the modes above it kept quasi-statically")


def run_convergence(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.convergence import convergence, format_table
    from wheelhop.model.errors import ParameterError

    config = config_from(args)
    if args.max_modes < 1:
        raise ParameterError("--max-modes", args.max_modes, "must be >= 1")
    check_size(args, "--max-modes", args.max_modes)
    check_plot(args)
    paper_N = 5
    rows = convergence(config.params, config.structure, config.scenario, range(1, args.max_modes + 1), contact=args.contact,
                       static_correction=args.static_correction)  # fmt: skip
    if args.plot:
        from wheelhop.analysis.studies.plots import convergence_figure, save_figure

        save_figure(convergence_figure(rows, args.max_modes, paper_N), args.plot)
    out.emit(args.json, lambda: {"rows": rows, "reference_N": args.max_modes, "paper_N": paper_N}, lambda: format_table(rows, config.scenario.V, args.contact, args.max_modes, paper_N))
    return 0


# -- modes -------------------------------------------------------------------------------------


def setup_modes(p: argparse.ArgumentParser) -> None:
    p.add_argument("--modes", type=int, metavar="N", help="number of beam modes (0: rigid road)")
    p.add_argument("--flight", action="store_true", help="linearise the flight equations (s = 0) instead of contact")


def run_modes(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.modes import format_table, modes
    from wheelhop.model.linearise import linearise
    from wheelhop.model.physics.contact import ContactState

    config = config_from(args)
    check_plot(args)
    state = ContactState.FLIGHT if args.flight else ContactState.CONTACT
    found = modes(linearise(config.params, config.structure, state), config.params)
    if args.plot:
        from wheelhop.analysis.studies.plots import modes_figure, save_figure

        save_figure(modes_figure(found, state), args.plot)
    out.emit(args.json, lambda: {"modes": [m.as_dict() for m in found], "contact": not args.flight, "N": config.structure.N}, lambda: format_table(found, state, config.structure.N))
    return 0


# -- bode --------------------------------------------------------------------------------------


def setup_bode(p: argparse.ArgumentParser) -> None:
    p.add_argument("--speed", type=float, metavar="KMH", help="speed for the wavelength axis [km/h] (default 15)")
    p.add_argument("--modes", type=int, metavar="N", help="number of beam modes of the deformable road")
    p.add_argument("--fmin", type=float, default=0.1, help="lowest frequency [Hz] (default 0.1)")
    p.add_argument("--fmax", type=float, default=100.0, help="highest frequency [Hz] (default 100)")
    p.add_argument("--points", type=int, default=1000, help="number of frequencies (default 1000)")
    p.add_argument("--load-width", action="store_true", help="also show the consistent load width against the paper's")


def run_bode(args: argparse.Namespace, out: Output) -> int:
    import numpy as np

    from wheelhop.analysis.studies.frequency import bode_study, format_peaks
    from wheelhop.model.errors import ParameterError

    config = config_from(args)
    if not 0 < args.fmin < args.fmax:
        raise ParameterError("--fmin/--fmax", (args.fmin, args.fmax), "must satisfy 0 < fmin < fmax [Hz]")
    if not 2 <= args.points <= 100_000:
        raise ParameterError("--points", args.points, "must be from 2 to 100000")
    check_plot(args)
    f = np.geomspace(args.fmin, args.fmax, args.points)
    study = bode_study(config.params, config.structure, f, config.scenario.V, args.load_width)
    if args.plot:
        from wheelhop.analysis.studies.plots import bode_figure, save_figure

        save_figure(bode_figure(f, study["responses"], config.scenario.V), args.plot)
    out.emit(args.json, lambda: {k: v for k, v in study.items() if k != "responses"}, lambda: format_peaks(study))
    return 0


# -- random-road -------------------------------------------------------------------------------


def setup_random_road(p: argparse.ArgumentParser) -> None:
    from wheelhop.analysis.cli.options import ROAD_CLASSES

    p.add_argument("--class", dest="road_class", choices=ROAD_CLASSES, default="C", help="ISO 8608 class (default C)")
    p.add_argument("--speed", type=float, metavar="KMH", help="speed [km/h] (default 15)")
    p.add_argument("--modes", type=int, metavar="N", help="number of beam modes")
    p.add_argument("--runs", type=int, default=4, help="Monte Carlo runs (default 4)")
    p.add_argument("--duration", type=float, default=30.0, help="analysed seconds per run (default 30)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first profile (default 0)")


def run_random_road(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.random_road import RoadSpectrum, format_study, random_road_study
    from wheelhop.model.errors import ParameterError

    config = config_from(args)
    if args.runs < 1:
        raise ParameterError("--runs", args.runs, "must be >= 1")
    check_size(args, "--runs", args.runs)
    if not (math.isfinite(args.duration) and args.duration > 0):
        raise ParameterError("--duration", args.duration, "must be > 0 s")
    check_size(args, "output points", round(args.duration / config.scenario.dt), "--duration / dt")
    if args.seed < 0:
        raise ParameterError("--seed", args.seed, "must be an integer >= 0")
    check_plot(args)
    road = RoadSpectrum(args.road_class, config.scenario.V, config.iso8608)
    study = random_road_study(config.params, road, config.structure, args.runs, args.duration, args.seed, dt=config.scenario.dt)
    if args.plot:
        from wheelhop.analysis.studies.plots import random_road_figure, save_figure

        save_figure(random_road_figure(config.params, config.structure, road, study), args.plot)
    out.emit(args.json, lambda: study, lambda: format_study(study))
    return 0


# -- iri ---------------------------------------------------------------------------------------


def setup_iri(p: argparse.ArgumentParser) -> None:
    p.add_argument("profile", metavar="PROFILE.csv", help="measured profile, columns distance_m,height_m")
    p.add_argument("--segment", type=float, metavar="M", help="also report the IRI of segments this long [m]")


def run_iri(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.iri import format_result, iri_of_file

    config = config_from(args)
    _only_the_golden_car(args)
    check_plot(args)
    result = iri_of_file(args.profile, segment=args.segment, car=config.golden_car)
    if args.plot:
        from wheelhop.analysis.studies.plots import iri_figure, save_figure

        save_figure(iri_figure(result), args.plot)
    out.emit(args.json, lambda: result.as_dict(), lambda: format_result(result))
    return 0


def _only_the_golden_car(args: argparse.Namespace) -> None:
    """The IRI is defined by its golden car alone: a ``--set`` of another field is refused, and a
    ``--params`` file's other sections are said to be ignored."""
    import dataclasses
    import tomllib
    import warnings

    from wheelhop.analysis.studies.iri import GoldenCar
    from wheelhop.model.errors import ParameterError, WheelhopWarning

    own = {f.name for f in dataclasses.fields(GoldenCar)}
    for item in args.assignments:
        name = item.partition("=")[0].strip()
        if name not in own:
            raise ParameterError(f"--set {name}", None, f"does not apply to the IRI, whose car is the golden car ({', '.join(sorted(own))})")
    if args.params:
        with open(args.params, "rb") as fh:
            others = sorted(k for k in tomllib.load(fh) if k != "golden_car")
        if others:
            warnings.warn(f"{args.params}: the IRI uses only the [golden_car] section; {', '.join(others)} ignored", WheelhopWarning, stacklevel=2)


# -- preview -----------------------------------------------------------------------------------


def setup_preview(p: argparse.ArgumentParser) -> None:
    from wheelhop.analysis.studies.preview import CONTROLLERS

    p.add_argument("--speed", type=float, metavar="KMH", help="vehicle speed [km/h] (default 15)")
    p.add_argument("--modes", type=int, metavar="N", help="number of beam modes")
    p.add_argument("--controller", action="append", choices=CONTROLLERS, help="a controller (repeatable; default all)")
    p.add_argument("--u-max", type=float, metavar="N", help="actuator force limit [N] (the u_max field)")
    p.add_argument("--travel-max", type=float, metavar="M", help="suspension travel limit [m] (the travel_max field)")
    p.add_argument("--q-min", type=float, metavar="N", help="tyre force that keeps the wheel on the road [N] (the Q_min field)")
    p.add_argument("--compiled", action="store_true", help="compile the OCP's and the NMPC's interval Functions (cached on disk)")


def run_preview(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.preview import DEFAULT_CONTROLLERS, format_table, preview_study

    config = config_from(args)
    changes = {k: v for k, v in (("u_max", args.u_max), ("travel_max", args.travel_max), ("Q_min", args.q_min)) if v is not None}
    config = config.with_values(**changes) if changes else config
    check_plot(args)
    rows, runs = preview_study(
        config.params, args.controller or DEFAULT_CONTROLLERS, config.scenario, config.structure, config.limits, config.weights,
        config.controller, compiled=args.compiled,
    )  # fmt: skip
    if args.plot:
        from wheelhop.analysis.studies.plots import preview_figure, save_figure

        save_figure(preview_figure(runs), args.plot)
    if args.json:
        from wheelhop.model.physics.parameters import to_kmh

        out.json({"controllers": rows, "speed_kmh": to_kmh(config.scenario.V), "limits": config.limits.describe(config.params, config.scenario)})
    else:
        out.print(format_table(rows, config.scenario.V, config.limits.resolved(config.params, config.scenario)))
    return 0


# -- sweep -------------------------------------------------------------------------------------


def setup_sweep(p: argparse.ArgumentParser) -> None:
    add_run(p)
    add_contact(p)
    p.add_argument("--vary", action="append", required=True, metavar="NAME=START:STOP:STEP",
                   help="a field (or speed, km/h) to vary: START:STOP:STEP, a,b,c, or LOW:HIGH with --samples")  # fmt: skip
    p.add_argument("--samples", type=int, help="a seeded random design of this many runs over the --vary ranges")
    p.add_argument("--design-seed", type=int, default=0, help="seed of the random design (default 0)")
    p.add_argument("--out", required=True, metavar="FILE.csv", help="results, one row per run (resumable)")
    p.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster (needs wheelhop[dask])")
    p.add_argument("--retry-failed", action="store_true", help="run the failed runs of the file again")
    add_road(p)


def run_sweep(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.parallel import RunSetup
    from wheelhop.analysis.studies.sweep import format_summary, parse_axis, plan_sweep, sweep

    config = config_from(args)
    axes = [parse_axis(text, random=args.samples is not None) for text in args.vary]
    for axis in axes:
        if axis.name == "speed":
            check_size(args, "speed", max(axis.values), "--vary speed")
    check_not_set(args, [a.name for a in axes], "--vary")
    setup = RunSetup(config, road_from(args), args.contact, solver_from(args))
    check_plot(args)
    plan = plan_sweep(setup, axes, args.out, args.samples, args.design_seed, args.workers, args.scheduler)
    rows = list(sweep(plan, retry_failed=args.retry_failed))
    failed = [r for r in rows if r["status"] != "ok"]
    held = plan.file.rows()
    failed_in_file = sum(1 for r in held if r.get("status") != "ok")
    if args.plot:
        from wheelhop.analysis.studies.plots import save_figure, sweep_figure

        save_figure(sweep_figure(held, [a.name for a in axes]), args.plot)
    out.emit(
        args.json,
        lambda: {"out": args.out, "new_runs": len(rows), "failed": len(failed), "failed_in_file": failed_in_file, "runs_in_file": len(held),
                 "rows": rows},
        lambda: format_summary(rows, args.out, failed_in_file, len(held)),
    )  # fmt: skip
    # A file that still holds failed runs is not a complete sweep, whichever invocation ran them.
    return EXIT_FAILED if failed or failed_in_file else 0


# -- liftoff-map -------------------------------------------------------------------------------


def setup_liftoff_map(p: argparse.ArgumentParser) -> None:
    p.add_argument("--speeds", default="5:30:5", metavar="START:STOP:STEP", help="speeds [km/h] (default 5:30:5)")
    p.add_argument("--param", default="hE", help="second axis: hE (default) or any field, e.g. c2")
    p.add_argument("--range", dest="values", metavar="START:STOP:STEP", help="values of --param (default 0.01:0.20:0.01 for hE)")
    p.add_argument("--tol", type=float, default=1e-3, help="bisection tolerance of the onset (default 0.001, i.e. 1 mm for hE)")
    p.add_argument("--modes", type=int, metavar="N", help="number of beam modes")
    add_contact(p, ("unilateral", "paper"))
    p.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster")
    p.add_argument("--compiled", action="store_true", help="use the compiled fast path")


def run_liftoff_map(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.liftoff_map import format_map, liftoff_map
    from wheelhop.analysis.studies.parallel import RunSetup, check_workers, connect
    from wheelhop.analysis.studies.roads import RoadSpec
    from wheelhop.analysis.studies.sweep import parse_axis
    from wheelhop.model.errors import ParameterError

    config = config_from(args)
    speeds = parse_axis(f"speed={args.speeds}", random=False, option="--speeds").values
    check_size(args, "speed", max(speeds), "--speeds")
    default = "0.01:0.20:0.01" if args.param == "hE" else None
    if args.values is None and default is None:
        raise ParameterError("--range", None, f"is required with --param {args.param}")
    values = parse_axis(f"{args.param}={args.values or default}", random=False, option="--range").values
    check_not_set(args, ["speed", args.param], "the map's axis")
    args.method, args.events = "auto", None
    setup = RunSetup(config, RoadSpec(), args.contact, solver_from(args))
    check_plot(args)
    client = connect(args.scheduler) if args.scheduler else None
    if client is None:
        check_workers(args.workers)
    try:
        found = liftoff_map(setup, speeds, args.param, values, args.tol, args.workers, client)
    finally:
        if client is not None:
            client.close()
    if args.plot:
        from wheelhop.analysis.studies.plots import liftoff_map_figure, save_figure

        save_figure(liftoff_map_figure(found), args.plot)
    out.emit(args.json, lambda: found, lambda: format_map(found, args.contact))
    return EXIT_FAILED if found["failures"] else 0


# -- statics -----------------------------------------------------------------------------------


def run_statics(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.reports import format_statics
    from wheelhop.model.physics.statics import static_state

    config = config_from(args)
    check_plot(args)
    state = static_state(config.params, config.structure)
    if args.plot:
        from wheelhop.analysis.studies.plots import save_figure, statics_figure

        save_figure(statics_figure(config.params, config.structure, state), args.plot)
    out.emit(args.json, lambda: state.as_dict(), lambda: format_statics(state, config.structure))
    return 0


# -- export ------------------------------------------------------------------------------------


def setup_export(p: argparse.ArgumentParser) -> None:
    p.add_argument("--format", required=True, choices=("casadi", "c", "npz", "mat", "json", "txt"))
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")


def run_export(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.model.export import export_model

    from wheelhop.model.files import check_folder

    config = config_from(args)
    check_folder(args.out)
    check_plot(args)
    paths = export_model(config.params, args.format, args.out, config.structure)
    if args.plot:
        from wheelhop.analysis.studies.plots import matrices_figure, save_figure

        save_figure(matrices_figure(config.params, config.structure), args.plot)
    if args.json:
        out.json({"format": args.format, "files": [str(p) for p in paths]})
    else:
        for path in paths:
            out.print(str(path))
    return 0


# -- bridge, drive-by ---------------------------------------------------------------------------


def _add_bridge_case(p: argparse.ArgumentParser) -> None:
    from wheelhop.model.physics.vehicles import VEHICLES

    p.add_argument("--speed", type=float, metavar="KMH", help="every vehicle's speed [km/h] (default: the file's, or 100)")
    p.add_argument("--vehicle", choices=VEHICLES.names(), help="one vehicle of this kind, with its default values (see --set)")
    p.add_argument("--vehicles", metavar="FILE", help="the vehicles from a TOML file of [[vehicles]] tables (a convoy, opposing traffic)")
    p.add_argument("--modes", type=int, metavar="N", help="number of span modes, all of them (default 20)")
    p.add_argument("--law", choices=("uniform", "parabola", "cosine", "cosine2"), help="the quarter car's pressure law (default uniform)")
    add_contact(p)


def bridge_case_from(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    """The bridge case of the options: --params (a bridge file), --vehicles, --vehicle, --set,
    --speed, --modes, --law, --contact and the road."""
    import dataclasses

    from wheelhop.analysis.studies.bridge_case import BridgeCase, passage_from
    from wheelhop.model.physics.vehicles import VEHICLES
    from wheelhop.model.errors import ParameterError
    from wheelhop.model.fields import parse_toml
    from wheelhop.model.physics.parameters import from_kmh, read_text

    case = BridgeCase.load(args.params) if args.params else BridgeCase()
    if args.vehicles:
        data = parse_toml(read_text(args.vehicles), args.vehicles)
        if set(data) != {"vehicles"} or not data["vehicles"]:
            raise ParameterError("--vehicles", args.vehicles, "must hold [[vehicles]] tables and nothing else")
        case = dataclasses.replace(case, passages=tuple(passage_from(v, f"{args.vehicles}: vehicles[{i}]") for i, v in enumerate(data["vehicles"])))
    if args.vehicle:
        if args.vehicles:
            raise ParameterError("--vehicle", args.vehicle, "and --vehicles both name the vehicles: give one")
        case = dataclasses.replace(case, passages=(dataclasses.replace(case.passages[0], vehicle=VEHICLES[args.vehicle]()),))
    try:
        case = case.with_assignments(args.assignments)
    except ParameterError as exc:
        raise ParameterError(f"--set {exc.field}" if not exc.field.startswith("--set") else exc.field, exc.value, exc.rule) from None
    if args.speed is not None:
        if not (math.isfinite(args.speed) and args.speed > 0):
            raise ParameterError("--speed", args.speed, "must be > 0 km/h")
        check_size(args, "speed", args.speed, "--speed")
        case = case.with_speed(from_kmh(args.speed))
    changes = {k: v for k, v in (("N", args.modes), ("pressure_law", args.law), ("contact", args.contact)) if v is not None}
    if args.modes is not None and args.modes < 1:
        raise ParameterError("--modes", args.modes, "must be an integer >= 1 (the span's modes)")
    if changes:
        case = dataclasses.replace(case, structure=dataclasses.replace(case.structure, **changes))
    check_size(args, "N", case.structure.N, "--modes")
    for p in case.passages:
        check_size(args, "speed", p.V * 3.6, "speed")
    return case


def setup_bridge(p: argparse.ArgumentParser) -> None:
    _add_bridge_case(p)
    p.add_argument("--speeds", metavar="START:STOP:STEP", help="the amplification factor over these speeds [km/h] (in parallel, resumable with --out)")
    p.add_argument("--workers", type=int, default=2, help="worker processes of --speeds (default 2)")
    p.add_argument("--out", metavar="FILE.csv", help="with --speeds: write each speed's row as it finishes; run again to resume")
    p.add_argument("--retry-failed", action="store_true", help="with --out: run the file's failed speeds again")
    add_road(p, default=None)


def run_bridge(args: argparse.Namespace, out: Output) -> int:
    import dataclasses

    from wheelhop.analysis.cli.options import ROAD_OPTIONS
    from wheelhop.model.errors import ParameterError

    case = bridge_case_from(args)
    if args.road is not None or any(getattr(args, k, None) is not None for k in ROAD_OPTIONS):
        args.road = args.road or case.road.name  # shape options alone change the case's own road
        case = dataclasses.replace(case, road=road_from(args))
    if args.speeds is None and (args.out is not None):
        raise ParameterError("--out", args.out, "applies to --speeds only")
    if args.retry_failed and args.out is None:
        raise ParameterError("--retry-failed", True, "applies to --speeds with --out only")
    check_plot(args)
    if args.speeds is not None:
        from wheelhop.analysis.studies.bridge import format_speeds, speed_sweep
        from wheelhop.analysis.studies.parallel import check_workers
        from wheelhop.analysis.studies.sweep import parse_axis

        speeds = parse_axis(f"speed={args.speeds}", random=False, option="--speeds").values
        check_size(args, "speed", max(speeds), "--speeds")
        check_workers(args.workers)
        if args.out:
            from wheelhop.model.files import check_writable

            check_writable(args.out)
        rows = speed_sweep(case, speeds, args.workers, args.out, retry_failed=args.retry_failed)
        if args.plot:
            from wheelhop.analysis.studies.bridge_plots import speeds_figure
            from wheelhop.analysis.studies.plots import save_figure

            save_figure(speeds_figure(rows, case.span), args.plot)
        out.emit(args.json, lambda: {"rows": rows, "case": case.describe()}, lambda: format_speeds(rows))
        return EXIT_FAILED if any(r["status"] != "ok" for r in rows) else 0
    from wheelhop.analysis.studies.bridge import format_crossing
    from wheelhop.analysis.studies.progress import time_progress

    traffic = case.traffic()
    with time_progress(traffic.tmax(case.span.L), "bridge") as progress:
        result = case.run(progress=progress)
    if args.plot:
        from wheelhop.analysis.studies.bridge_plots import crossing_figure
        from wheelhop.analysis.studies.plots import save_figure

        save_figure(crossing_figure(result), args.plot)
    out.emit(args.json, lambda: {**result.summary(), "case": case.describe()}, lambda: format_crossing(result))
    return 0


def setup_drive_by(p: argparse.ArgumentParser) -> None:
    from wheelhop.analysis.cli.options import ROAD_CLASSES

    _add_bridge_case(p)
    p.add_argument("--class", dest="road_class", choices=ROAD_CLASSES, default="A", help="ISO 8608 class of the rough road (default A)")
    p.add_argument("--seed", type=int, default=0, help="seed of the rough road (default 0)")
    p.add_argument("--truck", type=float, default=300e3, metavar="N", help="the force crossing while the vehicle is parked [N] (default 300 kN)")


def run_drive_by(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.bridge import drive_by, drive_by_json, format_drive_by
    from wheelhop.model.errors import ParameterError

    case = bridge_case_from(args)
    if args.seed < 0:
        raise ParameterError("--seed", args.seed, "must be an integer >= 0")
    if not (math.isfinite(args.truck) and args.truck > 0):
        raise ParameterError("--truck", args.truck, "must be > 0 N")
    check_plot(args)
    found = drive_by(case, args.road_class, args.seed, args.truck)
    if args.plot:
        from wheelhop.analysis.studies.bridge_plots import drive_by_figure
        from wheelhop.analysis.studies.plots import save_figure

        save_figure(drive_by_figure(found), args.plot)
    out.emit(args.json, lambda: drive_by_json(found), lambda: format_drive_by(found))
    return 0


Handler = Callable[[argparse.Namespace, Output], int]
Setup = Callable[[argparse.ArgumentParser], None]

#: The commands: name, one line of help, handler, setup of its own options.
COMMANDS: list[tuple[str, str, Handler, Setup | None]] = [
    ("table1", "the paper's Table 1 and Figs. 7-8, beside the printed values", run_table1, setup_table1),
    ("simulate", "simulate one run with loss of contact", run_simulate, setup_simulate),
    ("convergence", "T_LC and RMS values for N = 1..20 beam modes", run_convergence, setup_convergence),
    ("modes", "natural frequencies, damping and mode shapes of the linear model", run_modes, setup_modes),
    ("bode", "frequency responses from road height, rigid and deformable road", run_bode, setup_bode),
    ("random-road", "ISO 8608 random road: Lyapunov RMS, loss of contact, Monte Carlo", run_random_road, setup_random_road),
    ("preview", "active suspension across the bump: passive, skyhook, LQR, preview LQR, MPC, OCP", run_preview, setup_preview),
    ("iri", "International Roughness Index (ASTM E1926) of a measured profile", run_iri, setup_iri),
    ("sweep", "many runs over a grid or a random design, in parallel, resumable", run_sweep, setup_sweep),
    ("liftoff-map", "where the wheel leaves the road over speed and bump height (or another field)", run_liftoff_map, setup_liftoff_map),
    ("statics", "static equilibrium, Eqs. (35)-(37)", run_statics, None),
    ("export", "export the symbolic model (casadi, c, npz, mat, json, txt)", run_export, setup_export),
    ("bridge", "vehicles crossing a bridge: deflection, amplification factor (over speeds), accelerations, lift-off", run_bridge, setup_bridge),
    ("drive-by", "drive-by bridge frequencies: spectra of the crossing vehicle's accelerations", run_drive_by, setup_drive_by),
]


def command_table() -> dict[str, tuple[str, Handler, Setup | None]]:
    return {name: (help_text, handler, setup) for name, help_text, handler, setup in COMMANDS}


__all__ = ["COMMANDS", "EXIT_FAILED", "command_table"]
