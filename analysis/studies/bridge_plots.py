"""Figures of the bridge studies (each a :class:`matplotlib.figure.Figure`, made without pyplot)."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator, NullLocator

from wheelhop.analysis.studies.figure_style import figure_legend, legend_outside, unique_handles
from wheelhop.model.arguments import checked
from wheelhop.model.physics.span import Span
from wheelhop.model.solvers.crossing_result import CrossingResult


@checked()
def crossing_figure(result: CrossingResult) -> Figure:
    """Mid-span deflection against the first vehicle's position with the static line; contact
    forces; vehicle body accelerations; w(x, t) with the vehicles' paths."""
    fig = Figure(figsize=(12, 8), layout="constrained")
    (ax_w, ax_R), (ax_a, ax_field) = fig.subplots(2, 2)
    span = result.span
    pos = result.signals["position"]
    lead = pos[:, 0]
    moving = np.ptp(lead) > 0.0
    xaxis, xlabel = (lead, "position of vehicle 0 [m]") if moving else (result.t, "time [s]")
    ax_w.plot(xaxis, 1e3 * result.w_mid, color="C0", label="mid-span deflection, dynamic")
    ax_w.plot(xaxis, 1e3 * result.static_mid, color="k", ls="--", lw=1, label="mid-span deflection, static (same loads, same model)")
    if moving:
        ax_w.axvspan(0.0, span.L, color="0.93", zorder=0, label="vehicle 0 on the span")
    ax_w.set(xlabel=xlabel, ylabel="mid-span deflection (down +) [mm]", title=f"dynamic amplification factor {result.amplification:.3f}")
    ax_w.invert_yaxis()
    several = len(result.contacts) > len(result.kinds)
    for i, (j, point) in enumerate(result.contacts):  # a force per contact point (an axle), an acceleration per vehicle
        ax_R.plot(result.t, result.signals["R"][:, i] / 1e3, label=f"vehicle {j} ({result.kinds[j]}{', ' + point if several else ''})")
    for j, kind in enumerate(result.kinds):
        ax_a.plot(result.t, result.signals["body_acc"][:, j], label=f"vehicle {j} ({kind})")
    for e in result.switches():
        ax_R.axvline(e.t, color="C3", lw=0.8, ls=":")
    R = result.signals["R"]
    if R.size and float(np.min(R)) <= 0.05 * float(np.max(np.abs(R))):  # the force comes down to zero: draw the zero line
        ax_R.axhline(0.0, color="k", lw=0.6)
    ax_R.ticklabel_format(axis="y", useOffset=False)  # limits from the data: a 19.5-19.7 kN force, not a flat line at 0-20 kN
    ax_R.set(xlabel="time [s]", ylabel="contact force [kN]", title="contact forces (dotted: switches)")
    ax_a.set(xlabel="time [s]", ylabel="body acceleration [m/s²] (down)", title="vehicle accelerations")
    for ax in (ax_R, ax_a):
        ax.set_xlim(result.t[0], result.t[-1])
    if not result.switches():
        ax_R.set_title("contact forces")
    figure_legend(fig, [ax_w, ax_R], ncols=3)
    if unique_handles([ax_a])[1] != unique_handles([ax_R])[1]:  # the accelerations' own legend where its entries differ (several contact points)
        legend_outside(ax_a)
    x, w = result.deflection_field(points=121)
    limit = float(np.max(np.abs(w))) or 1.0
    image = ax_field.pcolormesh(x, result.t, 1e3 * w.T, cmap="RdBu_r", vmin=-1e3 * limit, vmax=1e3 * limit, shading="auto", rasterized=True)
    for i in range(len(result.contacts)):
        on = (pos[:, i] >= 0.0) & (pos[:, i] <= span.L)
        ax_field.plot(pos[on, i], result.t[on], color="k", lw=1.2)
    ax_field.set(xlabel="x [m]", ylabel="time [s]", title="w(x, t) and the vehicles' paths", xlim=(0.0, span.L), ylim=(result.t[0], result.t[-1]))
    fig.colorbar(image, ax=ax_field, label="deflection (down +) [mm]")
    return fig


