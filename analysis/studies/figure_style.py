"""One figure style for wheelhop's figures: every axis labelled "quantity [unit]", legends outside
the data (right of the axes, or one merged legend for the figure), y-limits from the data, titles
in words, integer ticks for counts, notes with their units.

The functions here take and return matplotlib objects; none uses pyplot or changes matplotlib's
global settings."""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from wheelhop.model.arguments import checked

#: Font sizes [pt]: figure title, panel titles, legends, notes.
SUPTITLE_SIZE, TITLE_SIZE, LEGEND_SIZE, NOTE_SIZE = 12, 10, 8, 7.5

#: Units as they are written on the figures.
ACC, FORCE_KN, FORCE_N, SECONDS, MM = "m/s²", "kN", "N", "s", "mm"

#: Quantities by the names the results use: (words, unit).
QUANTITIES: dict[str, tuple[str, str]] = {
    "body_acc": ("body acceleration", ACC),
    "axle_acc": ("axle acceleration", ACC),
    "Q": ("tyre force", FORCE_N),
    "Q_dyn": ("dynamic tyre force", FORCE_N),
    "travel": ("suspension travel", "m"),
    "tyre_deflection": ("tyre deflection", "m"),
    "wC": ("road deflection under the tyre", "m"),
    "acc_rms": ("body acceleration RMS", ACC),
    "Q_rms": ("tyre force RMS", FORCE_N),
    "t_lc": ("time without contact", SECONDS),
    "lift_offs": ("lift-offs", "-"),
    "speed": ("speed", "km/h"),
}


@checked()
def new_figure(width: float, height: float) -> Figure:
    """An empty figure [inches] with the constrained layout (room made for labels, colour bars and
    outside legends)."""
    return Figure(figsize=(width, height), layout="constrained")


@checked()
def label(quantity: str, unit: str) -> str:
    """``"quantity [unit]"``, the form of every axis label."""
    return f"{quantity} [{unit}]"


@checked()
def words(name: str) -> str:
    """The quantity ``name`` (a result's column or a field) in words."""
    if name in QUANTITIES:
        return QUANTITIES[name][0]
    doc = re.sub(r"\s*\([^)]*\)", "", _field_meta(name).get("doc") or "")  # without its remarks: "number of beam modes"
    symbol = _symbol(name)
    return f"{doc} {symbol}".strip() if symbol else doc or name


@checked()
def unit(name: str) -> str:
    """The unit of the quantity ``name`` ("-" when dimensionless or unknown)."""
    if name in QUANTITIES:
        return QUANTITIES[name][1]
    return _field_meta(name).get("unit", "-") or "-"


@checked()
def axis_label(name: str) -> str:
    """The axis label of the quantity ``name``: words and unit (a choice, such as the pressure law, has names, not a unit)."""
    return words(name) if _field_meta(name).get("kind") == "choice" else label(words(name), unit(name))


@checked()
def is_count(name: str) -> bool:
    """True if the quantity ``name`` is an integer field (a count such as the number of beam modes N)."""
    return _field_meta(name).get("kind") == "int"


def _symbol(name: str) -> str:
    """A field's name as a symbol (mathtext: ``$m_{1}$`` for ``m1``); "" for a long name."""
    if "_" in name or len(name) > 4:
        return ""
    head, tail = name[0], name[1:]
    return f"${head}_{{{tail}}}$" if tail else f"${head}$"


def _field_meta(name: str) -> dict:
    from wheelhop.analysis.studies.sweep import field_metadata
    from wheelhop.model.errors import ParameterError

    try:
        return field_metadata(name)
    except ParameterError:
        return {}


@checked()
def plural(n: int, word: str) -> str:
    """``"1 run"``, ``"2 runs"``."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


@checked()
def title(ax: Axes, text: str) -> None:
    """A panel title in the figures' size."""
    ax.set_title(text, fontsize=TITLE_SIZE)


@checked()
def suptitle(fig: Figure, text: str) -> None:
    """The figure's title in the figures' size."""
    fig.suptitle(text, fontsize=SUPTITLE_SIZE)


@checked()
def unique_handles(axes: Iterable[Axes]) -> tuple[list, list[str]]:
    """The legend handles and labels of ``axes``, each label once (the first handle kept)."""
    found: dict[str, object] = {}
    for ax in axes:
        for handle, text in zip(*ax.get_legend_handles_labels()):
            found.setdefault(text, handle)
    return list(found.values()), list(found)


@checked()
def legend_outside(ax: Axes, **kw) -> None:
    """The legend of ``ax`` to the right of it, outside the data."""
    handles, labels = unique_handles([ax])
    if handles:
        ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=LEGEND_SIZE, **kw)


@checked()
def figure_legend(fig: Figure, axes: Sequence[Axes], where: str = "lower", ncols: int | None = None) -> None:
    """One legend for the figure, merged from ``axes`` (each label once), above or below the panels."""
    handles, labels = unique_handles(axes)
    if handles:
        n = ncols or min(len(labels), 4)
        fig.legend(handles, labels, loc=f"outside {where} center", ncols=n, fontsize=LEGEND_SIZE, frameon=False)


@checked()
def note(ax: Axes, text: str) -> None:
    """A small note in the lower left corner of ``ax`` (on a white ground)."""
    ax.text(0.01, 0.015, text, transform=ax.transAxes, fontsize=NOTE_SIZE, color="0.3", va="bottom",
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.5})  # fmt: skip


@checked()
def integer_ticks(axis) -> None:  # type: ignore[no-untyped-def]
    """Integer ticks on ``axis`` (ax.xaxis or ax.yaxis): a count."""
    axis.set_major_locator(MaxNLocator(integer=True))


@checked()
def robust_ylim(ax: Axes, arrays: list[np.ndarray], pad: float = 0.08, unit: str = "") -> None:
    """y-limits that fit the data (never forced to zero), except that isolated spikes (beyond the
    0.5-99.5 % percentiles by more than half their span: a tyre-force jump at a road kink) are cut
    off and their extreme written in the corner, with ``unit``."""
    data = np.concatenate([np.asarray(a, dtype=float).ravel() for a in arrays if np.size(a)]) if arrays else np.zeros(0)
    data = data[np.isfinite(data)]
    if data.size == 0:
        return
    lo_r, hi_r = np.percentile(data, [0.5, 99.5])
    lo_f, hi_f = float(data.min()), float(data.max())
    if hi_f - lo_f <= 1e-9 * max(abs(lo_f), abs(hi_f), 1.0):
        ax.ticklabel_format(axis="y", useOffset=False)
        return  # constant: matplotlib's own limits
    span = max(hi_r - lo_r, 1e-3 * (hi_f - lo_f))
    cut = []
    lo = lo_f if lo_f >= lo_r - 0.5 * span else lo_r - pad * span
    hi = hi_f if hi_f <= hi_r + 0.5 * span else hi_r + pad * span
    suffix = f" {unit}" if unit else ""
    if lo != lo_f:
        cut.append(f"min {lo_f:.4g}{suffix}")
    if hi != hi_f:
        cut.append(f"max {hi_f:.4g}{suffix}")
    margin = pad * max(hi - lo, 1e-12)
    ax.set_ylim(lo - margin, hi + margin)
    if cut:
        note(ax, "spikes cut off: " + ", ".join(cut))
