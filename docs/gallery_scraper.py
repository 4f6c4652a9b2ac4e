"""A sphinx-gallery scraper for the figures wheelhop's studies draw without pyplot.

The study functions (``wheelhop.analysis.studies.plots``, ``bridge_plots``) return
:class:`matplotlib.figure.Figure` objects made directly, not through pyplot (no global figure
state in the library), so the gallery's matplotlib scraper, which asks pyplot, does not see them.
This one saves every such figure held by a variable of the example after each block, once; it
runs before the matplotlib scraper, so that it can tell pyplot's figures (which have a manager) apart.
"""

from __future__ import annotations

from typing import Any

from matplotlib.figure import Figure
from sphinx_gallery.scrapers import figure_rst

_saved: dict[str, list[Figure]] = {}


def scraper(block: Any, block_vars: dict[str, Any], gallery_conf: dict[str, Any], **kwargs: Any) -> str:
    """Save the example's new pyplot-less figures and return their reStructuredText."""
    source = str(block_vars.get("src_file"))
    for other in [k for k in _saved if k != source]:
        del _saved[other]  # one example at a time: let the previous one's figures go
    saved = _saved.setdefault(source, [])
    new = []
    for value in list(block_vars["example_globals"].values()):
        if not isinstance(value, Figure) or any(value is f for f in saved):
            continue
        if value.canvas.manager is None:
            new.append(value)
        else:
            saved.append(value)  # pyplot's: its scraper saves it (and closes it, so it is never seen as one of ours)
    paths = []
    for fig, path in zip(new, block_vars["image_path_iterator"]):
        fig.savefig(path, dpi=100)
        saved.append(fig)
        paths.append(path)
    return figure_rst(paths, gallery_conf["src_dir"])
