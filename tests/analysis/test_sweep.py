"""Sweeps: designs, parallel runs, failures recorded, resume after a kill, Dask on loopback."""

from __future__ import annotations

import csv
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from wheelhop.analysis.cli import main
from wheelhop.analysis.studies.config import Config
from wheelhop.analysis.studies.parallel import RunSetup
from wheelhop.analysis.studies.sweep import Axis, design, parse_axis, plan_sweep, sweep
from wheelhop.model.errors import ParameterError

FAST = RunSetup(Config().with_values(N=0, tmax=1.5))  # rigid road, short runs


def read(path: Path) -> dict[str, dict[str, str]]:
    with open(path, newline="") as fh:
        return {row["id"]: {k: v for k, v in row.items() if k != "seconds"} for row in csv.DictReader(fh)}


def run_sweep(axes, out, **kwargs):
    retry = kwargs.pop("retry_failed", False)
    return list(sweep(plan_sweep(FAST, axes, out, **kwargs), retry_failed=retry, show_progress=False))


def test_axes_and_designs() -> None:
    assert parse_axis("hE=0.05:0.15:0.05", random=False) == Axis("hE", (0.05, 0.1, 0.15))
    assert parse_axis("speed=5,10,30", random=False).values == (5.0, 10.0, 30.0)
    assert parse_axis("N=1:3:1", random=False).values == (1, 2, 3)  # integers stay integers
    assert parse_axis("N=0,2", random=False).values == (0, 2)
    assert parse_axis("pressure_law=uniform,cosine", random=False).values == ("uniform", "cosine")
    assert len(list(design([parse_axis("speed=5:30:5", False), parse_axis("c2=0:62000:31000", False)]))) == 18
    a = list(design([parse_axis("hE=0.01:0.2", True), parse_axis("speed=5:30", True)], samples=7, seed=3))
    assert a == list(design([parse_axis("hE=0.01:0.2", True), parse_axis("speed=5:30", True)], samples=7, seed=3))  # seeded
    assert a != list(design([parse_axis("hE=0.01:0.2", True), parse_axis("speed=5:30", True)], samples=7, seed=4))
    assert len({(p["hE"], p["speed"]) for p in a}) == 7  # seven distinct points, not one repeated
    assert all(0.01 <= p["hE"] <= 0.2 and 5 <= p["speed"] <= 30 for p in a)
    for text, message in (
        ("spring=1:2:1", "unknown parameter"),
        ("hE=0.2:0.1:0.05", "STOP >= START"),
        ("hE=0.1", "START:STOP:STEP"),
        ("hE", "must have the form"),
        ("N=0.5:2:0.5", "N = '0.5': must be an integer"),
        ("N=-1,2", "N = -1: must be an integer >= 0"),
        ("hE=-0.1,0.1", "hE = -0.1: must be > 0"),
    ):
        with pytest.raises(ParameterError, match=message):
            parse_axis(text, random=False)
    with pytest.raises(ParameterError, match="LOW < HIGH"):
        parse_axis("hE=0.2:0.1", random=True)
    with pytest.raises(ParameterError, match="name the same field|each field may be varied once"):
        list(design([Axis("speed", (10.0,)), Axis("V", (3.0,))]))


def test_a_million_runs_are_generated_lazily() -> None:
    points = design([parse_axis("speed=1:1000000:1", False)])
    assert next(points) == {"speed": 1.0} and next(points) == {"speed": 2.0}


def test_sweep_writes_every_run_and_records_failures(tmp_path: Path) -> None:
    out = tmp_path / "s.csv"
    # k2 = 40 kN/m breaks the static-deflection rule: those runs fail, the sweep goes on.
    axes = [Axis("speed", (10.0, 20.0)), Axis("k2", (800000.0, 40000.0))]
    rows = run_sweep(axes, out, workers=2)
    assert len(rows) == 4
    table = read(out)
    assert set(table) == {"000000", "000001", "000002", "000003"}
    failed = [r for r in table.values() if r["status"] == "failed"]
    assert len(failed) == 2 and all("static tyre deflection" in r["error"] for r in failed)
    ok = [r for r in table.values() if r["status"] == "ok"]
    assert all(float(r["acc_rms"]) > 0 and r["lift_offs"] != "" for r in ok)
    # Running it again does nothing: every run is finished; --retry-failed runs the failed ones.
    assert run_sweep(axes, out, workers=2) == []
    retried = run_sweep(axes, out, workers=1, retry_failed=True)
    assert sorted(r["id"] for r in retried) == sorted(k for k, r in table.items() if r["status"] == "failed")
    assert read(out) == table
    with pytest.raises(ParameterError, match="holds a different sweep"):
        run_sweep([Axis("speed", (10.0,))], out)


