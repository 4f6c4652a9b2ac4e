"""The documentation's own tools: the gallery's scripts are well formed, and the link checker of the
built site finds broken local links and missing anchors (the site itself is built by
``sphinx-build -W -b html docs docs/_build/html``, which runs every example)."""

from __future__ import annotations

import ast
import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("plot_*.py"))


def _check_links():
    spec = importlib.util.spec_from_file_location("check_links", ROOT / "docs" / "check_links.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_there_are_examples() -> None:
    assert len(EXAMPLES) >= 12


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_has_a_titled_docstring(path: Path) -> None:
    """sphinx-gallery takes the title from the docstring's first lines: a title underlined by '='."""
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8")), clean=False) or ""
    lines = doc.strip("\n").splitlines()
    assert len(lines) >= 2 and lines[0].strip(), f"{path.name}: no title"
    assert set(lines[1].strip()) == {"="} and len(lines[1].strip()) >= len(lines[0].strip()), f"{path.name}: title not underlined"


def test_link_checker_finds_broken_links(tmp_path: Path) -> None:
    site = tmp_path / "html"
    (site / "sub").mkdir(parents=True)
    (site / "index.html").write_text(
        '<a href="sub/page.html#there">ok</a> <a href="sub/page.html#nowhere">bad anchor</a> <a href="missing.html">bad file</a>'
        ' <img src="img.png"> <a href="https://example.org/x">external</a> <a href="#top">self</a> <p id="top"></p>',
        encoding="utf-8",
    )
    (site / "sub" / "page.html").write_text('<h1 id="there">x</h1><a href="../index.html">back</a>', encoding="utf-8")
    broken = _check_links().check(site)
    assert sorted(broken) == sorted(
        [
            "index.html: sub/page.html#nowhere (no such anchor)",
            "index.html: missing.html (no such file)",
            "index.html: img.png (no such file)",
        ]
    )
    (site / "img.png").write_bytes(b"")
    (site / "missing.html").write_text("", encoding="utf-8")
    (site / "sub" / "page.html").write_text('<h1 id="there"></h1><h2 id="nowhere"></h2>', encoding="utf-8")
    assert _check_links().check(site) == []
