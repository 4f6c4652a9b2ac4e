"""Many beam modes (issue: stiff beams): run and compile times of IDAS, of the default path (Auto:
CVODES's Adams method here), of the exponential integrator (ETDRK4, not compiled), of the compiled
RK4 and of the compiled generalised-alpha step, for
N = 5, 10, 20, 50 on the paper's case (unilateral), with each path's distance from IDAS.

Targets: the default path <= 1 s at N = 20 and <= 3 s at N = 50; the compiled RK4 <= 1 s at N = 20.

Each compiled path is built in a fresh cache folder, in a child process with a time limit, so the
compile time is measured and a compile that would run away is reported as such.

Run: ``python bench/bench_modes.py [--modes 5 10 20 50]``; the figures go to ``bench/results/bench_modes.json``
(IDAS alone takes 20-50 s at N = 50).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

from common import Results, machine

PROBE = """
import json, sys, time, tracemalloc
from wheelhop.model import IDAS, Auto, CompiledRK4, Exponential, GeneralisedAlpha, Structure, simulate
N, path = int(sys.argv[1]), sys.argv[2]
solver = {"idas": IDAS(), "auto": Auto(), "rk4": CompiledRK4(), "alpha": GeneralisedAlpha(), "exp": Exponential()}[path]
t = time.perf_counter(); first = simulate(structure=Structure(N=N), solver=solver); build = time.perf_counter() - t
runs, cpus = [], []
for _ in range(3 if N <= 20 else 1):
    t, c = time.perf_counter(), time.process_time(); r = simulate(structure=Structure(N=N), solver=solver)
    runs.append(time.perf_counter() - t); cpus.append(time.process_time() - c)
print(json.dumps({"first": build, "run": sorted(runs)[len(runs) // 2], "cpu": sorted(cpus)[len(cpus) // 2], "acc": r.acc_rms, "Q": r.Q_rms, "t_lc": r.t_lc,
                  "lift_offs": r.lift_offs}))
"""


def probe(N: int, path: str, timeout: float) -> dict:
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, WHEELHOP_CACHE=cache)
        try:
            out = subprocess.run([sys.executable, "-c", PROBE, str(N), path], capture_output=True, text=True, env=env, timeout=timeout)
        except subprocess.TimeoutExpired:
            return {"error": f"more than {timeout:g} s"}
    if out.returncode:
        return {"error": out.stderr.strip().splitlines()[-1][:120]}
    return json.loads(out.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modes", type=int, nargs="+", default=[5, 10, 20, 50], help="the mode counts N")
    args = parser.parse_args()
    print(machine())
    results = Results("bench_modes")
    print(f"{'N':>3} {'path':>6} {'run s':>8} {'compile s':>10} {'acc rel':>9} {'Q rel':>9} {'T_LC ms':>8} lift-offs")
    for N in args.modes:
        ref = probe(N, "idas", 600)
        results.time(f"N = {N}, idas, run", ref["cpu"], ref["run"], lift_offs=ref["lift_offs"])
        print(f"{N:3d} {'idas':>6} {ref['run']:8.3f} {'-':>10} {'-':>9} {'-':>9} {'-':>8} {ref['lift_offs']}", flush=True)
        for path in ("auto", "exp", "rk4", "alpha"):
            got = probe(N, path, 300)
            if "error" in got:
                print(f"{N:3d} {path:>6}  {got['error']}", flush=True)
                results.add(f"N = {N}, {path}", {"error": got["error"]})
                continue
            compile_s = got["first"] - got["run"]
            target = "<= 3 s" if (N, path) == (50, "auto") else "<= 1 s" if (N, path) in ((20, "auto"), (20, "rk4")) else None
            results.time(f"N = {N}, {path}, run", got["cpu"], got["run"], target, compile_s=compile_s, acc_rel=got["acc"] / ref["acc"] - 1,
                         Q_rel=got["Q"] / ref["Q"] - 1, t_lc_diff_ms=1e3 * (got["t_lc"] - ref["t_lc"]), lift_offs=got["lift_offs"])  # fmt: skip
            print(f"{N:3d} {path:>6} {got['run']:8.3f} {compile_s:10.1f} {got['acc'] / ref['acc'] - 1:+9.1e} {got['Q'] / ref['Q'] - 1:+9.1e} "
                  f"{1e3 * (got['t_lc'] - ref['t_lc']):+8.2f} {got['lift_offs']}", flush=True)  # fmt: skip
    results.write()


if __name__ == "__main__":
    main()
