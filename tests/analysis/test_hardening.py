"""One test per class of fault a careless user meets: bad input (one line, exit 2, nothing written),
a failure that must not exit 0, processes that must die with their parent, files that a closed
stdout must not lose, and the mode bits of what is written. Each asserts the exit code, the
one-line stderr, and the files and processes left behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from figure_check import assert_drawn_png

from wheelhop.analysis.cli import main

WHEELHOP = [sys.executable, "-m", "wheelhop.analysis.cli"]

#: Bad input for every command, one cause each: a number out of range or not finite, a negative
#: seed, a bad choice, a size above the limits, a figure type, a path under a file, a broken TOML
#: file, an unknown or repeated field, options that contradict each other, an unknown argument,
#: a scheduler that cannot be reached, a worker count.
BAD_INPUT = [
    (["simulate", "--speed", "nan"], "--speed = nan: must be > 0 km/h"),
    (["simulate", "--speed", "1e6"], "--speed = 1000000.0: is above 500"),
    (["simulate", "--modes", "500"], "--modes = 500: is above 60"),
    (["simulate", "--dt", "1e-9"], "error: --dt = 1e-09: must be >= 1e-05 s"),
    (["simulate", "--tmax", "1e7"], "tmax / dt = 10000000000: is above 2e+06"),
    (["simulate", "--road", "iso8608", "--seed", "-1"], "seed = -1: must be an integer >= 0"),
    (["simulate", "--road", "sine", "--wavelength", "0"], "sine wavelength = 0.0: must be > 0"),
    (["simulate", "--profile", "p.csv"], "is not an option of the road 'bump'"),
    (["simulate", "--plot", "afile/x.png"], "afile is a file, not a folder"),
    (["simulate", "--save", "afile/x.npz"], "afile is a file, not a folder"),
    (["simulate", "--plot", "x.xyz"], "extension must be one of"),
    (["simulate", "--params", "broken.toml"], "broken.toml: is not valid TOML"),
    (["simulate", "--set", "m1=abc"], "--set m1 = 'abc': must be a number"),
    (["simulate", "--set", "V=1", "--set", "V=2"], "sets V a second time"),
    (["simulate", "--compiled", "--method", "paper-rk4"], "--compiled = True: picks its own scheme: give no --method"),
    (["convergence", "--max-modes", "100"], "--max-modes = 100: is above 60"),
    (["modes", "--modes", "-1"], "error: --modes = -1: must be an integer >= 0"),
    (["bode", "--fmin", "10", "--fmax", "1"], "must satisfy 0 < fmin < fmax"),
    (["bode", "--load-width", "-1"], "bode: error: unrecognized arguments: -1"),
    (["random-road", "--seed", "-1"], "--seed = -1: must be an integer >= 0"),
    (["random-road", "--duration", "1e9"], "--duration / dt = 1000000000000: is above 2e+06"),
    (["random-road", "--runs", "1000"], "--runs = 1000: is above 200"),
    (["preview", "--u-max", "-1"], "error: --u-max = -1.0: must be > 0"),
    (["iri", "p.csv", "--set", "m1=100"], "does not apply to the IRI, whose car is the golden car"),
    (["iri", "broken.toml"], "the header must be 'distance_m,height_m'"),
    (["sweep", "--vary", "speed=5,10", "--workers", "0", "--out", "s.csv"], "workers = 0: must be an integer >= 1"),
    (["sweep", "--vary", "speed=5,10", "--scheduler", "notanaddress", "--out", "s.csv"], "scheduler = 'notanaddress'"),
    (["sweep", "--vary", "speed=5,10", "--design-seed", "-1", "--samples", "3", "--out", "s.csv"], "design_seed = -1"),
    (["sweep", "--vary", "speed=5,10", "--vary", "V=3,4", "--out", "s.csv"], "each field may be varied once"),
    (["sweep", "--vary", "V=3,4", "--set", "V=5", "--out", "s.csv"], "--set V: is varied by --vary V"),
    (["sweep", "--vary", "speed=5,10", "--out", "afile/s.csv"], "afile is a file, not a folder"),
    (["liftoff-map", "--range=-0.1:0.1:0.05"], "hE = -0.1: must be > 0"),
    (["liftoff-map", "--range=0.1:0.2"], "--range = 'hE=0.1:0.2': a grid needs"),
    (["liftoff-map", "--speeds", "5:900:100"], "--speeds = 805.0: is above 500"),
    (["liftoff-map", "--tol", "0"], "tol = 0.0: must be > 0"),
    (["statics", "--set", "N=1.5"], "--set N = '1.5': must be an integer"),
    (["export", "--format", "txt", "--out", "afile"], "output folder = 'afile': is a file, not a folder"),
    (["table1", "--set", "V=3"], "the speed cannot be set"),
    (["simulate", "--speed", "0"], "--speed = 0.0: must be > 0 km/h"),
    (["simulate", "--contact", "glued"], "argument --contact: invalid choice: 'glued'"),
    (["simulate", "--law", "flat"], "argument --law: invalid choice: 'flat'"),
    (["simulate", "--road", "cobbles"], "argument --road: invalid choice: 'cobbles'"),
    (["simulate", "--road", "csv"], "--profile: profile: is required with the road 'csv'"),
    (["simulate", "--road", "csv", "--profile", "/nonexistent.csv"], "cannot read profile"),
    (["simulate", "--modes", "-2"], "error: --modes = -2: must be an integer >= 0"),
    (["simulate", "--save", "out.xlsx", "--tmax", "0.1"], "must end in .npz or .csv"),
    (["simulate", "--speed", "20", "--set", "V=3"], "error: --set V: is also given by --speed: give it once"),
    (["statics", "--set", "m1=-1"], "m1 = -1.0: must be > 0"),
    (["statics", "--set", "bogus=1"], "bogus: unknown parameter; valid names are"),
    (["statics", "--set", "N=x"], "N = 'x': must be an integer"),
    (["statics", "--params", "/nonexistent/p.toml"], "cannot be read"),
    (["statics", "--params", "negative.toml"], "error: negative.toml: m1 = -1.0: must be > 0"),
    (["export", "--format", "xls", "--out", "d"], "invalid choice: 'xls'"),
    (["convergence", "--max-modes", "0"], "--max-modes = 0: must be >= 1"),
    (["random-road", "--class", "Z"], "argument --class: invalid choice: 'Z'"),
    (["random-road", "--speed", "-60"], "--speed = -60.0: must be > 0 km/h"),
    (["random-road", "--runs", "0"], "--runs = 0: must be >= 1"),
    (["iri", "/nonexistent.csv"], "cannot read profile"),
    (["preview", "--controller", "pid"], "argument --controller: invalid choice: 'pid'"),
    (["simulate", "--compiled", "--set", "truncation=static"], "truncation = 'static': is not supported by CompiledRK4"),
    (["bode", "--set", "truncation=static"], "truncation = 'static': is not supported by linearise: use truncation = 'dropped'"),
    (["statics", "--set", "truncation=clamped"], "truncation = 'clamped': must be one of dropped, static"),
    (["simulate", "--set", "c2=0", "--set", "truncation=static"], "c2 = 0.0: must be > 0 with truncation = 'static'"),
    (["bridge", "--set", "zeta=-1"], "--set zeta = -1.0: must be >= 0"),
    (["bridge", "--set", "bogus=1"], "--set bogus: is not a field of the span, the structure, the run or the vehicles"),
    (["bridge", "--modes", "0"], "error: --modes = 0: must be an integer from 1 to 400"),
    (["bridge", "--speeds", "10:5:5"], "needs STEP > 0 and STOP >= START"),
    (["bridge", "--out", "x.csv"], "--out = 'x.csv': applies to --speeds only"),
    (["bridge", "--vehicle", "bus"], "argument --vehicle: invalid choice: 'bus'"),
    (["bridge", "--params", "broken.toml"], "broken.toml: is not valid TOML"),
    (["bridge", "--speeds", "10:30:10", "--workers", "0"], "workers = 0: must be an integer >= 1"),
    (["bridge", "--speeds", "10:30:10", "--plot", "afile/x.png"], "afile is a file, not a folder"),
    (["bridge", "--speed", "1e4"], "--speed = 10000.0: is above 500"),
    (["drive-by", "--truck", "-1"], "--truck = -1.0: must be > 0 N"),
    (["drive-by", "--class", "Z"], "argument --class: invalid choice: 'Z'"),
    # each field once, whichever way it is given; errors name what was typed
    (["preview", "--u-max", "3000", "--set", "u_max=4000"], "error: --set u_max: is also given by --u-max: give it once"),
    (["bridge", "--modes", "3", "--set", "N=5"], "error: --set N: is also given by --modes: give it once"),
    (["simulate", "--law", "cosine", "--set", "law=parabola"], "error: --set law: is also given by --law: give it once"),
    (["simulate", "--speed", "10", "--speed", "20"], "error: argument --speed: is given twice: give it once"),
    (["sweep", "--vary", "speed=5,10", "--speed", "20", "--out", "s.csv"], "error: --speed: is varied by --vary speed: give it once"),
    (["sweep", "--vary", "N=1:2:0.5", "--out", "s.csv"], "error: --vary N = '0.5': must be an integer"),
    (["liftoff-map", "--param", "c2", "--range", "1000:2000:1000", "--set", "c2=5"], "error: --set c2: is varied by --param c2: give it once"),
    (["liftoff-map", "--modes", "0", "--set", "V=3"], "error: --set V: is varied by --speeds: give it once"),
    (["bridge", "--speeds", "10:30:10", "--set", "speed=20"], "error: --set speed: is varied by --speeds: give it once"),
    (["bridge", "--contact", "bonded", "--set", "contact=paper"], "error: --set contact: is also given by --contact: give it once"),
]


@pytest.fixture
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A working folder holding a plain file, a broken TOML file, one with a value out of range and a valid profile."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("")
    (tmp_path / "broken.toml").write_text("[vehicle\nm1 = 1\n")
    (tmp_path / "negative.toml").write_text("[vehicle]\nm1 = -1\n")
    (tmp_path / "p.csv").write_text("distance_m,height_m\n" + "".join(f"{0.25 * i},0.0\n" for i in range(400)))
    return tmp_path


def test_an_unknown_command_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["nosuchcommand"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "invalid choice: 'nosuchcommand'" in err


@pytest.mark.parametrize("args,message", BAD_INPUT, ids=[" ".join(a) for a, _ in BAD_INPUT])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(
    workdir: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    before = sorted(p.name for p in workdir.iterdir())
    code = main(args)
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith(f"wheelhop {args[0]}: error: ") and message in err, err
    assert sorted(p.name for p in workdir.iterdir()) == before  # validated before any file


def test_limits_give_way_to_no_limits(workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["statics", "--set", "N=61"]) == 2
    assert "add --no-limits to run it anyway" in capsys.readouterr().err
    assert main(["statics", "--set", "N=61", "--no-limits", "--json"]) == 0


def test_failed_runs_never_exit_0(workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A tyre of 40 or 30 kN/m breaks the static-deflection rule in every run: the sweep exits 1
    and says so, a rerun into the same file still exits 1, and so does the lift-off map."""
    args = ["sweep", "--vary", "k2=40000,30000", "--modes", "0", "--tmax", "0.5", "--workers", "1", "--out", "s.csv"]
    assert main(args) == 1
    out = capsys.readouterr().out
    assert "2 new runs written to s.csv (2 failed)" in out and "holds 2 failed runs of 2" in out
    assert main(args) == 1
    assert "0 new runs" in capsys.readouterr().out
    assert main([*args, "--retry-failed"]) == 1
    assert "2 new runs written to s.csv (2 failed)" in capsys.readouterr().out
    liftoff = ["liftoff-map", "--param", "k2", "--range", "30000:40000:10000", "--speeds", "10:10:1", "--modes", "0", "--workers", "1"]
    assert main(liftoff) == 1


