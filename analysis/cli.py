"""The ``wheelhop`` command line.

Every command accepts ``--set NAME=VALUE`` (repeatable) and ``--params FILE``; most accept
``--json`` and ``--plot FILE``. Bad input ends the program with one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

import numpy as np

from wheelhop.model.errors import WheelhopError
from wheelhop.model.parameters import Parameters, from_kmh, to_kmh

EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are a single line, like the rest of the CLI's."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _add_common(parser: argparse.ArgumentParser, json_out: bool = True, plot: bool = True) -> None:
    parser.add_argument(
        "--set", dest="assignments", action="append", default=[], metavar="NAME=VALUE",
        help="override a parameter by name, e.g. --set m1=1200 (repeatable)",
    )  # fmt: skip
    parser.add_argument("--params", metavar="FILE", help="read parameters from a TOML file first")
    if json_out:
        parser.add_argument("--json", action="store_true", help="print machine-readable JSON")
    if plot:
        parser.add_argument("--plot", metavar="FILE", help="save a figure (png, pdf, svg, ...)")


def load_parameters(args: argparse.Namespace) -> Parameters:
    """Parameters from ``--params`` and ``--set``."""
    params = Parameters.load(args.params) if args.params else Parameters()
    return params.with_assignments(args.assignments)


def print_json(payload: Any) -> None:
    """Print ``payload`` as JSON; NaN and infinities are refused rather than printed."""
    print(json.dumps(payload, indent=2, allow_nan=False))


# -- commands ---------------------------------------------------------------------------------------


def _cmd_statics(args: argparse.Namespace) -> int:
    from wheelhop.model.statics import static_state

    params = load_parameters(args)
    state = static_state(params)
    summary = state.as_dict()
    if args.json:
        print_json(summary)
    else:
        print(f"static state, N = {params.run.N}, law '{params.run.law}' (lengths in m, forces in N)")
        for key, value in summary.items():
            text = ", ".join(f"{v:.6e}" for v in value) if isinstance(value, list) else f"{value:.6e}"
            print(f"  {key:>4} = {text}")
    if args.plot:
        from wheelhop.analysis.plots import save_figure, statics_figure

        save_figure(statics_figure(params, state), args.plot)
    return 0


def _setup_export(p: argparse.ArgumentParser) -> None:
    from wheelhop.model.export import EXPORT_FORMATS

    p.add_argument("--format", required=True, choices=EXPORT_FORMATS)
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")


def _cmd_export(args: argparse.Namespace) -> int:
    from wheelhop.model.export import export_model

    params = load_parameters(args)
    for path in export_model(params, args.format, args.out):
        print(path)
    return 0


def _add_run_arguments(p: argparse.ArgumentParser) -> None:
    """Options shared by the commands that simulate."""
    p.add_argument("--speed", type=float, metavar="KMH", help="vehicle speed [km/h] (default 15)")
    p.add_argument("--modes", type=int, metavar="N", help="number of beam modes (0: rigid road)")
    p.add_argument("--law", help="pressure law: uniform, parabola, cosine or cosine2")
    p.add_argument("--tmax", type=float, metavar="S", help="end of the window [s]")
    p.add_argument("--dt", type=float, metavar="S", help="output step [s]; the step of --method paper-rk4")
    p.add_argument("--method", default="idas", help="idas (default) or paper-rk4")
    p.add_argument("--events", default="auto", help="switch detection: auto (default), casadi or chunked")
    p.add_argument("--compiled", action="store_true", help="the compiled fast path (fixed-step RK4 in C, cached)")


def run_parameters(args: argparse.Namespace) -> Parameters:
    """Parameters from ``--params``/``--set`` and the run options (--speed, --modes, ...)."""
    params = load_parameters(args)
    values: dict[str, Any] = {}
    if getattr(args, "speed", None) is not None:
        if not args.speed > 0:
            from wheelhop.model.errors import ParameterError

            raise ParameterError("--speed", args.speed, "must be > 0 km/h")
        values["V"] = from_kmh(args.speed)
    for option, name in (("modes", "N"), ("law", "law"), ("tmax", "tmax"), ("dt", "dt")):
        if getattr(args, option, None) is not None:
            values[name] = getattr(args, option)
    return params.with_values(**values) if values else params


def _setup_simulate(p: argparse.ArgumentParser) -> None:
    from wheelhop.analysis.road_options import add_road_arguments

    _add_run_arguments(p)
    p.add_argument("--contact", default="unilateral", help="unilateral (default), paper or bonded")
    p.add_argument("--save", metavar="FILE", help="write the result to .npz or .csv")
    add_road_arguments(p)


def _cmd_simulate(args: argparse.Namespace) -> int:
    from wheelhop.analysis.road_options import road_from_args
    from wheelhop.model.hybrid import SolverOptions
    from wheelhop.model.simulate import simulate

    params = run_parameters(args)
    road = road_from_args(args, params)
    options = SolverOptions(events=args.events, compiled=args.compiled)
    result = simulate(params, road, contact=args.contact, method=args.method, options=options)
    if args.save:
        result.save(args.save)
    summary = result.summary()
    if args.json:
        print_json(summary)
    else:
        print(f"{road.name} at {to_kmh(params.run.V):.1f} km/h, N = {params.run.N}, {args.contact} contact, {args.method}")
        for key in ("acc_rms", "Q_rms", "t_lc", "acc_peak", "Q_peak", "Q_min", "travel_max", "lift_offs"):
            print(f"  {key:>10} = {summary[key]:.6g}")
        for e in summary["events"]:
            print(f"  {e['kind']:>10} at t = {e['t']:.6f} s")
    if args.plot:
        from wheelhop.analysis.plots import save_figure, simulation_figure

        bonded = result if args.contact == "bonded" else simulate(params, road, contact="bonded", method=args.method, options=options)
        save_figure(simulation_figure(result, bonded), args.plot)
    return 0


def _setup_table1(p: argparse.ArgumentParser) -> None:
    p.add_argument("--method", default="idas", help="idas (default) or paper-rk4")


def _cmd_table1(args: argparse.Namespace) -> int:
    from wheelhop.analysis.table1 import WHY_YES_DIFFERS, format_table, table1

    params = load_parameters(args)
    rows = table1(params, method=args.method)
    if args.json:
        print_json({"rows": [r.as_dict() for r in rows], "note": WHY_YES_DIFFERS})
    else:
        print(format_table(rows))
    if args.plot:
        from wheelhop.analysis.plots import save_figure, table1_figure

        save_figure(table1_figure(rows), args.plot)
    return 0


def _setup_convergence(p: argparse.ArgumentParser) -> None:
    p.add_argument("--max-modes", type=int, default=20, metavar="N", help="largest N (default 20)")
    p.add_argument("--speed", type=float, metavar="KMH", help="vehicle speed [km/h] (default 15)")
    p.add_argument("--contact", default="unilateral", help="unilateral (default) or paper")


def _cmd_convergence(args: argparse.Namespace) -> int:
    from wheelhop.analysis.convergence import convergence

    params = run_parameters(args)
    if args.max_modes < 1:
        from wheelhop.model.errors import ParameterError

        raise ParameterError("--max-modes", args.max_modes, "must be >= 1")
    paper_N = Parameters().run.N
    rows = convergence(params, range(1, args.max_modes + 1), contact=args.contact)
    if args.json:
        print_json({"rows": rows, "reference_N": args.max_modes, "paper_N": paper_N})
    else:
        print(f"convergence in N at {to_kmh(params.run.V):.1f} km/h ({args.contact}); change against N = {args.max_modes}")
        print(f"{'N':>3} {'T_LC s':>9} {'acc RMS':>9} {'Q RMS N':>9} {'acc NO':>9} {'Q NO':>9}   change: T_LC, acc, Q")
        for r in rows:
            c = r["change_vs_reference"]
            mark = "  <- paper" if r["N"] == paper_N else ""
            print(
                f"{r['N']:3d} {r['t_lc']:9.5f} {r['acc_rms']:9.5f} {r['Q_rms']:9.1f} {r['acc_rms_no']:9.5f} {r['Q_rms_no']:9.1f}"
                f"   {c['t_lc']:+.2e} {c['acc_rms']:+.2e} {c['Q_rms']:+.2e}{mark}"
            )
    if args.plot:
        from wheelhop.analysis.plots import convergence_figure, save_figure

        save_figure(convergence_figure(rows, args.max_modes, paper_N), args.plot)
    return 0


def _setup_modes(p: argparse.ArgumentParser) -> None:
    p.add_argument("--modes", type=int, metavar="N", help="number of beam modes (0: rigid road)")
    p.add_argument("--flight", action="store_true", help="linearise the flight mode (s = 0) instead of contact")


def _cmd_modes(args: argparse.Namespace) -> int:
    from wheelhop.analysis.modes import modes
    from wheelhop.model.linearise import linearise

    params = run_parameters(args)
    found = modes(linearise(params, contact=not args.flight), params)
    if args.json:
        print_json({"modes": [m.as_dict() for m in found], "contact": not args.flight, "N": params.run.N})
        return 0
    print(f"modes of the linear model about the static state ({'flight' if args.flight else 'contact'}), N = {params.run.N}")
    print(f"{'label':<17} {'f_n Hz':>9} {'zeta':>8} {'tau s':>9} {'beam share':>10}")
    for m in found:
        f = f"{m.f_hz:9.3f}" if m.f_hz is not None else f"{'real':>9}"
        tau = f"{m.time_constant_s:9.5f}" if m.time_constant_s is not None else f"{'':>9}"
        zeta = f"{m.zeta:8.4f}" if m.zeta is not None else f"{'-':>8}"
        print(f"{m.label:<17} {f} {zeta} {tau} {m.beam_share:10.3f}")
    return 0


def _setup_bode(p: argparse.ArgumentParser) -> None:
    p.add_argument("--speed", type=float, metavar="KMH", help="speed for the wavelength axis [km/h] (default 15)")
    p.add_argument("--modes", type=int, metavar="N", help="number of beam modes of the deformable road")
    p.add_argument("--fmin", type=float, default=0.1, help="lowest frequency [Hz] (default 0.1)")
    p.add_argument("--fmax", type=float, default=100.0, help="highest frequency [Hz] (default 100)")
    p.add_argument("--points", type=int, default=1000, help="number of frequencies (default 1000)")
    p.add_argument("--load-width", action="store_true", help="also show the consistent load width against the paper's")


def _cmd_bode(args: argparse.Namespace) -> int:
    from wheelhop.analysis.frequency import frequency_response, magnitude_phase
    from wheelhop.model.errors import ParameterError
    from wheelhop.model.linearise import linearise

    params = run_parameters(args)
    if not 0 < args.fmin < args.fmax:
        raise ParameterError("--fmin/--fmax", (args.fmin, args.fmax), "must satisfy 0 < fmin < fmax [Hz]")
    if args.points < 2:
        raise ParameterError("--points", args.points, "must be >= 2")
    f = np.geomspace(args.fmin, args.fmax, args.points)
    variants = {f"deformable road, N = {params.run.N}": params, "rigid road": params.with_values(N=0)}
    if args.load_width:
        other = "consistent" if params.run.load_width == "paper" else "paper"
        variants[f"deformable road, {other} load width"] = params.with_values(load_width=other)
    outputs = ("body_acc", "Q_dyn", "travel", "tyre_deflection")
    responses = {name: frequency_response(linearise(p), f, outputs) for name, p in variants.items()}
    if args.json:
        payload = {
            "f_hz": f.tolist(),
            "speed_kmh": to_kmh(params.run.V),
            "wavelength_m": (params.run.V / f).tolist(),
            "input": "road height z_r [m], positive up",
            "units": {"body_acc": "(m/s^2)/m", "Q_dyn": "N/m", "travel": "m/m", "tyre_deflection": "m/m"},
            "systems": {
                name: {out: dict(zip(("magnitude", "phase_deg"), (v.tolist() for v in magnitude_phase(H)))) for out, H in resp.items()}
                for name, resp in responses.items()
            },
        }
        print_json(payload)
    else:
        print(f"frequency responses from road height, {args.fmin:g}-{args.fmax:g} Hz ({args.points} points)")
        for name, resp in responses.items():
            peaks = ", ".join(f"{out} peak {np.abs(H).max():.4g} at {f[np.argmax(np.abs(H))]:.3g} Hz" for out, H in resp.items())
            print(f"  {name}: {peaks}")
    if args.plot:
        from wheelhop.analysis.plots import bode_figure, save_figure

        save_figure(bode_figure(f, responses, params.run.V), args.plot)
    return 0


def _setup_random_road(p: argparse.ArgumentParser) -> None:
    p.add_argument("--class", dest="road_class", default="C", help="ISO 8608 class A-H (default C)")
    p.add_argument("--speed", type=float, metavar="KMH", help="speed [km/h] (default 15)")
    p.add_argument("--modes", type=int, metavar="N", help="number of beam modes")
    p.add_argument("--runs", type=int, default=4, help="Monte Carlo runs (default 4)")
    p.add_argument("--duration", type=float, default=30.0, help="analysed seconds per run (default 30)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first profile")


def _cmd_random_road(args: argparse.Namespace) -> int:
    from wheelhop.analysis.random_road import random_road_study
    from wheelhop.model.errors import ParameterError
    from wheelhop.model.parameters import ISO8608

    params = run_parameters(args)
    ISO8608().gd_n0(args.road_class)
    if args.runs < 1:
        raise ParameterError("--runs", args.runs, "must be >= 1")
    if not args.duration > 0:
        raise ParameterError("--duration", args.duration, "must be > 0 s")
    study = random_road_study(params, args.road_class, args.runs, args.duration, args.seed)
    if args.json:
        print_json(study)
    else:
        mc = study["monte_carlo"]
        print(f"ISO 8608 class {study['class']} at {study['speed_kmh']:.1f} km/h, band {study['band_hz'][0]:.3f}-{study['band_hz'][1]:.2f} Hz")
        print(f"{'output':<16} {'Lyapunov':>11} {'band integral':>14} {'Monte Carlo (bonded)':>26}")
        pm = lambda v: "" if v is None else f" +- {v:.2g}"  # noqa: E731
        for key in ("body_acc", "Q_dyn"):
            print(f"{key:<16} {study['rms_lyapunov'][key]:11.5g} {study['rms_band_integral'][key]:14.5g} "
                  f"{mc['rms_bonded'][key]:14.5g}{pm(mc['rms_bonded_sem'][key])}")  # fmt: skip
        for key in ("travel", "tyre_deflection", "wC"):
            print(f"{key:<16} {study['rms_lyapunov'][key]:11.5g} {study['rms_band_integral'][key]:14.5g}")
        print(f"fraction of time in flight: Gaussian estimate P(Q < 0) = {study['p_loss_of_contact']:.4f}, "
              f"simulated (unilateral, {mc['runs']} x {mc['duration_s']:g} s) = {mc['flight_fraction']:.4f}{pm(mc['flight_fraction_sem'])}")  # fmt: skip
    if args.plot:
        from wheelhop.analysis.plots import random_road_figure, save_figure

        save_figure(random_road_figure(params, study), args.plot)
    return 0


def _setup_iri(p: argparse.ArgumentParser) -> None:
    p.add_argument("profile", metavar="PROFILE.csv", help="measured profile, columns distance_m,height_m")
    p.add_argument("--segment", type=float, metavar="M", help="also report the IRI of segments this long [m]")


def _cmd_iri(args: argparse.Namespace) -> int:
    from wheelhop.analysis.iri import iri
    from wheelhop.model.roads import read_profile_csv

    result = iri(*read_profile_csv(args.profile), segment=args.segment)
    if args.json:
        print_json(result.as_dict())
    else:
        print(f"IRI = {result.iri:.4f} m/km over {result.length:.2f} m")
        for s in result.segments:
            print(f"  {s['start_m']:10.2f} - {s['end_m']:10.2f} m: {s['iri']:.4f} m/km")
    return 0


def _setup_preview(p: argparse.ArgumentParser) -> None:
    from wheelhop.ocp.controllers import CONTROLLERS

    p.add_argument("--speed", type=float, metavar="KMH", help="vehicle speed [km/h] (default 15)")
    p.add_argument("--modes", type=int, metavar="N", help="number of beam modes")
    p.add_argument("--controller", action="append", metavar="NAME", help=f"one of {', '.join(CONTROLLERS)} (repeatable; default all)")
    p.add_argument("--u-max", type=float, metavar="N", help="actuator force limit [N] (default 5000)")
    p.add_argument("--travel-max", type=float, metavar="M", help="suspension travel limit [m] (default 0.10)")
    p.add_argument("--q-min", type=float, metavar="N", help="tyre force that keeps the wheel on the road [N] (default 500)")


def _cmd_preview(args: argparse.Namespace) -> int:
    import dataclasses

    from wheelhop.analysis.preview import preview_study
    from wheelhop.model.parameters import ControlLimits
    from wheelhop.ocp.controllers import CONTROLLERS

    params = run_parameters(args)
    changes = {k: v for k, v in (("u_max", args.u_max), ("travel_max", args.travel_max), ("Q_min", args.q_min)) if v is not None}
    limits = dataclasses.replace(ControlLimits(), **changes)
    rows, runs = preview_study(params, args.controller or CONTROLLERS, limits=limits)
    if args.json:
        print_json({"controllers": rows, "speed_kmh": to_kmh(params.run.V), "limits": dataclasses.asdict(limits)})
    else:
        print(f"preview control over the bump at {to_kmh(params.run.V):.1f} km/h; |u| <= {limits.u_max:g} N, "
              f"|travel| <= {limits.travel_max:g} m, Q >= {limits.Q_min:g} N")  # fmt: skip
        print(f"{'controller':<12} {'acc RMS':>8} {'acc peak':>9} {'Q min N':>9} {'T_LC s':>8} {'travel m':>9} {'|u| max N':>10} {'energy J':>9}")
        for r in rows:
            if r.get("status") == "infeasible":
                print(f"{r['controller']:<12} infeasible: {r['reason']}")
                continue
            print(f"{r['controller']:<12} {r['acc_rms']:8.3f} {r['acc_peak']:9.2f} {r['Q_min']:9.0f} {r['t_lc']:8.4f} "
                  f"{r['travel_max']:9.4f} {r['u_max']:10.0f} {r['energy']:9.1f}")  # fmt: skip
            if "replay_check" in r:
                c = r["replay_check"]
                kind = "hybrid OCP (flight allowed)" if r["hybrid"] else "OCP keeping contact"
                err = "-" if c["event_time_error_s"] is None else f"{1e3 * c['event_time_error_s']:.2f} ms"
                print(f"{'':<12} {kind}; replay: switch times {err}, displacements {1e3 * c['displacement_error_m']:.3f} mm: "
                      f"{'passed' if c['passed'] else 'NOT within 1 ms / 1 mm'}")  # fmt: skip
    if args.plot:
        from wheelhop.analysis.plots import preview_figure, save_figure

        save_figure(preview_figure(runs), args.plot)
    return 0


def _road_spec(args: argparse.Namespace) -> dict[str, Any]:
    """The road options as a plain dict, for worker processes."""
    keys = ("road", "height", "length", "start", "amplitude", "wavelength", "road_class", "seed", "profile")
    return {k: getattr(args, k) for k in keys}


def _setup_sweep(p: argparse.ArgumentParser) -> None:
    from wheelhop.analysis.road_options import add_road_arguments

    _add_run_arguments(p)
    p.add_argument("--contact", default="unilateral", help="unilateral (default), paper or bonded")
    p.add_argument("--vary", action="append", required=True, metavar="NAME=START:STOP:STEP",
                   help="a parameter (or speed, km/h) to vary: START:STOP:STEP, a,b,c, or LOW:HIGH with --samples")  # fmt: skip
    p.add_argument("--samples", type=int, help="a seeded random design of this many runs over the --vary ranges")
    p.add_argument("--design-seed", type=int, default=0, help="seed of the random design (default 0)")
    p.add_argument("--out", required=True, metavar="FILE.csv", help="results, one row per run (resumable)")
    p.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster (needs wheelhop[dask])")
    add_road_arguments(p)


def _cmd_sweep(args: argparse.Namespace) -> int:
    from wheelhop.analysis.sweep import parse_axis, sweep

    params = run_parameters(args)
    axes = [parse_axis(text, random=args.samples is not None) for text in args.vary]
    run = {"contact": args.contact, "method": args.method, "events": args.events, "compiled": args.compiled, "road": _road_spec(args)}
    rows = list(sweep(params, axes, args.out, args.samples, args.design_seed, run, args.workers, args.scheduler))
    failed = [r for r in rows if r["status"] != "ok"]
    if args.json:
        print_json({"out": args.out, "new_runs": len(rows), "failed": len(failed), "rows": rows})
    else:
        print(f"{len(rows)} new runs written to {args.out} ({len(failed)} failed)")
        for r in failed[:5]:
            print(f"  run {r['id']} failed: {r['error']}")
    return 0


def _setup_liftoff_map(p: argparse.ArgumentParser) -> None:
    p.add_argument("--speeds", default="5:30:5", metavar="START:STOP:STEP", help="speeds [km/h] (default 5:30:5)")
    p.add_argument("--param", default="hE", help="second axis: hE (default) or any parameter, e.g. c2")
    p.add_argument("--range", dest="values", metavar="START:STOP:STEP", help="values of --param (default 0.01:0.20:0.01 for hE)")
    p.add_argument("--tol", type=float, default=1e-3, help="bisection tolerance of the onset (default 0.001, i.e. 1 mm for hE)")
    p.add_argument("--modes", type=int, metavar="N", help="number of beam modes")
    p.add_argument("--contact", default="unilateral", help="unilateral (default) or paper")
    p.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster")
    p.add_argument("--compiled", action="store_true", help="use the compiled fast path")


def _cmd_liftoff_map(args: argparse.Namespace) -> int:
    from wheelhop.analysis.liftoff_map import liftoff_map
    from wheelhop.analysis.sweep import parse_axis

    params = run_parameters(args)
    speeds = parse_axis(f"speed={args.speeds}", random=False).values
    default = "0.01:0.20:0.01" if args.param == "hE" else None
    if args.values is None and default is None:
        from wheelhop.model.errors import ParameterError

        raise ParameterError("--range", None, f"is required with --param {args.param}")
    values = parse_axis(f"{args.param}={args.values or default}", random=False).values
    run = {"contact": args.contact, "compiled": args.compiled}
    found = liftoff_map(params, speeds, args.param, values, args.tol, run, args.workers, args.scheduler)
    if args.json:
        print_json(found)
    else:
        print(f"lift-off onset in {args.param} (bisection to {args.tol:g}), {args.contact} contact")
        for o in found["onset"]:
            value = "-" if o["onset"] is None else f"{o['onset']:.4g}"
            print(f"  {o['speed_kmh']:6.1f} km/h: onset {args.param} = {value}   ({o['note']})")
        if found["failures"]:
            print(f"  {len(found['failures'])} grid runs failed; first: {found['failures'][0]['error']}")
    if args.plot:
        from wheelhop.analysis.plots import liftoff_map_figure, save_figure

        save_figure(liftoff_map_figure(found), args.plot)
    return 0


Handler = Callable[[argparse.Namespace], int]
Setup = Callable[[argparse.ArgumentParser], None]

COMMANDS: list[tuple[str, str, Handler, Setup | None, dict[str, bool]]] = [
    ("table1", "the paper's Table 1 and Figs. 7-8, beside the printed values", _cmd_table1, _setup_table1, {}),
    ("simulate", "simulate one run with loss of contact", _cmd_simulate, _setup_simulate, {}),
    ("convergence", "T_LC and RMS values for N = 1..20 beam modes", _cmd_convergence, _setup_convergence, {}),
    ("modes", "natural frequencies, damping and mode shapes of the linear model", _cmd_modes, _setup_modes, {"plot": False}),
    ("bode", "frequency responses from road height, rigid and deformable road", _cmd_bode, _setup_bode, {}),
    ("random-road", "ISO 8608 random road: Lyapunov RMS, loss of contact, Monte Carlo", _cmd_random_road, _setup_random_road, {}),
    ("preview", "active suspension across the bump: passive, skyhook, LQR, preview LQR, MPC, OCP", _cmd_preview, _setup_preview, {}),
    ("iri", "International Roughness Index (ASTM E1926) of a measured profile", _cmd_iri, _setup_iri, {"plot": False}),
    ("sweep", "many runs over a grid or a random design, in parallel, resumable", _cmd_sweep, _setup_sweep, {"plot": False}),
    ("liftoff-map", "where the wheel leaves the road over speed and bump height (or another parameter)", _cmd_liftoff_map, _setup_liftoff_map, {}),
    ("statics", "static equilibrium, Eqs. (35)-(37)", _cmd_statics, None, {}),
    ("export", "export the symbolic model (casadi, c, npz, mat, json, txt)", _cmd_export, _setup_export, {"json_out": False, "plot": False}),
]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``wheelhop`` command."""
    parser = _Parser(prog="wheelhop", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, help_text, handler, setup, common in COMMANDS:
        p = sub.add_parser(name, help=help_text, description=help_text)
        _add_common(p, **common)
        if setup is not None:
            setup(p)
        p.set_defaults(handler=handler)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``wheelhop`` command; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.handler(args)
    except WheelhopError as exc:
        print(f"wheelhop {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        # The reader went away (e.g. "| head"): not an error of ours; keep Python from complaining.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:
        print(f"wheelhop {args.command}: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "), file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"wheelhop {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
