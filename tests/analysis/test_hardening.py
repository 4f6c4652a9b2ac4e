"""One test per class of fault a careless user meets: bad input (one line, exit 2, nothing written),
a failure that must not exit 0, processes that must die with their parent, files that a closed
stdout must not lose, and the mode bits of what is written. Each asserts the exit code, the
one-line stderr, and the files and processes left behind."""

from __future__ import annotations

import math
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
from wheelhop.analysis.cli.table import COMMANDS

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
    (["simulate", "--tmax", "1e7"], "--tmax / dt = 10000000001: is above 2e+06"),
    (["simulate", "--road", "iso8608", "--seed", "-1"], "seed = -1: must be an integer >= 0"),
    (["simulate", "--road", "sine", "--wavelength", "0"], "sine wavelength = 0.0: must be > 0"),
    (["simulate", "--profile", "p.csv"], "is not an option of the road 'bump'"),
    (["simulate", "--plot", "afile/x.png"], "afile is a file, not a folder"),
    (["simulate", "--save", "afile/x.npz"], "afile is a file, not a folder"),
    (["simulate", "--plot", "x.xyz"], "extension must be one of"),
    (["simulate", "--params", "broken.toml"], "--params = 'broken.toml': is not valid TOML"),
    (["simulate", "--set", "m1=abc"], "--set m1 = 'abc': must be a number"),
    (["simulate", "--set", "V=1", "--set", "V=2"], "sets V a second time"),
    (["simulate", "--compiled", "--method", "paper-rk4"], "--compiled = True: picks its own scheme: give no --method"),
    (["convergence", "--max-modes", "100"], "--max-modes = 100: is above 60"),
    (["modes", "--modes", "-1"], "error: --modes = -1: must be an integer >= 0"),
    (["bode", "--fmin", "10", "--fmax", "1"], "must satisfy 0 < fmin < fmax"),
    (["bode", "--load-width", "-1"], "bode: error: unrecognized arguments: -1"),
    (["random-road", "--seed", "-1"], "--seed = -1: must be an integer >= 0"),
    (["random-road", "--duration", "1e9"], "--duration / dt = 1000000005001: is above 2e+06"),
    (["random-road", "--runs", "5000"], "--runs = 5000: is above 1000"),
    (["preview", "--u-max", "-1"], "error: --u-max = -1.0: must be > 0"),
    (["iri", "p.csv", "--set", "m1=100"], "does not apply to the IRI, whose car is the golden car"),
    (["iri", "broken.toml"], "the header must be 'distance_m,height_m'"),
    (["sweep", "--vary", "speed=5,10", "--workers", "0", "--out", "s.csv"], "workers = 0: must be an integer >= 1"),
    (["sweep", "--vary", "speed=5,10", "--scheduler", "notanaddress", "--out", "s.csv"], "scheduler = 'notanaddress'"),
    (["sweep", "--vary", "speed=5,10", "--design-seed", "-1", "--samples", "3", "--out", "s.csv"], "--design-seed = -1"),
    (["sweep", "--vary", "speed=5,10", "--vary", "V=3,4", "--out", "s.csv"], "each field may be varied once"),
    (["sweep", "--vary", "V=3,4", "--set", "V=5", "--out", "s.csv"], "--set V: is varied by --vary V"),
    (["sweep", "--vary", "speed=5,10", "--out", "afile/s.csv"], "afile is a file, not a folder"),
    (["liftoff-map", "--range=-0.1:0.1:0.05"], "--range = -0.1: hE must be > 0"),
    (["liftoff-map", "--range=0.1:0.2"], "--range = '0.1:0.2': a grid needs START:STOP:STEP or a,b,c"),
    (["liftoff-map", "--speeds", "5:900:100"], "--speeds = 805.0: is above 500"),
    (["liftoff-map", "--tol", "0"], "tol = 0.0: must be > 0"),
    (["statics", "--set", "N=1.5"], "--set N = '1.5': must be an integer"),
    (["export", "--format", "txt", "--out", "afile"], "output folder = 'afile': is a file, not a folder"),
    (["table1", "--set", "V=3"], "the speed cannot be set"),
    (["simulate", "--speed", "0"], "--speed = 0.0: must be > 0 km/h"),
    (["simulate", "--contact", "glued"], "argument --contact: invalid choice: 'glued'"),
    (["simulate", "--law", "flat"], "argument --law: invalid choice: 'flat'"),
    (["simulate", "--road", "cobbles"], "argument --road: invalid choice: 'cobbles'"),
    (["simulate", "--road", "csv"], "--profile: is required with the road 'csv'"),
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
    (["convergence", "--max-modes", "0"], "--max-modes = 0: must be an integer >= 1"),
    (["random-road", "--class", "Z"], "argument --class: invalid choice: 'Z'"),
    (["random-road", "--speed", "-60"], "--speed = -60.0: must be > 0 km/h"),
    (["random-road", "--runs", "0"], "--runs = 0: must be an integer >= 1"),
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
    (["bridge", "--params", "broken.toml"], "--params = 'broken.toml': is not valid TOML"),
    (["bridge", "--speeds", "10:30:10", "--workers", "0"], "workers = 0: must be an integer >= 1"),
    (["bridge", "--speeds", "10:30:10", "--plot", "afile/x.png"], "afile is a file, not a folder"),
    (["bridge", "--speed", "1e4"], "--speed = 10000.0: is above 500"),
    (["drive-by", "--truck", "-1"], "--truck = -1.0: must be > 0"),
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
def test_bad_input_is_one_line_exit_2_and_writes_nothing(workdir: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str) -> None:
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
    assert proc.returncode == 128 + signum and err.strip().splitlines() == ["wheelhop sweep: interrupted"]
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
    assert proc.returncode == 128 + signum and err.strip().splitlines() == ["wheelhop simulate: interrupted"]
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


