"""What can be checked on a matplotlib Figure without looking at it: every axis labelled with a
unit, no artist outside the figure, legends not over the data and without repeated entries, titles
and labels in words (no code names such as ``Q_dyn``), y-limits that hold the data and are not
forced far from it (to zero). :func:`check_figure` runs every check on every axes of a figure; with
``WHEELHOP_FIGURES=folder`` set it also writes the figure there as PNG, to be looked at."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PathCollection, QuadMesh
from matplotlib.container import BarContainer
from matplotlib.figure import Figure
from matplotlib.image import AxesImage
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

#: A unit: "[...]" or "(...)".
UNIT = re.compile(r"\[[^\]]+\]|\([^)]+\)")
#: A code name: a word with an underscore inside (mathtext, between $, is left out).
CODE = re.compile(r"[A-Za-z0-9]+_[A-Za-z0-9_]+")
#: How much larger than the data's span the y-range may be (matplotlib's margins and the style's
#: 8 % pad give at most about 1.2).
SPAN_RATIO = 2.0


def _plain(text: str) -> str:
    return re.sub(r"\$[^$]*\$", "", text)


def _is_colorbar(ax) -> bool:  # type: ignore[no-untyped-def]
    return getattr(ax, "_colorbar", None) is not None


def _categorical(axis) -> bool:  # type: ignore[no-untyped-def]
    """True if the axis' tick labels are words (categories, whose label needs no unit)."""
    texts = [t.get_text().replace("\u2212", "-") for t in axis.get_ticklabels() if t.get_text()]
    if not texts:
        return False
    for text in texts:
        try:
            float(_plain(text) or "0")
        except ValueError:
            return True
    return False


def _tick_labels_shown(axis) -> bool:  # type: ignore[no-untyped-def]
    return any(t.get_visible() and t.get_text() for t in axis.get_ticklabels())


def _data_lines(ax) -> list[Line2D]:  # type: ignore[no-untyped-def]
    """The lines drawn in data coordinates (reference lines such as axvline are not data)."""
    return [line for line in ax.lines if line.get_transform() == ax.transData and len(line.get_xdata())]


def _display_points(ax) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The data points of ``ax``'s lines and scatters in display coordinates, those inside the axes."""
    points = [line.get_transform().transform(np.asarray(line.get_xydata(), dtype=float)) for line in _data_lines(ax)]
    for c in ax.collections:
        if isinstance(c, PathCollection) and len(c.get_offsets()):
            points.append(c.get_offset_transform().transform(np.asarray(c.get_offsets(), dtype=float)))
    if not points:
        return np.zeros((0, 2))
    xy = np.concatenate(points)
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    box = ax.get_window_extent()
    return xy[(xy[:, 0] >= box.x0) & (xy[:, 0] <= box.x1) & (xy[:, 1] >= box.y0) & (xy[:, 1] <= box.y1)]


def _images(ax) -> list:  # type: ignore[no-untyped-def]
    return [a for a in [*ax.collections, *ax.images] if isinstance(a, (QuadMesh, AxesImage))]


def _bars(ax) -> list[Rectangle]:  # type: ignore[no-untyped-def]
    return [p for c in ax.containers if isinstance(c, BarContainer) for p in c.patches if p.get_height()]


def check_labels(fig: Figure) -> None:
    """Every axis of every axes (colour bars and secondary axes included) is labelled, with a
    unit unless its ticks are categories; an axis without visible tick labels (an inner shared
    axis) is exempt."""
    for ax in fig.axes:
        if not ax.get_visible() or not ax.axison:
            continue
        if _is_colorbar(ax):
            cb = ax._colorbar
            axis, text = (ax.yaxis, ax.get_ylabel()) if cb.orientation == "vertical" else (ax.xaxis, ax.get_xlabel())
            assert text.strip() and (UNIT.search(text) or _categorical(axis)), f"colour bar label {text!r} has no unit"
            continue
        for axes in [ax, *ax.child_axes]:
            for name, axis, text in (("x", axes.xaxis, axes.get_xlabel()), ("y", axes.yaxis, axes.get_ylabel())):
                if not axis.get_visible() or not _tick_labels_shown(axis):
                    continue
                where = f"{name} axis of {ax.get_title() or fig.get_suptitle()!r}"
                assert text.strip(), f"the {where} has no label"
                if not _categorical(axis):
                    assert UNIT.search(text), f"the {where}: label {text!r} has no unit"


