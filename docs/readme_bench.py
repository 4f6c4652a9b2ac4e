"""Write the README's "Speed" figures from the recorded benchmark runs (``bench/results/*.json``).

Each row of that table ends in a marker ``<!-- bench: script/figure[#key] -->``; the text before it
in the cell is the figure as :func:`bench_quote.quote` renders it for the documentation.
``python docs/readme_bench.py`` rewrites the figures in place; ``--check`` only reports whether
they agree (tests/test_bench_quotes.py runs it).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_quote import quote  # noqa: E402

README = Path(__file__).resolve().parents[1] / "README.md"
#: A table cell ending in a quote marker: (the figure shown, the marker's target).
CELL = re.compile(r"\| ([^|]*?) <!-- bench: ([^>]+?) --> \|")


def rendered(text: str) -> str:
    """``text`` with every marked cell's figure as recorded."""
    return CELL.sub(lambda m: f"| {quote(m.group(2).strip())[0]} <!-- bench: {m.group(2).strip()} --> |", text)


def main(argv: list[str]) -> int:
    text = README.read_text(encoding="utf-8")
    new = rendered(text)
    if "--check" in argv:
        if new != text:
            print("README.md: the Speed figures differ from bench/results (run python docs/readme_bench.py)", file=sys.stderr)
            return 1
        return 0
    README.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
