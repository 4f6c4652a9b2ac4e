"""Sphinx configuration of the wheelhop documentation (built offline: ``sphinx-build -W -b html docs docs/_build/html``)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))  # cli_parser.py, validation.py
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from wheelhop.model import __version__  # noqa: E402

# ``python -m wheelhop.analysis.cli`` runs the CLI when its ``__main__`` is imported; autosummary's
# walk over the packages imports every module, so stand a blank module in for that one.
sys.modules.setdefault("wheelhop.analysis.cli.__main__", __import__("types").ModuleType("wheelhop.analysis.cli.__main__"))

project = "wheelhop"
author = "the wheelhop authors"
copyright = "2026, the wheelhop authors"
release = version = __version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.doctest",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "sphinxarg.ext",
    "sphinxcontrib.bibtex",
    "bench_quote",  # docs/bench_quote.py: the :bench: role quoting bench/results
]

templates_path = ["_templates"]
exclude_patterns = ["_build", "_generated", "auto_examples/*.ipynb", "auto_examples/*.py", "auto_examples/*.zip"]
source_suffix = {".rst": "restructuredtext"}
root_doc = "index"

# API reference: one page per public name, from the docstrings (numpydoc).
autosummary_generate = True
autosummary_imported_members = False
autosummary_ignore_module_all = True
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types and units
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks: set[str] = set()
numpydoc_xref_param_type = False

# The gallery: every examples/plot_*.py is run by the build, its figures kept.
sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "ignore_pattern": r"__init__\.py",
    "download_all_examples": False,
    "plot_gallery": "True",
    "within_subsection_order": "FileNameSortKey",
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "matplotlib_animations": False,
    "image_scrapers": ("gallery_scraper.scraper", "matplotlib"),
    "reset_modules": ("matplotlib",),
    "show_memory": False,
    "min_reported_time": 0,
}

bibtex_bibfiles = ["references.bib"]
bibtex_default_style = "plain"
bibtex_reference_style = "author_year"

# The guide's code blocks run in a fresh folder (``sphinx-build -b doctest``), one namespace per page.
doctest_global_setup = """
import os
import tempfile
os.environ.setdefault("MPLBACKEND", "Agg")
os.chdir(tempfile.mkdtemp(prefix="wheelhop-doctest-"))
"""
doctest_test_doctest_blocks = ""  # the guide's doctest directives only; the docstrings' examples run in tests/test_docs.py
doctest_default_flags = __import__("doctest").ELLIPSIS | __import__("doctest").NORMALIZE_WHITESPACE

html_theme = "pydata_sphinx_theme"
html_title = f"wheelhop {release}"
html_theme_options = {
    "navbar_align": "left",
    "show_toc_level": 2,
    "navigation_with_keys": False,
    "header_links_before_dropdown": 8,
}
html_sidebars = {"index": []}
html_show_sourcelink = False
html_copy_source = False
mathjax_path = "https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js"  # loaded by the reader's browser, not by the build


# The docstrings write absolute values and norms as |x| (plain text, as the README does); in
# reStructuredText that is a substitution. Escape the bars outside inline literals before numpydoc
# and autodoc read them, so the docstrings stay as their authors wrote them.
_LITERAL = __import__("re").compile(r"(``.*?``|`[^`]*`)")
#: A table's border or row, or a line block ("| " or a lone "|"), left as written; "|x| ..." at a line's start is an absolute value.
_BLOCK = __import__("re").compile(r"\s*(\+|\|(\s|$))")


def _escape_bars(app, what, name, obj, options, lines):  # noqa: ARG001 - Sphinx's event signature
    for i, line in enumerate(lines):
        if "|" in line and not _BLOCK.match(line):
            parts = _LITERAL.split(line)
            lines[i] = "".join(p if j % 2 else p.replace("\\|", "|").replace("|", "\\|") for j, p in enumerate(parts))


def _generate(app):
    """The pages' measured and derived parts, written before the sources are read: the validation
    checks' results (:mod:`validation_checks`), the package's module map (:mod:`architecture`) and the
    benchmark tables from ``bench/results`` (:mod:`bench_tables`)."""
    import architecture
    import bench_tables
    import validation_checks

    out = HERE / "_generated"
    architecture.write(out / "architecture.rst")
    architecture.write_commands(out / "commands.rst")
    bench_tables.write(out / "benchmarks_tables.rst")
    if os.environ.get("WHEELHOP_DOCS_VALIDATION", "1") != "0":
        validation_checks.write(out / "validation_results.rst")
    elif not (out / "validation_results.rst").exists():
        (out / "validation_results.rst").write_text(".. note:: The checks were not run in this build (WHEELHOP_DOCS_VALIDATION=0).\n")


def _fix_cli_main_backlinks(app, exception):
    """viewcode records the back-links of :mod:`wheelhop.analysis.cli.main` under its package's name
    (the package re-exports the function ``main`` as the module's name), so the anchors of its source
    page point at ``wheelhop.analysis.cli.NAME``; point them at the objects' own ids."""
    if exception is not None or app.builder.format != "html":
        return
    page = Path(app.outdir) / "_modules" / "wheelhop" / "analysis" / "cli" / "main.html"
    if page.exists():
        text = page.read_text(encoding="utf-8")
        page.write_text(
            __import__("re").sub(
                r"(generated/wheelhop\.analysis\.cli\.main\.\w+\.html#)wheelhop\.analysis\.cli\.(?!main\.)", r"\1wheelhop.analysis.cli.main.", text
            ),
            encoding="utf-8",
        )


def setup(app):
    app.connect("autodoc-process-docstring", _escape_bars, priority=100)
    app.connect("builder-inited", _generate)
    app.connect("build-finished", _fix_cli_main_backlinks)
