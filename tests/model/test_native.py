"""The one mechanism for long native calls (wheelhop.model.native): every call site that can run
long is routed through :func:`interruptible` (or, for a child process, :func:`bound_to_parent`),
which this test checks by walking the package's source; and the mechanism itself does what it says."""

from __future__ import annotations

import ast
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from wheelhop.model.errors import ParameterError
from wheelhop.model.native import NATIVE_THREAD, abandoned_native_calls, bound_to_parent, interruptible

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ("model", "ocp", "analysis")

#: CasADi calls that can run long on the package's graphs (their cost grows with the modes, the
#: vehicles, the horizon or the samples) and never look at signals: the constructions of solvers
#: and splines (which build derivatives), derivatives of expressions and Functions, code generation.
LONG = {"nlpsol", "integrator", "conic", "qpsol", "rootfinder", "interpolant", "jacobian", "hessian", "jtimes", "generate", "expand"}
#: Those of them that are methods too (of a Function, a CodeGenerator, an expression).
METHODS = {"jacobian", "hessian", "generate", "expand"}
#: Ways of starting a child process.
CHILDREN = {"Popen", "run", "call", "check_call", "check_output"}

#: Sites that are small by construction (file, enclosing function, call) and why; or not yet routed,
#: and why. Each must still exist (a stale entry fails).
EXEMPT = {
    ("model/physics/profile.py", "function", "jacobian"): "the slope of a road's height: one variable",
    ("model/physics/profile.py", "symbolic_road_input", "jacobian"): "the slope of a road's height: one variable",
    ("model/physics/crossing.py", "__init__", "jacobian"): "the slope of the deck's road: one variable",
}


def _sites() -> list[tuple[str, str, str, bool]]:
    """(file, enclosing function, call, routed) for every reference to a long call in the package."""
    found = []
    for folder in PACKAGE:
        for path in sorted((ROOT / folder).rglob("*.py")):
            tree = ast.parse(path.read_text())
            parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}
            for node in ast.walk(tree):
                name = _long_name(node, parents)
                if name:
                    found.append((str(path.relative_to(ROOT)), _enclosing(node, parents), name, _routed(node, parents)))
    return found


def _long_name(node: ast.AST, parents: dict[ast.AST, ast.AST]) -> str | None:
    """The long call ``node`` names: ``ca.X`` for X in :data:`LONG`, a method of them called or
    handed over (``fn.jacobian()``, ``interruptible(gen.generate, ...)``), a child started."""
    if not isinstance(node, ast.Attribute):
        return None
    module = node.value.id if isinstance(node.value, ast.Name) else None
    parent = parents.get(node)
    used = isinstance(parent, ast.Call) and (parent.func is node or node in parent.args)
    if node.attr in LONG and (module == "ca" or (used and node.attr in METHODS)):
        return node.attr
    if node.attr in CHILDREN and module == "subprocess" and used:
        return node.attr
    return None


def _enclosing(node: ast.AST, parents: dict[ast.AST, ast.AST]) -> str:
    while node in parents:
        node = parents[node]
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            return node.name
    return "<module>"


def _is_call_of(node: ast.AST, name: str) -> bool:
    return isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == name


def _routed(node: ast.AST, parents: dict[ast.AST, ast.AST]) -> bool:
    """Passed to interruptible (as the callable, or inside a lambda that is), or a child process
    whose command is bound_to_parent(...)."""
    call = parents.get(node)
    if isinstance(call, ast.Call) and call.func is node and isinstance(node, ast.Attribute) and node.attr in CHILDREN:
        return bool(call.args) and _is_call_of(call.args[0], "bound_to_parent")
    if _is_call_of(call, "interruptible") and call.args and call.args[0] is node:  # type: ignore[union-attr]
        return True
    while node in parents:
        child, node = node, parents[node]
        if isinstance(child, ast.Lambda) and _is_call_of(node, "interruptible") and node.args and node.args[0] is child:  # type: ignore[attr-defined]
            return True
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            return False
    return False


def test_the_walk_finds_the_long_calls() -> None:
    """The walk sees the calls it must see (a walk that finds nothing would pass everything)."""
    names = {(path, name) for path, _, name, _ in _sites()}
    for expected in [("model/solvers/idas.py", "integrator"), ("ocp/optimal/optimal_control.py", "nlpsol"),
                     ("model/physics/profile.py", "interpolant"), ("model/solvers/crossing.py", "jacobian"),
                     ("model/solvers/compiler.py", "Popen"), ("ocp/structured/qp.py", "conic")]:  # fmt: skip
        assert expected in names


