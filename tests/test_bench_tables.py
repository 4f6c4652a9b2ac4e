"""docs/bench_tables.py: the Benchmarks page's tables quote the recorded figures as recorded."""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs"))

import bench_tables  # noqa: E402

RUN = {
    "benchmark": "bench_x",
    "machine": "Some CPU, 2 cores, Python 3.11.7",
    "model_name": "Some CPU",
    "cores": 2,
    "load_average": {"start": [1.5, 1.25, 1.0], "end": [2.5, 2.0, 1.75]},
    "arguments": ["--runs", "10"],
    "date": "2026-12-16T17:28:18+00:00",
    "figures": {
        "a timed figure": {"median": 0.125, "min": 0.1, "max": 0.25, "cpu": 0.0625, "target": "<= 0.5 s", "failed": 0},
        "a fast figure": {"median": 0.005, "min": 0.004, "max": 0.0065, "cpu": 0.003},
        "a ratio": {"value": 5.875, "unit": "x", "target": ">= 20x"},
    },
}


def test_one_table_per_file_with_the_recorded_figures(tmp_path: Path) -> None:
    results = tmp_path / "results"
    results.mkdir()
    (results / "bench_x.json").write_text(json.dumps(RUN), encoding="utf-8")
    (results / "bench_y.json").write_text(json.dumps({**RUN, "benchmark": "bench_y", "figures": {}}), encoding="utf-8")
    out = tmp_path / "gen" / "tables.rst"
    bench_tables.write(out, results)
    text = out.read_text(encoding="utf-8")
    assert text.count(".. list-table::") == 2
    assert "``python bench/bench_x.py --runs 10``" in text and "2026-12-16 17:28 UTC" in text
    assert "1.50, 1.25, 1.00 at the start, 2.50, 2.00, 1.75 at the end" in text
    assert cells(text, "a timed figure") == ["<= 0.5 s", "0.0625 s", "0.125 s (0.1-0.25)", "``failed`` 0"]
    assert cells(text, "a fast figure") == ["", "3 ms", "5 ms (4-6.5)", ""]
    assert cells(text, "a ratio") == [">= 20x", "", "", "5.88 x"]


def cells(text: str, label: str) -> list[str]:
    """The cells after the first of the table row of ``label``."""
    lines = text.splitlines()
    start = lines.index(f"   * - {label}") + 1
    return [line.removeprefix("     -").strip() for line in lines[start : start + 4]]


def test_no_results_gives_a_note(tmp_path: Path) -> None:
    out = tmp_path / "tables.rst"
    bench_tables.write(out, tmp_path)
    assert out.read_text(encoding="utf-8").startswith(".. note::")