def _descendants(pid: int) -> list[tuple[int, str]]:
    table = subprocess.run(["ps", "-eo", "pid=,ppid=,stat=,comm="], capture_output=True, text=True).stdout.split("\n")
    rows = [line.split(None, 3) for line in table if line.strip()]
    found, frontier = [], {pid}
    while frontier:
        children = [(int(p), comm) for p, pp, stat, comm in rows if int(pp) in frontier and not stat.startswith("Z")]
        found += children
        frontier = {p for p, _ in children}
    return found


def _wait_for(condition, seconds: float = 120.0) -> bool:
    deadline = time.time() + seconds
    while time.time() < deadline:
        if condition():
            return True
        time.sleep(0.01)
    return False


def _alive(pid: int) -> bool:
    state = subprocess.run(["ps", "-o", "stat=", "-p", str(pid)], capture_output=True, text=True).stdout.strip()
    return bool(state) and not state.startswith("Z")


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_an_interrupted_sweep_leaves_no_process(tmp_path: Path, signum: int) -> None:
    out = tmp_path / "s.csv"
    cmd = [*WHEELHOP, "sweep", "--vary", "speed=5:30:1", "--modes", "0", "--tmax", "1", "--workers", "2", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    assert _wait_for(lambda: out.exists() and len(out.read_text().splitlines()) >= 2)  # the workers are running
    family = [pid for pid, _ in _descendants(proc.pid)]
    assert family  # the workers (and the resource tracker)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and err.strip().splitlines() == ["wheelhop sweep: interrupted"]
    assert _wait_for(lambda: not any(_alive(pid) for pid in family), 10.0)


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_an_interrupted_compile_kills_the_compiler_and_cleans_up(tmp_path: Path, signum: int) -> None:
    cache = tmp_path / "cache"
    env = dict(os.environ, WHEELHOP_CACHE=str(cache))
    cmd = [*WHEELHOP, "simulate", "--compiled", "--modes", "3", "--tmax", "0.5"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
    compilers = ("gcc", "cc", "cc1", "as", "collect2", "ld")
    assert _wait_for(lambda: any(comm in compilers for _, comm in _descendants(proc.pid)))
    family = [pid for pid, _ in _descendants(proc.pid)]
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and err.strip().splitlines() == ["wheelhop simulate: interrupted"]
    assert _wait_for(lambda: not any(_alive(pid) for pid in family), 10.0)
    left = [p.name for p in cache.rglob("*")] if cache.exists() else []
    assert not [name for name in left if name.startswith(".build-") or name.endswith((".c", ".o"))], left


@pytest.mark.parametrize("stdout", ["| head -1", ">&-"], ids=["pipe closed early", "stdout closed"])
def test_a_closed_stdout_loses_no_requested_file(tmp_path: Path, stdout: str) -> None:
    cmd = " ".join([*WHEELHOP, "simulate", "--modes", "0", "--tmax", "1", "--plot", "p.png", "--save", "r.npz"])
    run = subprocess.run(["bash", "-c", f"{cmd} {stdout}; exit ${{PIPESTATUS[0]}}"], cwd=tmp_path, capture_output=True, text=True)
    assert run.returncode == 0 and run.stderr == ""
    assert_drawn_png(tmp_path / "p.png")
    assert np.load(tmp_path / "r.npz")["t"][-1] == pytest.approx(1.0)  # the whole run


@pytest.mark.parametrize("umask,mode", [(0o022, 0o644), (0o077, 0o600)], ids=["umask 022", "umask 077"])
def test_written_files_keep_the_umask_mode(tmp_path: Path, capsys: pytest.CaptureFixture[str], umask: int, mode: int) -> None:
    previous = os.umask(umask)
    try:
        assert main(["simulate", "--modes", "0", "--tmax", "0.5", "--plot", str(tmp_path / "p.png"), "--save", str(tmp_path / "r.csv")]) == 0
        assert main(["sweep", "--vary", "speed=10,20", "--modes", "0", "--tmax", "0.5", "--workers", "1", "--out", str(tmp_path / "s.csv")]) == 0
        assert main(["export", "--format", "txt", "--set", "N=1", "--out", str(tmp_path / "model")]) == 0
    finally:
        os.umask(previous)
    capsys.readouterr()
    written = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert {p.name for p in written} >= {"p.png", "r.csv", "s.csv", "s.csv.sweep.json"} and len(written) >= 5
    assert {p.name: oct(p.stat().st_mode & 0o777) for p in written} == {p.name: oct(mode) for p in written}


@pytest.mark.parametrize("errno_,code", [(28, 1), (13, 2)], ids=["disk full: a failure", "no permission: bad input"])
def test_a_write_error_names_the_requested_file_and_leaves_no_temporary(
    workdir: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, errno_: int, code: int
) -> None:
    import wheelhop.model.files as files

    def fails(fd: int) -> None:
        raise OSError(errno_, os.strerror(errno_))

    monkeypatch.setattr(files.os, "fsync", fails)
    before = sorted(p.name for p in workdir.iterdir())
    assert main(["simulate", "--modes", "0", "--tmax", "0.5", "--plot", "fig.png"]) == code
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"wheelhop simulate: error: {os.strerror(errno_)}: fig.png"]
    assert sorted(p.name for p in workdir.iterdir()) == before  # no temporary file, no partial figure
