"""``wheelhop bridge``: vehicles crossing a bridge, one crossing or the amplification over speeds."""

from __future__ import annotations

import argparse
from typing import Any

from wheelhop.analysis.cli.cases import BRIDGE, case_from
from wheelhop.analysis.cli.commands.bridge_options import add_bridge_case
from wheelhop.analysis.cli.exits import EXIT_FAILED
from wheelhop.analysis.cli.flags import Resolved
from wheelhop.analysis.cli.limits import Size
from wheelhop.analysis.cli.options import add_road, add_workers, check_plot, workers_from
from wheelhop.analysis.cli.output import Output

HELP = "vehicles crossing a bridge: deflection, amplification factor (over speeds), accelerations, lift-off"
KIND = BRIDGE


def setup(p: argparse.ArgumentParser) -> None:
    add_bridge_case(p)
    p.add_argument(
        "--speeds",
        metavar="START:STOP:STEP",
        help="the amplification factor over these speeds [km/h], or alpha=START:STOP:STEP in Frýba's speed parameter alpha = pi V / (omega_1 L) "
        "(in parallel, resumable with --out)",
    )
    add_workers(p, "worker processes of --speeds")
    p.add_argument("--out", metavar="FILE.csv", help="with --speeds: write each speed's row as it finishes; run again to resume")
    p.add_argument("--retry-failed", action="store_true", help="with --out: run the file's failed speeds again")
    add_road(p, default=None)


def _speeds(args: argparse.Namespace, case: Any) -> tuple[float, ...]:
    """--speeds [km/h], or ``alpha=START:STOP:STEP`` (the speed parameter alpha = V / V_cr, the
    span's critical speed), as km/h."""
    from wheelhop.analysis.studies.sweep import parse_range

    grid = args.speeds.removeprefix("alpha=")
    speeds = parse_range("speed", grid, "--speeds").values
    return tuple(a * case.span.critical_speed() * 3.6 for a in speeds) if grid != args.speeds else speeds


def budget(args: argparse.Namespace, resolved: Resolved) -> list[Size]:
    """With --speeds: a run per speed, the workers, the largest speed."""
    if args.speeds is None:
        return []
    speeds = _speeds(args, resolved.case)
    return [Size("runs", len(speeds), "--speeds"), Size("workers", workers_from(args), "--workers"), Size("speed", max(speeds), "--speeds")]


def run(args: argparse.Namespace, out: Output) -> int:
    from wheelhop.model.errors import ParameterError

    resolved = case_from(args)
    case = resolved.case
    for given, flag in ((args.out, "--out"), (args.workers, "--workers")):
        if args.speeds is None and given is not None:
            raise ParameterError(flag, given, "applies to --speeds only")
    if args.retry_failed and args.out is None:
        raise ParameterError("--retry-failed", True, "applies to --speeds with --out only")
    check_plot(args)
    if args.speeds is not None:
        from wheelhop.analysis.studies.bridge import format_speeds, speed_sweep
        from wheelhop.analysis.studies.parallel import check_workers

        if "speed" in resolved.given:
            raise ParameterError(resolved.given["speed"], None, "is varied by --speeds: give it once")
        speeds = _speeds(args, case)
        workers = check_workers(workers_from(args))
        if args.out:
            from wheelhop.model.files import check_writable

            check_writable(args.out)
        rows = speed_sweep(case, speeds, workers, args.out, retry_failed=args.retry_failed)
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
