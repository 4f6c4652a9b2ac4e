"""The ``:bench:`` role: a figure recorded in ``bench/results/<name>.json``, quoted in the text.

``:bench:`bench_simulate/Table 1, 12 runs``` renders that figure as its results file holds it (a
timed figure as its CPU and wall time, any other as its value and unit), linked to its table on the
Benchmarks page (label ``benchmarks-<name>``, written by :mod:`bench_tables`). A suffix ``#key``
quotes one key of the figure instead (``#cpu_p95``, ``#compile_s``, ``#p95``). An unknown script,
figure or key is an error of the build, so ``sphinx-build -W`` refuses a quote that no recorded run
holds. The guide thereby quotes the one recorded run, never a number typed by hand.
"""

from __future__ import annotations

import json
from pathlib import Path

from bench_tables import RESULTS, _number

#: The keys of a figure that are times in seconds, besides those ending in ``_s``.
_SECONDS = ("median", "min", "max", "p95", "cpu", "cpu_p95", "cpu_max")


class QuoteError(LookupError):
    """A ``:bench:`` quote names a script, a figure or a key that no results file holds."""


def seconds(value: float) -> str:
    """A time [s] to three significant digits, in ms below 0.1 s."""
    return f"{1e3 * value:.3g} ms" if abs(value) < 0.1 else f"{value:.3g} s"


def quote(target: str, results: Path = RESULTS) -> tuple[str, str, Path]:
    """The text quoting ``target`` (``"<script>/<figure label>[#key]"``), the script's name and its file.

    Raises
    ------
    QuoteError
        No ``<script>.json`` in ``results``, no such figure in it, or no such key in the figure.
    """
    name, sep, rest = target.partition("/")
    label, _, key = rest.partition("#")
    path = results / f"{name.strip()}.json"
    if not sep or not path.is_file():
        known = ", ".join(p.stem for p in sorted(results.glob("*.json")))
        raise QuoteError(f"no results file for {name.strip()!r} in {results} (recorded: {known})")
    figures = json.loads(path.read_text(encoding="utf-8"))["figures"]
    figure = figures.get(label.strip())
    if figure is None:
        raise QuoteError(f"{path.name} records no figure {label.strip()!r} (its figures: {'; '.join(figures)})")
    if key:
        if not isinstance(figure, dict) or key.strip() not in figure:
            raise QuoteError(f"figure {label.strip()!r} of {path.name} has no key {key.strip()!r}")
        value = figure[key.strip()]
        is_time = key.strip() in _SECONDS or key.strip().endswith("_s")
        return (seconds(value) if is_time and isinstance(value, float | int) else _number(value)), path.stem, path
    return _text(figure), path.stem, path


def _text(figure: object) -> str:
    if not isinstance(figure, dict):
        return _number(figure)
    if "median" in figure:
        wall = seconds(figure["median"]) + " wall"
        return f"{seconds(figure['cpu'])} CPU, {wall}" if "cpu" in figure else wall
    value = figure.get("value")
    if isinstance(value, dict):
        return ", ".join(f"{_number(v)}{figure.get('unit', '')} {k}" for k, v in value.items())
    unit = figure.get("unit", "")
    if unit == "relative" and isinstance(value, float):
        return f"{100 * value:+.3g} %"
    sep = "" if unit in ("x", "%") else " "
    return f"{_number(value)}{sep}{unit}".strip()


def bench_role(name, rawtext, text, lineno, inliner, options=None, content=()):  # noqa: ARG001 - docutils' role signature
    """``:bench:`script/figure[#key]```: the recorded figure, linked to its table."""
    from docutils import nodes  # here, so that quote() and its tests need no docutils
    from sphinx.addnodes import pending_xref

    try:
        shown, script, path = quote(nodes.unescape(text))
    except QuoteError as err:
        msg = inliner.reporter.error(f":bench:`{text}`: {err}", line=lineno)
        return [inliner.problematic(rawtext, rawtext, msg)], [msg]
    env = inliner.document.settings.env
    env.note_dependency(str(path))
    ref = pending_xref(rawtext, refdomain="std", reftype="ref", reftarget=f"benchmarks-{script}", refexplicit=True, refwarn=True)
    ref += nodes.inline(rawtext, shown, classes=["bench-quote"])
    return [ref], []


def setup(app):
    app.add_role("bench", bench_role)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