def test_bad_run_options_are_refused_before_any_file(tmp_path: Path) -> None:
    out = tmp_path / "x.csv"
    for setup, kwargs, message in (
        (FAST, {"workers": 0}, "workers = 0: must be an integer >= 1"),
        (FAST, {"samples": 0}, "samples = 0: must be an integer >= 1"),
        (FAST, {"seed": -1, "samples": 3}, "design_seed = -1: must be an integer >= 0"),
    ):
        with pytest.raises(ParameterError, match=message):
            axes = [parse_axis("hE=0.01:0.2", True)] if "samples" in kwargs else [Axis("speed", (10.0,))]
            plan_sweep(setup, axes, out, **kwargs)
    assert not out.exists() and not (tmp_path / "x.csv.sweep.json").exists()


def test_killed_sweep_resumes_to_the_same_rows(tmp_path: Path) -> None:
    """Kill a sweep midway (SIGKILL), run the same sweep again, and compare with a sweep that
    was never interrupted: the same rows, none lost, none done twice; no worker outlives it."""
    args = ["--vary", "speed=5:30:5", "--vary", "hE=0.05,0.1,0.15", "--modes", "0", "--tmax", "1", "--workers", "2"]
    killed = tmp_path / "killed.csv"
    proc = subprocess.Popen([sys.executable, "-m", "wheelhop.analysis.cli", "sweep", *args, "--out", str(killed)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    assert _wait_for(lambda: killed.exists() and len(killed.read_text().splitlines()) >= 3, 120.0, 0.01)
    children = _children(proc.pid)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    partial = read(killed)
    assert children and 2 <= len(partial) < 18
    assert _wait_for(lambda: not any(_alive(pid) for pid in children), 10.0)  # the workers die with their parent
    # The same sweep again, resumed, and one never interrupted: in this process, with one worker
    # (the file resumes, whatever the workers; a row does not depend on which worker ran it).
    one_worker = [*args[:-1], "1"]
    assert main(["sweep", *one_worker, "--out", str(killed)]) == 0
    full = tmp_path / "full.csv"
    assert main(["sweep", *one_worker, "--out", str(full)]) == 0
    resumed, uninterrupted = read(killed), read(full)
    assert len(uninterrupted) == 18
    assert resumed == uninterrupted
    ids = [line.split(",")[0] for line in killed.read_text().splitlines()[1:]]
    assert len(ids) == len(set(ids))  # no run twice


def _wait_for(condition, seconds: float, poll: float = 0.05) -> bool:
    deadline = time.time() + seconds
    while time.time() < deadline:
        if condition():
            return True
        time.sleep(poll)
    return False


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def _alive(pid: int) -> bool:
    state = subprocess.run(["ps", "-o", "stat=", "-p", str(pid)], capture_output=True, text=True).stdout.strip()
    return bool(state) and not state.startswith("Z")


def test_dask_local_cluster_gives_the_same_rows(tmp_path: Path) -> None:
    """The same rows on a Dask cluster (one worker process, on loopback) as in this process; five
    runs make two of the cluster's batches."""
    distributed = pytest.importorskip("dask.distributed")
    from wheelhop.analysis.studies.parallel import DASK_BATCH

    axes = [Axis("speed", (10.0, 15.0, 20.0, 25.0, 30.0))]
    assert len(axes[0].values) > DASK_BATCH
    local = tmp_path / "local.csv"
    run_sweep(axes, local, workers=1)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, host="127.0.0.1", dashboard_address=None, processes=True) as cluster:
        remote = tmp_path / "dask.csv"
        run_sweep(axes, remote, scheduler=cluster.scheduler_address)
    assert read(remote) == read(local)


def test_unreachable_scheduler_writes_nothing(tmp_path: Path) -> None:
    pytest.importorskip("dask.distributed")
    out = tmp_path / "x.csv"
    with pytest.raises(ParameterError, match="cannot be reached"):
        run_sweep([Axis("speed", (10.0,))], out, scheduler="notanaddress")
    assert not out.exists()
