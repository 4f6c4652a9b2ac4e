"""The documentation's own sources as the tests read them: the README and the Sphinx pages written
by hand (``docs/**/*.rst``), without what the docs build generates (the API pages, the gallery, the
measured tables, the build itself)."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
#: Folders and files under docs/ that the build writes (each in .gitignore), not sources.
GENERATED = ("_build", "_generated", "generated", "auto_examples")
GENERATED_FILES = ("sg_execution_times.rst",)


def doc_pages() -> list[Path]:
    """The hand-written reST pages of the docs, sorted."""
    pages = [p for p in DOCS.rglob("*.rst") if not set(p.relative_to(DOCS).parts[:-1]) & set(GENERATED) and p.name not in GENERATED_FILES]
    return sorted(pages)


def doc_texts() -> dict[Path, str]:
    """{path: text} of the README and every hand-written docs page."""
    return {path: path.read_text(encoding="utf-8") for path in [README, *doc_pages()]}