def check_within(fig: Figure) -> None:
    """No artist reaches outside the figure (a tolerance of 2 px)."""
    renderer = fig.canvas.get_renderer()
    tight = fig.get_tightbbox(renderer)
    w, h = fig.get_size_inches()
    tol = 2.0 / fig.dpi
    assert tight.x0 >= -tol and tight.y0 >= -tol and tight.x1 <= w + tol and tight.y1 <= h + tol, (
        f"artists outside the figure: {tight} in a {w} x {h} in figure"
    )


def check_legends(fig: Figure) -> None:
    """Each legend holds each label once and covers no data: no line or scatter point, no bar and
    no image cell of any axes lies under it."""
    renderer = fig.canvas.get_renderer()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)
    for legend in legends:
        texts = [t.get_text() for t in legend.get_texts()]
        assert len(texts) == len(set(texts)), f"repeated legend entries: {texts}"
        box = legend.get_window_extent(renderer)
        for ax in fig.axes:
            if _is_colorbar(ax) or not box.overlaps(ax.get_window_extent(renderer)):
                continue
            assert not _images(ax), f"legend {texts} over an image"
            xy = _display_points(ax)
            inside = (xy[:, 0] > box.x0) & (xy[:, 0] < box.x1) & (xy[:, 1] > box.y0) & (xy[:, 1] < box.y1)
            assert not inside.any(), f"legend {texts} over {int(inside.sum())} data points of {ax.get_title()!r}"
            for patch in _bars(ax):
                assert not box.overlaps(patch.get_window_extent(renderer)), f"legend {texts} over a bar of {ax.get_title()!r}"


def check_words(fig: Figure) -> None:
    """Titles, axis labels and legend entries in words: no code name (outside mathtext)."""
    texts = [fig.get_suptitle()]
    for ax in fig.axes:
        texts += [ax.get_title(loc) for loc in ("left", "center", "right")] + [ax.get_xlabel(), ax.get_ylabel()]
        texts += [a.get_xlabel() for a in ax.child_axes]
        if ax.get_legend() is not None:
            texts += [t.get_text() for t in ax.get_legend().get_texts()]
    for legend in fig.legends:
        texts += [t.get_text() for t in legend.get_texts()]
    for text in texts:
        found = CODE.findall(_plain(text))
        assert not found, f"code name {found} in {text!r}"


def check_ylimits(fig: Figure) -> None:
    """On every linear y axis, the limits hold the data in the visible x range (unless the axes
    says which spikes were cut off), and span no more than :data:`SPAN_RATIO` times the data (the
    limits are not forced to zero away from the data)."""
    for ax in fig.axes:
        if _is_colorbar(ax) or ax.get_yscale() != "linear":
            continue
        x0, x1 = sorted(ax.get_xlim())
        values = []
        for line in _data_lines(ax):
            x, y = (np.asarray(v, dtype=float) for v in (line.get_xdata(), line.get_ydata()))
            if x.size == y.size:
                values.append(y[(x >= x0) & (x <= x1)])
        for c in ax.collections:
            if isinstance(c, PathCollection) and len(c.get_offsets()):
                xy = np.asarray(c.get_offsets(), dtype=float)
                values.append(xy[(xy[:, 0] >= x0) & (xy[:, 0] <= x1), 1])
        y = np.concatenate(values) if values else np.zeros(0)
        y = y[np.isfinite(y)]
        if y.size == 0:
            continue
        lo, hi = sorted(ax.get_ylim())
        cut = any("cut off" in t.get_text() for t in ax.texts)
        span = float(y.max() - y.min())
        tol = 1e-9 * max(abs(lo), abs(hi), span)
        if not cut:
            assert lo - tol <= y.min() and y.max() <= hi + tol, (
                f"data {y.min():g}..{y.max():g} outside the limits {lo:g}..{hi:g} of {ax.get_title()!r}"
            )
        if span > 1e-12 * max(abs(lo), abs(hi)):
            if not _bars(ax) and not _images(ax):  # bars start at zero; an image's cells set the limits
                assert hi - lo <= SPAN_RATIO * span, f"limits {lo:g}..{hi:g} far wider than the data {y.min():g}..{y.max():g} of {ax.get_title()!r}"


def check_figure(fig: Figure, name: str) -> None:
    """Every check above, after drawing ``fig``; saved as ``name``.png under $WHEELHOP_FIGURES if set."""
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    folder = os.environ.get("WHEELHOP_FIGURES")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        fig.savefig(Path(folder) / f"{name}.png", dpi=90)
    fig.canvas.draw()  # at the figure's own dpi (after a save at another)
    check_labels(fig)
    check_within(fig)
    check_legends(fig)
    check_words(fig)
    check_ylimits(fig)