# -- class tests of issue 20: the size budget, messages as typed, files and settings taken silently --

#: The options each command needs to run at all (its smallest case); every command is listed, so a
#: new command must be added here to be walked.
REQUIRED: dict[str, list[str]] = {
    "table1": [], "simulate": [], "convergence": [], "modes": [], "bode": [], "random-road": [], "preview": [], "iri": ["p.csv"],
    "sweep": ["--vary", "speed=5,10", "--out", "s.csv"], "liftoff-map": [], "statics": [], "export": ["--format", "txt", "--out", "d"],
    "bridge": ["--speeds", "50,100"], "drive-by": [],
}  # fmt: skip

#: The budget entries every command of a case kind measures (its own options measure more).
MEASURED = {
    "CONFIG": {"modes", "speed", "output points", "result values"},
    "BRIDGE": {"modes", "output points", "result values", "road samples", "speed"},
}

#: An oversized value of each budget entry its case kind measures, given by --set.
OVERSIZED = {"CONFIG": ["N=1000", "tmax=1e5"], "BRIDGE": ["N=300", "duration=1e5", "L=1e6"]}


def _kind(name: str) -> str:
    from wheelhop.analysis.cli.cases import BRIDGE

    return "BRIDGE" if COMMANDS[name].KIND is BRIDGE else "CONFIG"


def _refused(argv: list[str], workdir: Path, capsys: pytest.CaptureFixture[str], *parts: str, within: float = 2.0) -> str:
    """Run ``argv``: exit 2, one line naming ``parts``, nothing written, within 2 s."""
    before = sorted(p.name for p in workdir.iterdir())
    started = time.perf_counter()
    code = main(argv)
    seconds = time.perf_counter() - started
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and err.startswith(f"wheelhop {argv[0]}: error: "), err
    assert all(part in err for part in parts), (parts, err)
    assert sorted(p.name for p in workdir.iterdir()) == before
    assert seconds < within, seconds
    return err


def test_every_command_is_walked() -> None:
    assert set(REQUIRED) == set(COMMANDS)


