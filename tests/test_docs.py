"""The examples in the docstrings and in the README run as written.

Docstring examples (``>>>``) run as doctests, module by module. The README's ``python`` blocks run
in a fresh folder: a block written as a doctest (``>>>``) is checked against its printed output,
any other block is executed top to bottom, each README section's blocks in one namespace. The user
guide's examples (``docs/guide/*.rst``) are doctests run by the docs build
(``sphinx-build -W -b doctest docs docs/_build/doctest``).
"""

from __future__ import annotations

import doctest
import importlib
import os
import re
from pathlib import Path

import pytest
from test_architecture import MODULES

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def _docstring_modules() -> list[str]:
    return [name for name, path in MODULES.items() if ">>>" in path.read_text(encoding="utf-8")]


@pytest.mark.parametrize("name", _docstring_modules())
def test_docstring_examples(name: str) -> None:
    module = importlib.import_module(name)
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    tests = [t for t in doctest.DocTestFinder().find(module, name) if t.examples]
    assert tests, f"{name} mentions >>> but doctest finds no example in it"
    for test in tests:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {name} failed (output above)"


def readme_blocks() -> list[tuple[str, int, str]]:
    """(section, line, code) of each ``python`` block of the README."""
    blocks, section = [], ""
    lines = README.read_text(encoding="utf-8").splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("#"):
            section = lines[i].lstrip("#").strip()
        if lines[i].strip() == "```python":
            start = i + 1
            i += 1
            while lines[i].strip() != "```":
                i += 1
            blocks.append((section, start + 1, "\n".join(lines[start:i])))
        i += 1
    return blocks


def _sections() -> dict[str, list[tuple[int, str]]]:
    grouped: dict[str, list[tuple[int, str]]] = {}
    for section, line, code in readme_blocks():
        grouped.setdefault(section, []).append((line, code))
    return grouped


@pytest.mark.slow  # the README's examples run end to end (a simulation), with the other end-to-end checks
@pytest.mark.parametrize("section", list(_sections()))
def test_readme_examples(section: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict[str, object] = {"__name__": "readme"}
    for line, code in _sections()[section]:
        if code.lstrip().startswith(">>>"):
            parser = doctest.DocTestParser()
            test = parser.get_doctest(code, namespace, f"README.md:{line}", str(README), line)
            runner = doctest.DocTestRunner(optionflags=FLAGS)
            runner.run(test)
            assert runner.summarize(verbose=False).failed == 0, f"the example at README.md:{line} failed (output above)"
        else:
            exec(compile(code, f"README.md:{line}", "exec"), namespace)  # noqa: S102 - the README's own example


def test_readme_blocks_are_found() -> None:
    """The extraction itself: every ```python fence of the README is a block."""
    text = README.read_text(encoding="utf-8")
    assert len(readme_blocks()) == len(re.findall(r"^```python$", text, flags=re.M)) > 0
    assert os.path.exists(README)


#: The two set-up commands the README opens with, exactly as a user copies them.
SETUP = (
    "python3 -m venv .venv && . .venv/bin/activate && pip install -e . && wheelhop table1 --plot table1.png",
    "python3 -m venv .venv && . .venv/bin/activate && pip install -e '.[test]' && pytest",
)


def test_readme_is_a_front_page() -> None:
    """The README is a front page of at most 200 lines whose first block is the two set-up commands."""
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 200
    start = next(i for i, line in enumerate(lines) if line.startswith("```"))
    assert lines[start] == "```sh" and tuple(lines[start + 1 : start + 3]) == SETUP and lines[start + 3] == "```"