@checked()
def speeds_figure(rows: list[dict[str, Any]], span: Span) -> Figure:
    """The amplification factor against speed, alpha on a second axis."""
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.subplots()
    ok = [r for r in rows if r["status"] == "ok"]
    v = np.array([float(r["speed"]) for r in ok])
    daf = np.array([r["amplification"] for r in ok])
    ax.plot(v, daf, "o-", ms=3, color="C0")
    failed = [float(r["speed"]) for r in rows if r["status"] != "ok"]
    if failed:
        ax.plot(failed, np.full(len(failed), np.nanmin(daf) if daf.size else 1.0), "x", color="C3", label="failed runs")
        legend_outside(ax)
    if daf.size and np.nanmin(daf) - 1.0 < np.ptp(daf):  # the static value 1 drawn where it does not flatten the curve
        ax.axhline(1.0, color="k", lw=0.6)
    ax.set(
        xlabel="speed [km/h]",
        ylabel="dynamic amplification factor [-]",
        title="dynamic amplification factor (mid-span deflection / static) over speed",
    )
    every = np.concatenate([v, failed])
    if every.size:
        pad = 0.03 * (np.ptp(every) or 1.0)  # the end markers whole
        ax.set_xlim(every.min() - pad, every.max() + pad)
    per_kmh = span.critical_parameter(1.0 / 3.6)
    top = ax.secondary_xaxis("top", functions=(lambda s: s * per_kmh, lambda a: a / per_kmh))
    top.set_xlabel(r"speed parameter $\alpha = V L / (\pi \sqrt{EI/\mu})$ [-]")
    return fig


@checked()
def drive_by_figure(found: dict[str, Any]) -> Figure:
    """Body and axle acceleration spectra of each drive-by case, the marked frequencies drawn (those
    that depend on the vehicle's speed only where it moves), the identified peak marked above the
    spectrum, one legend for the figure."""
    from wheelhop.analysis.studies.figure_style import LEGEND_SIZE, SUPTITLE_SIZE, TITLE_SIZE

    cases = list(found["spectra"])
    height = 3.0 * len(cases) + 1.0
    fig = Figure(figsize=(12, height))  # a fixed layout: the constrained one took a third of the drawing time
    axes = np.atleast_2d(fig.subplots(len(cases), 2))
    fig.subplots_adjust(left=0.07, right=0.99, top=1.0 - 0.62 / height, bottom=0.95 / height, hspace=0.5, wspace=0.16)
    marks = found["marks"]
    top = 3.0 * max(max(marks["bridge"][:2]), max(marks["vehicle"] or [0.0]))
    # kind -> (legend entry, colour, line style, drawn for a parked vehicle); the driving frequency nV/L for n = 1 only
    styles = {"bridge": ("bridge frequencies $f_{bn}$", "C3", "-", True), "shifted": ("shifted $f_{bn} \\mp nV/2L$ (moving)", "C1", "--", False),
              "driving": ("driving frequency V/L (moving)", "C2", ":", False), "vehicle": ("vehicle frequencies", "C4", "-.", True)}  # fmt: skip
    shown = {**marks, "driving": marks["driving"][:1]}
    for row, label in enumerate(cases):
        parked = label.startswith("parked")
        for col, name in enumerate(("body_acc", "axle_acc")):
            ax = axes[row, col]
            r = found["spectra"][label][name]
            keep = r["f"] <= top
            # Six decades below the peak: the marks' neighbourhood, not the rounding floor (and few ticks to lay out).
            floor = max(float(np.max(r["X"][keep], initial=0.0)), 1e-300) * 1e-6
            ax.semilogy(r["f"][keep], np.maximum(r["X"][keep], floor), color="C0", lw=1, label="amplitude spectrum")
            for kind, freqs in shown.items():
                entry, color, ls, at_rest = styles[kind]
                for f in freqs:
                    if 0.0 < f <= top and (at_rest or not parked):
                        ax.axvline(f, color=color, ls=ls, lw=0.9, label=entry)
            peak = r["peak_hz"]
            ax.plot([peak], [2.5 * float(np.interp(peak, r["f"], r["X"]))], "v", color="k", ms=6, label="identified peak")
            ax.set_ylim(floor, 12.0 * float(np.max(r["X"][keep], initial=floor)))
            part = "body" if name == "body_acc" else "axle"
            ax.set(xlim=(0.0, top), xlabel="frequency [Hz]", ylabel="amplitude [m/s²]")
            ax.set_title(f"{label}: {part}, peak {peak:.3f} Hz ({found['spectra'][label]['window_s']:.2f} s window)", fontsize=TITLE_SIZE)
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
            ax.yaxis.set_minor_locator(NullLocator())  # a decade's minor ticks cost most of the drawing, and tell little here
    fig.suptitle(
        f"drive-by spectra at {found['speed_kmh']:g} km/h; the span's first frequency $f_{{b1}}$ = {found['true_f_b1']:.3f} Hz",
        fontsize=SUPTITLE_SIZE,
    )
    handles, labels = unique_handles(list(axes.flat))
    fig.legend(handles, labels, loc="lower center", ncols=6, fontsize=LEGEND_SIZE, frameon=False, bbox_to_anchor=(0.5, 0.0))
    return fig