@pytest.mark.parametrize("name", list(COMMANDS))
def test_every_command_refuses_each_size_of_its_budget(name: str, workdir: Path, capsys: pytest.CaptureFixture[str],
                                                        monkeypatch: pytest.MonkeyPatch) -> None:  # fmt: skip
    """Walk every command: measure its case's budget as the CLI does, then lower each entry's limit
    below the size measured; the command must refuse it in one line that names how the size was
    given and the way round, before any work."""
    from wheelhop.analysis.cli import limits
    from wheelhop.analysis.cli.cases import budget
    from wheelhop.analysis.cli.flags import merge
    from wheelhop.analysis.cli.main import build_parser

    argv = [name, *REQUIRED[name]]
    args = build_parser(argv).parse_args(argv)
    sizes = budget(args, merge(args))
    assert MEASURED[_kind(name)] <= {s.entry for s in sizes}, sizes
    for size in sizes:
        with monkeypatch.context() as m:
            limit = limits.Limit(size.value - 1, "a test's limit", "the way round")
            m.setitem(limits.LIMITS, size.entry, limit)
            first = next(s for s in sizes if s.entry == size.entry and not s.value <= limit.limit)  # sizes of one entry: the first over it
            named = f"{first.source} = {first.value!r}: is above {limit.limit:g}"
            _refused(argv, workdir, capsys, named, first.way_round or "the way round", "--no-limits")


