"""Sweeps: designs, parallel runs, failures recorded, resume after a kill, Dask on loopback."""

from __future__ import annotations

import csv
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from wheelhop.analysis.sweep import Axis, design, parse_axis, sweep
from wheelhop.model.errors import ParameterError
from wheelhop.model.parameters import Parameters

FAST = Parameters().with_values(N=0, tmax=1.5)  # rigid road, short runs


def read(path: Path) -> dict[str, dict[str, str]]:
    with open(path, newline="") as fh:
        return {row["id"]: {k: v for k, v in row.items() if k != "seconds"} for row in csv.DictReader(fh)}


def test_axes_and_designs() -> None:
    assert parse_axis("hE=0.05:0.15:0.05", random=False) == Axis("hE", (0.05, 0.1, 0.15))
    assert parse_axis("speed=5,10,30", random=False).values == (5.0, 10.0, 30.0)
    assert len(design([parse_axis("speed=5:30:5", False), parse_axis("c2=0:62000:31000", False)])) == 18
    a = design([parse_axis("hE=0.01:0.2", True), parse_axis("speed=5:30", True)], samples=7, seed=3)
    assert a == design([parse_axis("hE=0.01:0.2", True), parse_axis("speed=5:30", True)], samples=7, seed=3)
    assert all(0.01 <= p["hE"] <= 0.2 and 5 <= p["speed"] <= 30 for p in a)
    for text, message in (("mass=1:2:1", "unknown parameter"), ("hE=0.2:0.1:0.05", "STOP >= START"), ("hE=0.1", "START:STOP:STEP"), ("hE", "must have the form")):
        with pytest.raises(ParameterError, match=message):
            parse_axis(text, random=False)
    with pytest.raises(ParameterError, match="LOW < HIGH"):
        parse_axis("hE=0.2:0.1", random=True)


def test_sweep_writes_every_run_and_records_failures(tmp_path: Path) -> None:
    out = tmp_path / "s.csv"
    # k2 = 40 kN/m breaks the static-deflection rule: that run fails, the sweep goes on.
    axes = [Axis("speed", (10.0, 20.0)), Axis("k2", (800000.0, 40000.0))]
    rows = list(sweep(FAST, axes, out, workers=2, show_progress=False))
    assert len(rows) == 4
    table = read(out)
    assert set(table) == {"000000", "000001", "000002", "000003"}
    failed = [r for r in table.values() if r["status"] == "failed"]
    assert len(failed) == 2 and all("static tyre deflection" in r["error"] for r in failed)
    ok = [r for r in table.values() if r["status"] == "ok"]
    assert all(float(r["acc_rms"]) > 0 and r["lift_offs"] != "" for r in ok)
    # Running it again does nothing: every run is finished.
    assert list(sweep(FAST, axes, out, workers=2, show_progress=False)) == []
    with pytest.raises(ParameterError, match="holds a different sweep"):
        list(sweep(FAST, [Axis("speed", (10.0,))], out, show_progress=False))


def test_killed_sweep_resumes_to_the_same_rows(tmp_path: Path) -> None:
    """Kill a sweep midway (SIGKILL), run the same command again, and compare with a sweep that
    was never interrupted: the same rows, none lost, none done twice."""
    args = ["--vary", "speed=5:30:2.5", "--vary", "hE=0.05:0.15:0.05", "--modes", "0", "--tmax", "1.5", "--workers", "2"]
    cmd = [sys.executable, "-m", "wheelhop.analysis.cli", "sweep", *args]
    killed = tmp_path / "killed.csv"
    proc = subprocess.Popen([*cmd, "--out", str(killed)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline:
        if killed.exists() and len(killed.read_text().splitlines()) >= 6:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    partial = read(killed)
    assert 5 <= len(partial) < 33
    subprocess.run([*cmd, "--out", str(killed)], check=True, capture_output=True)
    full = tmp_path / "full.csv"
    subprocess.run([*cmd, "--out", str(full)], check=True, capture_output=True)
    resumed, reference = read(killed), read(full)
    assert len(reference) == 33
    assert resumed == reference
    ids = [line.split(",")[0] for line in killed.read_text().splitlines()[1:]]
    assert len(ids) == len(set(ids))  # no run twice


def test_dask_local_cluster_gives_the_same_rows(tmp_path: Path) -> None:
    distributed = pytest.importorskip("dask.distributed")
    axes = [Axis("speed", (10.0, 20.0, 30.0))]
    local = tmp_path / "local.csv"
    list(sweep(FAST, axes, local, workers=2, show_progress=False))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None, processes=True) as cluster:
        remote = tmp_path / "dask.csv"
        list(sweep(FAST, axes, remote, scheduler=cluster.scheduler_address, show_progress=False))
    assert read(remote) == read(local)


def test_unreachable_scheduler(tmp_path: Path) -> None:
    pytest.importorskip("dask.distributed")
    with pytest.raises(ParameterError, match="cannot be reached"):
        list(sweep(FAST, [Axis("speed", (10.0,))], tmp_path / "x.csv", scheduler="tcp://127.0.0.1:9", show_progress=False))
