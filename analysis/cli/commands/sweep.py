"""``wheelhop sweep``: many runs over a grid or a random design, in parallel, resumable."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.exits import EXIT_FAILED
from wheelhop.analysis.cli.flags import Resolved, named, refuse_given
from wheelhop.analysis.cli.limits import Size
from wheelhop.analysis.cli.options import add_contact, add_road, add_run, add_vehicle, add_workers, check_plot, road_from, workers_from
from wheelhop.analysis.cli.output import Output
from wheelhop.analysis.cli.vehicles import check_study_axes, run_setup

HELP = "many runs over a grid or a random design, in parallel, resumable"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
    add_run(p)
    add_contact(p)
    p.add_argument("--vary", action="append", required=True, metavar="NAME=START:STOP:STEP",
                   help="a field (or speed, km/h) to vary: START:STOP:STEP, a,b,c, or LOW:HIGH with --samples")  # fmt: skip
    p.add_argument("--samples", type=int, help="a seeded random design of this many runs over the --vary ranges")
    p.add_argument("--design-seed", type=int, help="seed of the random design of --samples (default 0)")
    p.add_argument("--out", required=True, metavar="FILE.csv", help="results, one row per run (resumable)")
    add_workers(p)
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster (needs wheelhop[dask])")
    p.add_argument("--retry-failed", action="store_true", help="run the failed runs of the file again")
    add_vehicle(p, "a vehicle with axles instead of the quarter car (its rows add the pitch and each axle's figures)")
    add_road(p)


def _axes(args: argparse.Namespace) -> list:
    from wheelhop.analysis.studies.sweep import parse_axis

    with named("--vary"):
        return [parse_axis(text, random=args.samples is not None, option="--vary") for text in args.vary]


def budget(args: argparse.Namespace, resolved: Resolved) -> list[Size]:
    """The runs (the grid's or --samples), the workers, the largest speed and modes varied."""
    from wheelhop.analysis.studies.sweep import design_size

    axes = _axes(args)
    runs = design_size(axes, args.samples)
    found = [Size("runs", runs, "--samples" if args.samples is not None else "--vary (the grid's runs)")]
    workers = workers_from(args)  # refused beside --scheduler
    found += [Size("workers", workers, "--workers")] if args.scheduler is None else []
    found += [Size("speed", max(a.values), "--vary speed") for a in axes if a.name == "speed"]
    found += [Size("modes", max(a.values), "--vary N") for a in axes if a.name == "N"]
    return found


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.parallel import ALIASES
    from wheelhop.analysis.studies.sweep import format_summary, plan_sweep, sweep
    from wheelhop.model.errors import ParameterError

    resolved = case_from(args)
    axes = _axes(args)
    refuse_given(resolved, {ALIASES.get(a.name, a.name): f"--vary {a.name}" for a in axes})
    setup = run_setup(args, resolved, road_from(args))
    check_study_axes(setup, [a.name for a in axes], "--vary")
    check_plot(args)
    if args.design_seed is not None and args.samples is None:
        raise ParameterError("--design-seed", args.design_seed, "applies to a random design: give --samples, or leave it out for the grid")
    seed = 0 if args.design_seed is None else args.design_seed
    plan = plan_sweep(setup, axes, args.out, args.samples, seed, workers_from(args), args.scheduler)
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