@pytest.mark.parametrize("name", list(COMMANDS))
def test_an_oversized_case_is_refused_up_front(name: str, workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """An oversized value of each entry its case kind measures (drive-by --set L=1e6 and
    duration=1e9 took minutes and gigabytes; bridge --set duration=5000 ran past 90 s)."""
    for assignment in OVERSIZED[_kind(name)]:
        _refused([name, *REQUIRED[name], "--set", assignment], workdir, capsys, f"--set {assignment.partition('=')[0]}", "--no-limits")


@pytest.mark.parametrize("argv,source", [
    (["drive-by", "--set", "L=1e6"], "the crossing time (--set L) / dt"),
    (["drive-by", "--set", "duration=1e9"], "--set duration / dt"),
    (["bridge", "--set", "duration=5000"], "--set duration / dt"),
    (["bridge", "--road", "iso8608", "--set", "duration=2000", "--set", "dt=0.01"], "the deck's road"),
    (["drive-by", "--set", "after=2000", "--set", "dt=0.01"], "the rough road"),
    (["simulate", "--road", "iso8608", "--tmax", "3000", "--dt", "0.1"], "--road iso8608"),
    (["random-road", "--duration", "3000", "--set", "dt=0.1"], "--duration x speed / dx"),
    (["convergence", "--max-modes", "100"], "--max-modes"),
    (["bode", "--points", "10000000"], "--points"),
    (["statics", "--set", "V=200"], "--set V"),
    (["random-road", "--runs", "5000"], "--runs"),
    (["sweep", "--vary", "speed=5:30:0.01", "--out", "s.csv"], "--vary (the grid's runs)"),
    (["sweep", "--vary", "speed=5,10", "--samples", "100000", "--out", "s.csv"], "--samples"),
    (["liftoff-map", "--range", "0.01:0.2:0.001"], "--speeds x --range"),
    (["bridge", "--speeds", "5:300:0.1"], "--speeds"),
], ids=lambda v: " ".join(v) if isinstance(v, list) else None)  # fmt: skip
def test_each_budget_entry_is_refused_with_its_source(argv: list[str], source: str, workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _refused(argv, workdir, capsys, source, "--no-limits")


def _value_options(name: str) -> list[str]:
    """The options of a command that take a value, as typed (the last spelling)."""
    import argparse

    from wheelhop.analysis.cli.main import command_parser

    return [a.option_strings[-1] for a in command_parser(name)._actions if a.option_strings and a.nargs != 0 and a.help != argparse.SUPPRESS]


@pytest.mark.parametrize("name", [n for n in COMMANDS if "--workers" in _value_options(n)])
def test_workers_above_the_cores_are_refused(name: str, workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _refused([name, *REQUIRED[name], "--workers", "100000"], workdir, capsys, "--workers = 100000", "cores", "--no-limits")


#: Options whose value is any new file name (a control character is a valid one): given a path
#: under a plain file instead.
NEW_PATHS = {"--out", "--save", "--plot"}


@pytest.mark.parametrize("name", list(COMMANDS))
def test_every_bad_option_value_is_named_as_typed_and_printably(name: str, workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Walk every option of every command that takes a value: a value holding a control character,
    and one starting with a minus sign, are refused naming the option as typed, the value escaped,
    never "expected one argument"."""
    for flag in _value_options(name):
        for bad in ["afile/\x01x.png"] if flag in NEW_PATHS else ["\x01bad", "-1:x"]:
            argv = [name, *REQUIRED[name]]
            if flag in argv:
                argv[argv.index(flag) + 1] = bad
            else:
                argv += [flag, bad]
            within = 15.0 if flag == "--scheduler" else 2.0  # Dask tries to reach the address
            err = _refused(argv, workdir, capsys, flag if flag not in NEW_PATHS else "afile", within=within)
            assert "\x01" not in err and "expected one argument" not in err, err
            if "\x01" in bad:
                assert "\\x01" in err, err


@pytest.mark.parametrize("name", list(COMMANDS))
def test_options_before_the_command_say_that_options_follow_it(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--set", "m1=abc", name]) == 2
    err = capsys.readouterr().err
    assert err.strip().splitlines() == [f"wheelhop: error: --set is an option of a command: options follow the command (wheelhop {name} --set ...)"]


@pytest.mark.parametrize("argv,content", [
    (["statics", "--params", "nul.toml"], "m1 = 1\x00\n"),
    (["bridge", "--vehicles", "nul.toml"], '[[vehicles]]\nkind = "mass\x00"\n'),
    (["iri", "nul.toml"], "distance_m,height_m\n0,0\x00\n"),
    (["simulate", "--road", "csv", "--profile", "nul.toml"], "distance_m,height_m\n0,0\x00\n"),
], ids=["params", "vehicles", "iri profile", "road profile"])  # fmt: skip
def test_a_file_holding_a_nul_byte_is_named_printably(argv: list[str], content: str, workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (workdir / "nul.toml").write_text(content)
    err = _refused(argv, workdir, capsys, "nul.toml")
    assert "\x00" not in err


@pytest.mark.parametrize("name", list(COMMANDS))
@pytest.mark.parametrize("content", ["", "# only a comment\n\n"], ids=["empty", "comments only"])
def test_a_settings_file_without_settings_is_refused(name: str, content: str, workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Every command: an empty --params file would run the defaults silently."""
    (workdir / "empty.toml").write_text(content)
    _refused([name, *REQUIRED[name], "--params", "empty.toml"], workdir, capsys, "--params = 'empty.toml': holds no settings")
    if "--vehicles" in _value_options(name):
        _refused([name, "--vehicles", "empty.toml"], workdir, capsys, "--vehicles = 'empty.toml': holds no settings")


@pytest.mark.parametrize("argv,message", [
    (["sweep", "--vary", "speed=5,10", "--scheduler", "tcp://localhost:1", "--workers", "2", "--out", "s.csv"], "--workers = 2: applies to local runs"),
    (["liftoff-map", "--scheduler", "tcp://localhost:1", "--workers", "2"], "--workers = 2: applies to local runs"),
    (["sweep", "--vary", "speed=5,10", "--design-seed", "3", "--out", "s.csv"], "--design-seed = 3: applies to a random design"),
    (["bridge", "--workers", "2"], "--workers = 2: applies to --speeds only"),
    (["bridge", "--vehicles", "extra.toml"], "vehicles[0] wheels: is not a field"),
    (["bridge", "--params", "wheels.toml"], "wheels.toml: wheels: is not a section"),
    (["statics", "--params", "wheels.toml"], "wheels.toml: wheels = 4: unknown top-level field"),
    (["simulate", "--road", "csv", "--profile", "one.csv"], "the header must be 'distance_m,height_m'"),
], ids=lambda v: " ".join(v) if isinstance(v, list) else None)  # fmt: skip
def test_settings_that_would_be_ignored_are_refused(argv: list[str], message: str, workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (workdir / "extra.toml").write_text('[[vehicles]]\nkind = "mass"\nwheels = 4\n')
    (workdir / "wheels.toml").write_text("wheels = 4\n")
    (workdir / "one.csv").write_text("distance_m\n0\n1\n2\n3\n")
    _refused(argv, workdir, capsys, message)


def test_a_resumed_sweep_says_what_the_file_held(workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["sweep", "--vary", "k2=40000,30000", "--modes", "0", "--tmax", "0.2", "--workers", "1", "--out", "s.csv"]
    main(args)
    assert "2 new runs written to s.csv (2 failed); it holds 2 runs, 0 of them from earlier invocations" in capsys.readouterr().out
    main(args)
    assert "0 new runs written to s.csv (0 failed); it holds 2 runs, 2 of them from earlier invocations" in capsys.readouterr().out


def _interrupted_in_native_call(cmd: list[str], signum: int, cpu: float, cwd: Path) -> None:
    """Run ``cmd``, send ``signum`` once it has used ``cpu`` seconds of CPU (inside the long native
    call), and check that it ended within 1.5 s, with exit 128 + signum, one line, no process left."""
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, cwd=cwd)

    def cpu_seconds() -> float:
        fields = Path(f"/proc/{proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    assert _wait_for(lambda: cpu_seconds() > cpu, 120.0)
    family = [pid for pid, _ in _descendants(proc.pid)]
    sent = time.perf_counter()
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert time.perf_counter() - sent < 1.5
    assert proc.returncode == 128 + signum and err.strip().splitlines() == [f"wheelhop {cmd[len(WHEELHOP)]}: interrupted"]
    assert _wait_for(lambda: not any(_alive(pid) for pid in family), 10.0)


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_long_native_call_is_interrupted_at_once(tmp_path: Path, signum: int) -> None:
    """CasADi's spline over 4e5 road samples takes about a minute and never looks at signals: the
    signal, 4 s in (past the imports and the file: in the spline), must end the process at once,
    with exit 130 (SIGINT) or 143 (SIGTERM) and no process left."""
    profile = tmp_path / "long.csv"
    samples = np.column_stack([0.05 * np.arange(400_000), np.zeros(400_000)])
    np.savetxt(profile, samples, delimiter=",", header="distance_m,height_m", comments="", fmt="%.2f")
    cmd = [*WHEELHOP, "simulate", "--road", "csv", "--profile", str(profile), "--no-limits", "--modes", "0", "--tmax", "1"]
    _interrupted_in_native_call(cmd, signum, 4.0, tmp_path)


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_large_function_build_is_interrupted_at_once(tmp_path: Path, signum: int) -> None:
    """A crossing with 250 span modes: the Jacobian of its right-hand side is one native CasADi call
    of about 20 s CPU (from about 2 s in, measured) that never looks at signals. The signal, sent
    4 s in, must end the process at once, with nothing written."""
    cmd = [*WHEELHOP, "bridge", "--modes", "250", "--no-limits", "--vehicle", "truck-3", "--plot", "b.png", "--json"]
    _interrupted_in_native_call(cmd, signum, 4.0, tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_a_killed_compile_leaves_no_compiler(tmp_path: Path) -> None:
    """SIGKILL gives wheelhop no chance to clean up: the compiler's supervisor kills it (and cc1,
    as, ld) once wheelhop is gone; the build folder left is removed by the next compile."""
    cache = tmp_path / "cache"
    env = dict(os.environ, WHEELHOP_CACHE=str(cache))
    proc = subprocess.Popen([*WHEELHOP, "simulate", "--compiled", "--modes", "3", "--tmax", "0.5"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, env=env)  # fmt: skip
    compilers = ("gcc", "cc", "cc1", "as", "collect2", "ld")
    assert _wait_for(lambda: any(comm in compilers for _, comm in _descendants(proc.pid)))
    family = [pid for pid, _ in _descendants(proc.pid)]
    proc.kill()
    proc.wait()
    assert _wait_for(lambda: not any(_alive(pid) for pid in family), 10.0)


def test_a_case_files_rough_deck_is_measured_before_it_is_built(workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A bridge file's random road over a span made 10 km long by --set: refused at once (each
    --set used to rebuild the road, a 200k-sample spline, before any check)."""
    (workdir / "iso.toml").write_text('[span]\nL = 30\n[road]\nname = "iso8608"\nroad_class = "C"\n')
    _refused(["bridge", "--params", "iso.toml", "--set", "L=1e4"], workdir, capsys, "the deck's road", "road samples", "--no-limits")


@pytest.mark.parametrize("name", list(COMMANDS))
def test_every_command_stops_cleanly_on_ctrl_c(name: str, workdir: Path) -> None:
    """Walk every command: Ctrl-C once it is past its imports (1.5 s of CPU) either finds it done
    (exit 0) or ends it with exit 130 and the one line "interrupted": never a traceback (preview's
    imports, before the handlers, gave one), nor what native code prints as it unwinds ("rhsQ
    failed: KeyboardInterrupt"), and no process left behind."""
    argv = [*WHEELHOP, name, *REQUIRED[name], "--no-limits"]
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, cwd=workdir)

    _wait_for(lambda: proc.poll() is not None or _cpu_seconds(proc.pid) > 1.5, 60.0)
    family = [pid for pid, _ in _descendants(proc.pid)]
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    warned = all(line.startswith(f"wheelhop {name}: warning: ") for line in lines[:-1])  # what it said before the interrupt
    interrupted = proc.returncode == 130 and lines[-1:] == [f"wheelhop {name}: interrupted"] and warned
    # Done, interrupted, or (-SIGINT) signalled as the interpreter exits after it was done (Python restores the
    # default handler then: a shell reports it as 130 too).
    assert proc.returncode in (0, -signal.SIGINT) or interrupted, (proc.returncode, err)
    assert _wait_for(lambda: not any(_alive(pid) for pid in family), 10.0)


@pytest.mark.parametrize("name", list(COMMANDS))
def test_every_command_refuses_an_empty_value(name: str, workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """An empty value (``--plot ''``) read as the option not given, and was ignored: refused."""
    _refused([name, *REQUIRED[name], "--plot", ""], workdir, capsys, "--plot = '': must not be empty")


@pytest.mark.parametrize("name", list(COMMANDS))
def test_magnitudes_that_break_the_arithmetic_fail_in_one_line(name: str, workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A mass of 1e-320 kg passes the fields' rules (> 0, finite) and makes the arithmetic
    non-finite (numpy raised LinAlgError, with a traceback): a failed computation in one line, or
    a refusal, never a traceback or a warning over several lines."""
    before = sorted(p.name for p in workdir.iterdir())
    code = main([name, *REQUIRED[name], "--set", "m1=1e-320"])
    err = capsys.readouterr().err
    assert code in (0, 1, 2) and "Traceback" not in err, err
    assert all(line.startswith(f"wheelhop {name}: ") for line in err.strip().splitlines()), err
    if code == 2:  # refused: nothing written (a failed sweep records its failed rows, to be retried)
        assert sorted(p.name for p in workdir.iterdir()) == before


def _cpu_seconds(pid: int) -> float:
    """The CPU time a process has used [s] (inf once it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except FileNotFoundError:
        return math.inf
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@pytest.mark.parametrize("delay", [0.15, 0.5])
def test_ctrl_c_while_the_command_imports_is_an_interrupt(delay: float, workdir: Path) -> None:
    """Ctrl-C in the first second (the parser and the command's modules importing): exit 130 and
    one line, not a KeyboardInterrupt traceback."""
    proc = subprocess.Popen([*WHEELHOP, "preview"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, cwd=workdir)
    # After ``delay`` s of the process's own CPU time (the interpreter starts in a few hundredths;
    # preview's imports take over a second), whatever the machine's load.
    _wait_for(lambda: proc.poll() is not None or _cpu_seconds(proc.pid) > delay, 60.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    # 130, or ended by SIGINT itself (-2: a shell reports 130 too) where the signal met the interpreter
    # as it finished unwinding; either way the one line, no traceback.
    assert proc.returncode in (130, -signal.SIGINT) and err.strip().splitlines() in (["wheelhop preview: interrupted"], ["wheelhop: interrupted"]), (
        err
    )
