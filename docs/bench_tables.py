"""The Benchmarks page's tables, from the figures the scripts in ``bench/`` recorded.

Each ``bench/results/<name>.json`` holds one run of ``bench/<name>.py`` (written by
``bench/common.py``'s ``Results``): the machine, the date, the load average at the start and at the
end of the run, the script's arguments, and each figure (a timed one with its CPU and wall time, or
a value with its unit), with its target where the script knows one. :func:`write` turns each file
into one reST table, quoted as recorded: this build measures nothing.
"""

from __future__ import annotations

import datetime
import json
from pathlib import Path

RESULTS = Path(__file__).resolve().parents[1] / "bench" / "results"

# The keys of a timed figure that have their own columns; every other key is a detail.
_TIMED = ("median", "min", "max", "p95", "cpu", "target")


def write(out: Path, results: Path = RESULTS) -> None:
    """Write one table per results file in ``results`` into ``out`` (reST, for ``.. include::``).

    Parameters
    ----------
    out : Path
        The reST file to write (its folder is created).
    results : Path
        The folder of the ``<name>.json`` files written by ``bench/common.py``'s ``Results``.
    """
    files = sorted(results.glob("*.json"))
    parts = [section(json.loads(path.read_text(encoding="utf-8"))) for path in files]
    if not parts:
        parts = [f".. note:: No benchmark has recorded its figures yet (no ``{results.name}/*.json``)."]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n\n".join(parts) + "\n", encoding="utf-8")


def section(run: dict) -> str:
    """One recorded run: a line with the machine, the date and the load, then its table."""
    name = run["benchmark"]
    args = " ".join(run.get("arguments", []))
    command = f"``python bench/{name}.py{' ' + args if args else ''}``"
    lines = [
        f"{command}: run on {_machine(run)}, {_date(run['date'])}; {_load(run.get('load_average'))}.",
        "",
        f".. _benchmarks-{name}:",
        "",
        f".. list-table:: ``{name}.py``",
        "   :header-rows: 1",
        "   :widths: 34 12 10 18 26",
        "",
    ]
    rows = [["figure", "target", "CPU", "wall", "value, details"]]
    rows += [_row(label, figure) for label, figure in run["figures"].items()]
    for row in rows:
        lines.append("   * - " + row[0])
        lines.extend(f"     - {cell}".rstrip() for cell in row[1:])
    return "\n".join(lines)


def _row(label: str, figure: object) -> list[str]:
    if not isinstance(figure, dict):
        return [label, "", "", "", _number(figure)]
    target = str(figure.get("target", ""))
    if "median" in figure:
        scale, unit = (1e3, "ms") if figure["median"] < 0.1 else (1.0, "s")
        wall = f"{scale * figure['median']:.3g} {unit}"
        if "p95" in figure:
            wall += f" (p95 {scale * figure['p95']:.3g}, max {scale * figure['max']:.3g})"
        elif figure.get("min") != figure.get("max"):
            wall += f" ({scale * figure['min']:.3g}-{scale * figure['max']:.3g})"
        cpu = f"{scale * figure['cpu']:.3g} {unit}" if "cpu" in figure else ""
        details = {k: v for k, v in figure.items() if k not in _TIMED}
        return [label, target, cpu, wall, _details(details)]
    value = f"{_number(figure['value'])} {figure.get('unit', '')}".strip() if "value" in figure else ""
    details = _details({k: v for k, v in figure.items() if k not in ("value", "unit", "target")})
    return [label, target, "", "", "; ".join(p for p in (value, details) if p)]


def _details(values: dict) -> str:
    return "; ".join(f"``{key}`` {_number(value)}" for key, value in values.items())


def _number(value: object) -> str:
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, float):
        return f"{value:.3g}"
    if isinstance(value, dict):
        return ", ".join(f"{k} {_number(v)}" for k, v in value.items())
    if isinstance(value, list | tuple):
        return ", ".join(_number(v) for v in value)
    return str(value)


def _machine(run: dict) -> str:
    """``machine`` (CPU, cores, Python), with ``lscpu``'s model name where it says more."""
    model = run.get("model_name", "unknown")
    return run["machine"] if model in ("unknown", "") or model in run["machine"] else f"{run['machine']} (lscpu: {model})"


def _date(iso: str) -> str:
    when = datetime.datetime.fromisoformat(iso).astimezone(datetime.UTC)
    return when.strftime("%Y-%m-%d %H:%M UTC")


def _load(load: dict | None) -> str:
    if not load:
        return "load average not recorded"
    start, end = (", ".join(f"{x:.2f}" for x in load[k]) for k in ("start", "end"))
    return f"load average (1, 5, 15 min) {start} at the start, {end} at the end"
