"""docs/bench_quote.py: the guide's ``:bench:`` quotes render the recorded figures, and refuse unknown ones."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
sys.path.insert(0, str(DOCS))

import bench_quote  # noqa: E402

RUN = {
    "benchmark": "bench_x",
    "figures": {
        "a timed figure": {"median": 0.125, "min": 0.1, "max": 0.25, "cpu": 0.0625, "p95": 0.2, "compile_s": 1.5, "iterations": 4},
        "a fast figure": {"median": 0.005, "min": 0.004, "max": 0.0065, "cpu": 0.003},
        "a / ratio": {"value": 5.875, "unit": "x"},
        "a memory peak": {"value": 171, "unit": "MB"},
        "a relative error": {"value": 0.0479, "unit": "relative"},
        "two ratios": {"value": {"cpu": 5.4, "wall": 5.06}, "unit": "x"},
    },
}


@pytest.fixture
def results(tmp_path: Path) -> Path:
    (tmp_path / "bench_x.json").write_text(json.dumps(RUN), encoding="utf-8")
    return tmp_path


@pytest.mark.parametrize(
    ("target", "text"),
    [
        ("bench_x/a timed figure", "62.5 ms CPU, 0.125 s wall"),
        ("bench_x/a fast figure", "3 ms CPU, 5 ms wall"),
        ("bench_x/a / ratio", "5.88x"),  # the script's name ends at the first slash
        ("bench_x/a memory peak", "171 MB"),
        ("bench_x/a relative error", "+4.79 %"),
        ("bench_x/two ratios", "5.4x cpu, 5.06x wall"),
        ("bench_x/a timed figure#p95", "0.2 s"),
        ("bench_x/a timed figure#compile_s", "1.5 s"),
        ("bench_x/a timed figure#iterations", "4"),
    ],
)
def test_a_quote_renders_the_recorded_figure(results: Path, target: str, text: str) -> None:
    shown, script, path = bench_quote.quote(target, results)
    assert (shown, script, path) == (text, "bench_x", results / "bench_x.json")


@pytest.mark.parametrize("target", ["bench_y/a timed figure", "bench_x/no such figure", "bench_x/a timed figure#no_key", "bench_x"])
def test_an_unknown_quote_is_refused(results: Path, target: str) -> None:
    with pytest.raises(bench_quote.QuoteError):
        bench_quote.quote(target, results)


def test_every_quote_in_the_guide_names_a_recorded_figure() -> None:
    quotes = [
        m.group(1) for page in sorted((DOCS / "guide").glob("*.rst")) for m in re.finditer(r":bench:`([^`]+)`", page.read_text(encoding="utf-8"))
    ]
    assert quotes, "the guide quotes no recorded figure"
    for target in quotes:
        bench_quote.quote(target)  # raises QuoteError on a stale quote


def test_the_readmes_speed_figures_are_the_recorded_ones() -> None:
    """Every figure in the README's Speed table is the recorded one (docs/readme_bench.py), and
    the table has rows to check."""
    import readme_bench

    text = readme_bench.README.read_text(encoding="utf-8")
    cells = readme_bench.CELL.findall(text)
    assert len(cells) >= 10
    for shown, target in cells:
        assert shown == bench_quote.quote(target.strip())[0], target
    assert readme_bench.rendered(text) == text


def test_the_readme_writer_replaces_a_stale_figure() -> None:
    import readme_bench

    (shown, target), *_ = readme_bench.CELL.findall(readme_bench.README.read_text(encoding="utf-8"))
    stale = f"| 1 h wall <!-- bench: {target} --> |"
    assert readme_bench.rendered(stale) == f"| {shown} <!-- bench: {target} --> |"
