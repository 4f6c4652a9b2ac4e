"""The package's module map, from the source tree itself: each module with its docstring's first line.

Written into the developer guide at build time (``conf.py``), so the map lists the modules that
exist, never a drawing from before the last one was added.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = (("wheelhop.analysis", "analysis"), ("wheelhop.ocp", "ocp"), ("wheelhop.model", "model"))


def _summary(path: Path) -> str:
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    first = " ".join(doc.split("\n\n")[0].split())
    if first.endswith("::"):
        first = first[:-1]  # a literal block follows in the docstring, not in the map
    return first.replace("|", "\\|").replace("*", "\\*")


def write_commands(out: Path) -> None:
    """The table of ``wheelhop``'s commands, each with its own one line of help."""
    from wheelhop.analysis.cli.table import COMMANDS

    lines = [".. list-table::", "   :header-rows: 1", "   :widths: 25 75", "", "   * - command", "     - what"]
    for name, module in COMMANDS.items():
        lines += [f"   * - ``wheelhop {name}``", f"     - {module.HELP}"]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")


def write(out: Path) -> None:
    lines: list[str] = []
    for package, folder in PACKAGES:
        lines += [f"``{package}``", "~" * (len(package) + 4), "", ".. list-table::", "   :widths: 30 70", ""]
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT / folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            if path.name == "__main__.py":
                continue
            name = ".".join([package, *parts])
            lines += [f"   * - :mod:`{name}`" if path.name != "__main__.py" else f"   * - ``{name}``", f"     - {_summary(path) or '-'}"]
        lines.append("")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