def test_every_long_native_call_is_interruptible() -> None:
    sites = _sites()
    bypassing = [f"{path}: {function}: {name}" for path, function, name, routed in sites if not routed and (path, function, name) not in EXEMPT]
    assert not bypassing, "route these through wheelhop.model.native.interruptible (or bound_to_parent for a child):\n" + "\n".join(bypassing)
    present = {(path, function, name) for path, function, name, routed in sites if not routed}
    assert not set(EXEMPT) - present, f"stale exemptions: {set(EXEMPT) - present}"


def test_the_lint_catches_a_call_that_bypasses_it(tmp_path: Path) -> None:
    source = textwrap.dedent("""
        def fine(x, y):
            a = interruptible(ca.jacobian, x, y)
            b = interruptible(lambda: ca.Function("f", [y], [ca.hessian(x, y)[0]]))
            return subprocess.Popen(bound_to_parent(["gcc"]))
        def bypass(x, y):
            return ca.jacobian(x, y), subprocess.run(["gcc"]), interruptible(ca.Function, ca.nlpsol("s", "ipopt", {}))
    """)
    tree = ast.parse(source)
    parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}
    verdicts = sorted((_enclosing(n, parents), _long_name(n, parents), _routed(n, parents)) for n in ast.walk(tree) if _long_name(n, parents))
    assert verdicts == [("bypass", "jacobian", False), ("bypass", "nlpsol", False), ("bypass", "run", False),
                        ("fine", "Popen", True), ("fine", "hessian", True), ("fine", "jacobian", True)]  # fmt: skip


def test_interruptible_returns_the_value_and_raises_the_error_in_the_caller() -> None:
    x = ca.SX.sym("x", 3)
    J = interruptible(ca.jacobian, ca.sin(x) * x[0], x)
    reference = ca.Function("J", [x], [ca.jacobian(ca.sin(x) * x[0], x)])
    point = np.array([0.3, -1.2, 2.0])
    np.testing.assert_array_equal(np.array(ca.Function("J", [x], [J])(point)), np.array(reference(point)))
    assert interruptible(lambda a, b=0: a + b, 1, b=2) == 3
    with pytest.raises(RuntimeError, match="no-such-solver"):
        interruptible(ca.nlpsol, "s", "no-such-solver", {"x": x, "f": ca.sumsqr(x)})
    assert not abandoned_native_calls()


def test_interruptible_runs_in_place_outside_the_main_thread() -> None:
    seen = []
    worker = threading.Thread(target=lambda: seen.append(interruptible(lambda: threading.current_thread().name)), name="elsewhere")
    worker.start()
    worker.join()
    assert seen == ["elsewhere"]
    assert interruptible(lambda: threading.current_thread().name) == NATIVE_THREAD


def test_interruptible_checks_its_callable() -> None:
    with pytest.raises(ParameterError, match="call"):
        interruptible("not a callable")  # type: ignore[arg-type]


def test_bound_to_parent_passes_the_exit_code_and_the_streams_on() -> None:
    done = subprocess.run(bound_to_parent(["sh", "-c", "echo out; echo err >&2; exit 3"]), capture_output=True, text=True)
    assert (done.returncode, done.stdout, done.stderr) == (3, "out\n", "err\n")
    killed = subprocess.run(bound_to_parent(["sh", "-c", "kill -9 $$"]), capture_output=True, text=True)
    assert killed.returncode == 128 + signal.SIGKILL


def _alive(pid: int) -> bool:
    state = subprocess.run(["ps", "-o", "stat=", "-p", str(pid)], capture_output=True, text=True).stdout.strip()
    return bool(state) and not state.startswith("Z")


def test_a_bound_child_and_what_it_started_die_with_a_killed_parent(tmp_path: Path) -> None:
    """SIGKILL leaves the parent no chance to clean up: the supervisor sees it gone and kills its group."""
    pids = tmp_path / "pids"
    parent = textwrap.dedent(f"""
        import subprocess, sys, time
        from wheelhop.model.native import bound_to_parent
        subprocess.Popen(bound_to_parent(["sh", "-c", "sleep 60 & echo $$ $! > {pids}; wait"]), start_new_session=True)
        time.sleep(60)
    """)
    proc = subprocess.Popen([sys.executable, "-c", parent])
    deadline = time.time() + 30
    while not (pids.exists() and len(pids.read_text().split()) == 2) and time.time() < deadline:
        time.sleep(0.01)
    children = [int(p) for p in pids.read_text().split()]
    assert all(_alive(pid) for pid in children)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 10
    while any(_alive(pid) for pid in children) and time.time() < deadline:
        time.sleep(0.01)
    assert not any(_alive(pid) for pid in children)
