"""A road, a solver, a bridge vehicle kind and a controller defined outside the package
(tests/plugin/wheelhop_testplugin.py) run through the library, a sweep and the CLI as the built-in
ones do. The plugin is installed as a user's package would be: a folder on the path with its
``.dist-info`` declaring the entry point ``wheelhop.plugins``. Everything runs in child processes,
so the registries of the test process stay as the package made them."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

PLUGIN = Path(__file__).with_name("plugin") / "wheelhop_testplugin.py"


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder holding the plugin module and its distribution's metadata with the entry point."""
    folder = tmp_path_factory.mktemp("site")
    (folder / PLUGIN.name).write_text(PLUGIN.read_text(encoding="utf-8"), encoding="utf-8")
    info = folder / "wheelhop_testplugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: wheelhop-testplugin\nVersion: 0.1\n", encoding="utf-8")
    (info / "entry_points.txt").write_text("[wheelhop.plugins]\ntest = wheelhop_testplugin\n", encoding="utf-8")
    return folder


def _env(site: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")]), "MPLBACKEND": "Agg"}


def _cli(site: Path, cwd: Path, *args: str) -> dict:
    proc = subprocess.run([sys.executable, "-m", "wheelhop.analysis.cli", *args, "--json"], cwd=cwd, env=_env(site),
                          capture_output=True, text=True, timeout=300)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_the_library_takes_them_as_built_ins(site: Path, tmp_path: Path) -> None:
    """Imported by the user, each runs through the library: the triangle's road input is its
    closed form, the looser IDAS agrees with IDAS to its tolerances, the heavy force equals a
    built-in moving force of the same 300 kN, the constant controller's force is constant; a sweep
    on two workers (fresh processes) takes the plugin's road and solver."""
    script = textwrap.dedent(
        """
        import json, numpy as np
        import wheelhop_testplugin as plugin
        from wheelhop.analysis.studies.parallel import RunSetup
        from wheelhop.analysis.studies.config import Config
        from wheelhop.analysis.studies.roads import RoadSpec
        from wheelhop.analysis.studies.sweep import parse_axis, plan_sweep, sweep
        from wheelhop.analysis.studies.preview import preview_study
        from wheelhop.model import IDAS, MovingForce, Passage, Scenario, Structure, Traffic, simulate, simulate_crossing
        from wheelhop.model.solvers.base import SOLVERS
        from wheelhop.ocp.case import ControlCase

        out = {}
        scenario = RoadSpec("triangle", height=0.05, length=1.0, start=2.0).scenario(Scenario(tmax=1.0))
        loose = simulate(None, scenario, structure=Structure(N=1), solver=SOLVERS.get("loose-idas")())
        tight = simulate(None, scenario, structure=Structure(N=1), solver=IDAS())
        xi = scenario.V * loose.t
        u = (xi - 2.0) / 1.0
        closed = -np.where((u > 0) & (u < 1), 0.05 * (1 - np.abs(2 * u - 1)), 0.0)
        out["road"] = float(np.max(np.abs(loose.rC - closed)))
        out["method"] = loose.method
        out["acc_rel"] = abs(loose.acc_rms - tight.acc_rms) / tight.acc_rms
        runs = [simulate_crossing(traffic=Traffic(passages=(Passage(vehicle=v),), dt=1e-3)) for v in (plugin.HeavyForce(), MovingForce(P=300e3))]
        out["daf"] = [r.amplification for r in runs]
        case = ControlCase.build(Config().params, Scenario(tmax=1.0), Structure(N=0))
        rows, results = preview_study(case, ["constant-force"], show_progress=False)
        out["u"] = [float(np.min(results["constant-force"].u)), float(np.max(results["constant-force"].u))]
        plan = plan_sweep(RunSetup(Config().with_values(tmax=0.6, N=0), RoadSpec("triangle", height=0.05, length=1.0),
                          "unilateral", SOLVERS.get("loose-idas")()), [parse_axis("V=4:5:1", False)], out="sweep.csv", workers=2)
        out["sweep"] = [row["status"] for row in sweep(plan, show_progress=False)]
        print(json.dumps(out))
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=_env(site), capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["road"] < 1e-12 and out["method"] == "loose-idas"
    assert 0 < out["acc_rel"] < 1e-3  # a different solver, agreeing to its looser tolerances
    assert out["daf"][0] == pytest.approx(out["daf"][1], rel=1e-12)
    assert out["u"] == [250.0, 250.0]
    assert out["sweep"] == ["ok", "ok"]


def test_the_cli_simulates_on_the_plugins_road_with_its_solver(site: Path, tmp_path: Path) -> None:
    """Installed (the entry point), the plugin's road and solver are choices of ``simulate``, and
    the run reports them."""
    run = _cli(
        site, tmp_path, "simulate", "--road", "triangle", "--height", "0.05", "--length", "1", "--method", "loose-idas", "--modes", "1", "--tmax", "1"
    )
    assert run["solver"]["name"] == "loose-idas" and run["road"]["road"] == "triangle"


def test_the_cli_runs_the_plugins_vehicle_over_a_bridge(site: Path, tmp_path: Path) -> None:
    bridge = _cli(site, tmp_path, "bridge", "--vehicle", "heavy-force", "--modes", "3")
    assert bridge["vehicles"][0]["kind"] == "heavy-force"


def test_the_cli_compares_the_plugins_controller(site: Path, tmp_path: Path) -> None:
    preview = _cli(site, tmp_path, "preview", "--controller", "constant-force", "--modes", "0", "--set", "tmax=1")
    assert [row["controller"] for row in preview["controllers"]] == ["constant-force"]
    assert preview["controllers"][0]["u_max"] == pytest.approx(250.0)


def test_a_cli_sweep_takes_the_plugins_road_and_solver(site: Path, tmp_path: Path) -> None:
    """The sweep's workers are fresh processes: the road and the solver reach them too."""
    args = ["sweep", "--road", "triangle", "--height", "0.05", "--length", "1", "--method", "loose-idas", "--vary", "V=4:5:1", "--set", "tmax=0.6",
            "--modes", "0", "--out", "s.csv", "--workers", "2"]  # fmt: skip
    proc = subprocess.run(
        [sys.executable, "-m", "wheelhop.analysis.cli", *args], cwd=tmp_path, env=_env(site), capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    with open(tmp_path / "s.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [row["status"] for row in rows] == ["ok", "ok"]


def test_a_registration_for_a_block_leaves_the_registry_as_it_was() -> None:
    """``Registry.temporarily`` registers for a ``with`` block (over a name, too) and restores the
    names, the items and their order after it, also when the block raises; ``remove`` unregisters."""
    from wheelhop.model.errors import ParameterError
    from wheelhop.model.registry import Registry

    reg: Registry[object] = Registry("thing", "thing")
    first, second, other = object(), object(), object()
    reg.add("a", first)
    reg.add("b", second)
    with reg.temporarily("c", other) as item:
        assert item is other and reg.items() == (("a", first), ("b", second), ("c", other))
    assert reg.items() == (("a", first), ("b", second))
    with pytest.raises(RuntimeError), reg.temporarily("a", other):
        assert reg["a"] is other and reg.names() == ("a", "b")
        raise RuntimeError
    assert reg.items() == (("a", first), ("b", second))
    assert reg.remove("a") is first and reg.items() == (("b", second),)
    with pytest.raises(ParameterError, match="thing = 'a': must be one of b"):
        reg.remove("a")
