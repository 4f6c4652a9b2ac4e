"""``wheelhop sweep``: many runs over a grid or a random design, in parallel, resumable."""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.cases import CONFIG, case_from
from wheelhop.analysis.cli.exits import EXIT_FAILED
from wheelhop.analysis.cli.flags import named, refuse_given
from wheelhop.analysis.cli.limits import check_size
from wheelhop.analysis.cli.options import add_contact, add_road, add_run, check_plot, road_from, solver_from
from wheelhop.analysis.cli.output import Output

HELP = "many runs over a grid or a random design, in parallel, resumable"
KIND = CONFIG


def setup(p: argparse.ArgumentParser) -> None:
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


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.analysis.studies.parallel import ALIASES, RunSetup
    from wheelhop.analysis.studies.sweep import format_summary, parse_axis, plan_sweep, sweep

    resolved = case_from(args)
    with named("--vary"):
        axes = [parse_axis(text, random=args.samples is not None, option="--vary") for text in args.vary]
    for axis in axes:
        if axis.name == "speed":
            check_size(args, "speed", max(axis.values), "--vary speed")
    refuse_given(resolved, {ALIASES.get(a.name, a.name): f"--vary {a.name}" for a in axes})
    setup = RunSetup(resolved.case, road_from(args), args.contact, solver_from(args))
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
