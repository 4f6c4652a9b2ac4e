"""
A sweep on a local Dask cluster
===============================

Body acceleration RMS and T_LC over a grid of speed and bump height, each run a picklable task sent
to a Dask cluster (here a :class:`dask.distributed.LocalCluster` of two worker processes on this
machine; ``wheelhop sweep --scheduler tcp://HOST:PORT`` reaches a real one). Every row is appended
to the CSV file as its run finishes, so running the same sweep again resumes it. The rigid road
(N = 0) keeps it short.
"""

import tempfile
from pathlib import Path

from dask.distributed import LocalCluster

from wheelhop.analysis.studies.config import Config
from wheelhop.analysis.studies.parallel import RunSetup
from wheelhop.analysis.studies.plots import sweep_figure
from wheelhop.analysis.studies.sweep import parse_axis, plan_sweep, sweep


def main():
    """Plan the sweep, run it on the cluster and draw it."""
    axes = [parse_axis("speed=10:30:5", random=False), parse_axis("hE=0.05,0.10,0.15", random=False)]
    out = Path(tempfile.mkdtemp()) / "sweep.csv"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        plan = plan_sweep(RunSetup(Config().with_values(N=0)), axes, out, scheduler=cluster.scheduler_address)
        rows = list(sweep(plan, show_progress=False))
    print(out.read_text(encoding="utf-8").splitlines()[0])
    print(f"{len(rows)} runs, {sum(r['status'] == 'ok' for r in rows)} ok")
    return sweep_figure(rows, [a.name for a in axes])


if __name__ == "__main__":  # the cluster's worker processes import this file too: run only in the main one
    fig = main()
