"""Matplotlib figures of wheelhop's results. Every function returns a :class:`matplotlib.figure.Figure`
(made without pyplot, so no backend is chosen and no global figure is kept); :func:`save_figure`
writes one atomically. The style (labels with units, legends outside the data, limits from the
data, titles in words) is :mod:`wheelhop.analysis.studies.figure_style`'s."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullLocator

from wheelhop.analysis.studies.figure_style import (
    ACC,
    FORCE_KN,
    MM,
    axis_label,
    figure_legend,
    integer_ticks,
    is_count,
    label,
    legend_outside,
    new_figure,
    plural,
    robust_ylim,
    suptitle,
    title,
    unit,
    words,
)
from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.files import write_with_atomic
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters, to_kmh
from wheelhop.model.physics.pressure import pressure_law
from wheelhop.model.physics.statics import StaticState
from wheelhop.model.solvers.result import SimulationResult

__all__ = ["robust_ylim"]  # re-exported from the style module for the callers that used it here

_FORMATS = {"png", "pdf", "svg", "jpg", "jpeg", "eps", "ps", "tif", "tiff", "webp"}


@checked()
def save_figure(fig: Figure, path: str | os.PathLike[str]) -> Path:
    """Save ``fig`` to ``path`` atomically; the format follows the file extension."""
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in _FORMATS:
        raise ParameterError("figure", str(path), f"extension must be one of {', '.join(sorted(_FORMATS))}")
    write_with_atomic(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=130, bbox_inches="tight"), path.suffix)
    return path


@checked()
def check_figure_path(path: str | os.PathLike[str]) -> None:
    """Refuse, before any work, a figure path with an unknown extension or an unwritable place."""
    from wheelhop.model.files import check_writable

    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in _FORMATS:
        raise ParameterError("figure", str(path), f"extension must be one of {', '.join(sorted(_FORMATS))}")
    check_writable(path)


# -- statics -------------------------------------------------------------------------------------


@checked()
def statics_figure(params: Parameters, structure: Structure, state: StaticState) -> Figure:
    """Static beam shape w0(x) (Eq. 37) and the pressure over the static patch (Eqs. 4-7), drawn
    a little beyond the patch so that its edges show (a uniform law drops to zero there)."""
    fig = new_figure(11, 4)
    (ax_beam, ax_patch) = fig.subplots(1, 2)
    L = params.road.L
    x = np.linspace(0.0, L, 801)
    ax_beam.plot(x, 1e3 * state.w0(x), color="C0")
    ax_beam.invert_yaxis()
    ax_beam.axvline(L / 2, color="0.6", lw=0.8, ls=":")
    ax_beam.text(L / 2, 0.02, " tyre at L/2", transform=ax_beam.get_xaxis_transform(), fontsize=8, color="0.4")
    ax_beam.set_xlabel(label("position along the beam x", "m"))
    ax_beam.set_ylabel(label("static deflection $w_0$ (down +)", MM))
    title(ax_beam, f"static road deflection, {structure.N}-mode Galerkin shape (Eq. 37)")
    law = pressure_law(structure.pressure_law)
    half = state.dC0 / 2
    xi = np.linspace(-1.25 * half, 1.25 * half, 1001)
    inside = np.abs(xi) <= half
    P = state.Q0 / (law.I0(state.dC0) * params.vehicle.bL)
    p = np.where(inside, P * law.shape(np.clip(xi, -half, half), state.dC0), 0.0)
    ax_patch.plot(1e3 * xi, 1e-3 * p, color="C1", drawstyle="default")
    for edge in (-half, half):
        ax_patch.axvline(1e3 * edge, color="0.5", ls="--", lw=0.8)
    ax_patch.text(1e3 * half, 1.0, " patch edge", transform=ax_patch.get_xaxis_transform(), fontsize=8, color="0.4", va="top")
    ax_patch.set_xlabel(label("distance from the patch centre", MM))
    ax_patch.set_ylabel(label("contact pressure p", "kPa"))
    title(ax_patch, f"{law.name} pressure law, static patch length {1e3 * state.dC0:.1f} mm")
    return fig


# -- time histories --------------------------------------------------------------------------------


def _shade_flight(ax, result: SimulationResult) -> None:
    """Shade the flight intervals of ``result``."""
    t = result.switches
    starts = [e.t for e in t if e.name == "lift-off"]
    ends = [e.t for e in t if e.name == "touch-down"]
    for k, start in enumerate(starts):
        end = next((e for e in ends if e > start), result.t[-1])
        ax.axvspan(start, end, color="C3", alpha=0.15, lw=0, label="flight (no contact)" if k == 0 else None)


@checked()
def time_histories(axes, results: dict[str, SimulationResult], window: tuple[float, float] | None = None, what: str | None = None,
                   colors: dict[str, str] | None = None) -> None:  # fmt: skip
    """Body acceleration and tyre force over time on two axes (the paper's Figs. 7 and 8 for
    its bump), flight shaded; y-limits fit the window and leave out isolated spikes (noted). The
    lines carry their labels; the caller draws one legend for the figure. ``what`` prefixes the
    panel titles."""
    ax_acc, ax_Q = axes
    for k, (name, r) in enumerate(results.items()):
        color = (colors or {}).get(name, f"C{k}")
        ax_acc.plot(r.t, r.body_acc, lw=1.0, color=color, label=name)
        ax_Q.plot(r.t, 1e-3 * r.Q, lw=1.0, color=color, label=name)
    first = next((r for r in results.values() if r.switches), None)
    if first is not None:  # the first run with switches
        _shade_flight(ax_acc, first)
        _shade_flight(ax_Q, first)
    prefix = f"{what}: " if what else ""
    ax_acc.set_ylabel(label("body acceleration (down +)", ACC))
    title(ax_acc, prefix + "body acceleration")
    ax_Q.set_ylabel(label("tyre force Q", FORCE_KN))
    title(ax_Q, prefix + "tyre force")
    for ax, signal, u in ((ax_acc, lambda r: r.body_acc, ACC), (ax_Q, lambda r: 1e-3 * r.Q, FORCE_KN)):
        ax.set_xlabel(label("time t", "s"))
        if window:
            ax.set_xlim(*window)
        robust_ylim(ax, [signal(r)[_inside(r.t, window)] for r in results.values()], unit=u)


@checked()
def describe_run(result: SimulationResult, figures: bool = True) -> str:
    """What was run, for a title: road, speed, modes (and the paper's figures where they apply)."""
    road = result.road.get("road", "road")
    text = f"{road} at {to_kmh(result.scenario.V):g} km/h, N = {result.structure.N}"
    return text + " (the paper's Figs. 7-8)" if figures and _is_papers_case(result) else text


def _is_papers_case(result: SimulationResult) -> bool:
    from wheelhop.model.scenario import Scenario

    return result.road == Scenario(V=result.scenario.V).profile.describe()


def _inside(t: np.ndarray, window: tuple[float, float] | None) -> np.ndarray:
    return np.ones(t.size, dtype=bool) if window is None else (t >= window[0]) & (t <= window[1])


#: Time shown before the first road feature or switch, and after the last [s].
LEAD, SETTLE = 0.2, 1.2


@checked()
def activity_window(results: list[SimulationResult]) -> tuple[float, float]:
    """The time window worth showing [s]: from just before the road's first kink or the first
    switch to the response's settling after the last, where the road is flat outside its
    features (bumps, potholes, steps); the whole run otherwise (sines, random and measured
    roads)."""
    first = results[0]
    scenario, tmax = first.scenario, float(first.t[-1])
    kinks = scenario.kink_times()
    marks = kinks + [e.t for r in results for e in r.switches]
    if not kinks or not marks:
        return 0.0, tmax
    xi = scenario.V * np.linspace(max(kinks), tmax, 400)[1:]
    if np.max(np.abs(scenario.profile.slope_at(xi)), initial=0.0) > 1e-12:
        return 0.0, tmax  # the road goes on varying after its last kink
    return max(0.0, min(marks) - LEAD), min(tmax, max(marks) + SETTLE)


@checked()
def road_field(ax, result: SimulationResult, window: tuple[float, float] | None = None):
    """The road deflection w(x, t) as an image (x along the beam, t up)."""
    x, w = result.beam_field(points=201)
    keep = slice(None) if window is None else (result.t >= window[0]) & (result.t <= window[1])
    t = result.t[keep]
    image = ax.pcolormesh(x, t, 1e3 * w[:, keep].T, shading="auto", cmap="viridis", rasterized=True)
    ax.set_xlabel(label("position along the beam x", "m"))
    ax.set_ylabel(label("time t", "s"))
    title(ax, f"road deflection w(x, t), {plural(result.structure.N, 'beam mode')}")
    ax.figure.colorbar(image, ax=ax, label=label("road deflection w (down +)", MM))
    return image


@checked()
def simulation_figure(result: SimulationResult, bonded: SimulationResult | None = None) -> Figure:
    """Figs. 7 and 8 (with and without loss of contact, flight shaded) and w(x, t)."""
    fig = new_figure(16, 4.8)
    axes = fig.subplots(1, 3)
    runs = {f"{result.contact} contact": result}
    if bonded is not None and bonded is not result:
        runs["no loss of contact (bonded)"] = bonded
    window = activity_window(list(runs.values()))
    time_histories(axes[:2], runs, window)
    if result.structure.N:
        road_field(axes[2], result, window)
    else:
        keep = _inside(result.t, window)
        axes[2].plot(result.t, 1e3 * (result.q[:, 0] - result.q[:, 1]), color="C2", label="suspension travel u1 - u2")
        axes[2].plot(result.t, 1e3 * result.dz, color="C4", label="tyre deflection")
        axes[2].set_xlim(*window)
        robust_ylim(axes[2], [1e3 * (result.q[keep, 0] - result.q[keep, 1]), 1e3 * result.dz[keep]], unit=MM)
        axes[2].set_xlabel(label("time t", "s"))
        axes[2].set_ylabel(label("displacement", MM))
        title(axes[2], "travel and tyre deflection (rigid road, N = 0)")
    suptitle(fig, describe_run(result))
    figure_legend(fig, list(axes))
    return fig


# -- Table 1 ---------------------------------------------------------------------------------------

#: Table 1's series: key suffix -> (label, colour, marker style); the time histories use the same labels.
_YES, _YES_RULE, _YES_PAPER = (
    "with loss of contact: wheelhop (unilateral)",
    "with loss of contact: wheelhop (paper's rule)",
    "with loss of contact: paper",
)
_NO, _NO_PAPER = "without loss of contact: wheelhop (bonded)", "without loss of contact: paper"


@checked()
def table1_figure(rows, highlight_kmh: float = 15.0) -> Figure:
    """Table 1 against speed, and Figs. 7-8 at ``highlight_kmh``, with one legend."""
    fig = new_figure(16, 9.5)
    grid = fig.add_gridspec(2, 6)
    ax_acc, ax_Q, ax_t = (fig.add_subplot(grid[0, 2 * i : 2 * i + 2]) for i in range(3))
    speeds = [r.paper.speed_kmh for r in rows]
    d = [r.as_dict() for r in rows]
    for ax, key, quantity, u, scale in ((ax_acc, "acc_rms", "body acceleration RMS", ACC, 1.0), (ax_Q, "Q_rms", "tyre force RMS", FORCE_KN, 1e-3)):
        # in the legend's order (filled column by column): with loss of contact above, without below
        ax.plot(speeds, [scale * x[f"{key}_yes"] for x in d], "o-", color="C0", label=_YES)
        ax.plot(speeds, [scale * x[f"{key}_no"] for x in d], "o-", color="C1", label=_NO)
        ax.plot(speeds, [scale * x["paper"][f"{key}_yes"] for x in d], "s--", color="C0", mfc="none", label=_YES_PAPER)
        ax.plot(speeds, [scale * x["paper"][f"{key}_no"] for x in d], "s--", color="C1", mfc="none", label=_NO_PAPER)
        ax.plot(speeds, [scale * x[f"{key}_yes_paper_rule"] for x in d], "^-", color="C2", label=_YES_RULE)
        ax.set_ylabel(label(quantity, u))
        title(ax, f"Table 1: {quantity}")
    ax_t.plot(speeds, [x["t_lc"] for x in d], "o-", color="C0", label=_YES)
    ax_t.plot(speeds, [x["t_lc_paper_rule"] for x in d], "^-", color="C2", label=_YES_RULE)
    ax_t.plot(speeds, [x["paper"]["t_lc"] for x in d], "s--", color="C0", mfc="none", label=_YES_PAPER)
    ax_t.set_ylabel(label("time without contact $T_{LC}$", "s"))
    title(ax_t, "Table 1: time without contact")
    for ax in (ax_acc, ax_Q, ax_t):
        ax.set_xlabel(label("speed V", "km/h"))
    pick = min(rows, key=lambda r: abs(r.paper.speed_kmh - highlight_kmh))
    axes = [fig.add_subplot(grid[1, 0:3]), fig.add_subplot(grid[1, 3:6])]
    time_histories(axes, {_YES: pick.yes, _NO: pick.no}, activity_window([pick.yes, pick.no]), f"Figs. 7-8 at {pick.paper.speed_kmh:g} km/h",
                   colors={_YES: "C0", _NO: "C1"})  # fmt: skip
    figure_legend(fig, [ax_acc, *axes], ncols=3)
    return fig


# -- convergence -----------------------------------------------------------------------------------


@checked()
def convergence_figure(rows: list[dict], reference: int, paper_N: int) -> Figure:
    """T_LC against the number of beam modes N, and the RMS values' relative change from the
    reference N, with and without loss of contact on one scale each (the reference values in the
    panel titles), one legend."""
    fig = new_figure(15, 4.6)
    axes = fig.subplots(1, 3)
    N = [r["N"] for r in rows]
    ref = next(r for r in rows if r["N"] == reference)
    corrected = "t_lc_sc" in rows[0]
    series = (("", "o-", "C0", "with loss of contact"), ("_no", "s-", "C1", "without loss of contact (bonded)"))
    series += (("_sc", "^--", "C2", "with loss of contact, static correction"),) if corrected else ()
    for suffix, marker, color, name in series:
        if suffix != "_no":
            axes[0].plot(N, [r[f"t_lc{suffix}"] for r in rows], marker, color=color, label=name)
    axes[0].set_ylabel(label("time without contact $T_{LC}$", "s"))
    title(axes[0], "time without contact")
    for ax, key, quantity, u, scale in (
        (axes[1], "acc_rms", "body acceleration RMS", ACC, 1.0),
        (axes[2], "Q_rms", "tyre force RMS", FORCE_KN, 1e-3),
    ):
        values = []
        for (suffix, marker, color, name), short in zip(series, ("unilateral", "bonded", "corrected")):
            base = key if suffix == "_sc" else f"{key}{suffix}"  # the correction against the uncorrected reference
            change = [100.0 * (r[f"{key}{suffix}"] / ref[base] - 1.0) for r in rows]
            ax.plot(N, change, marker, color=color, label=name)
            values.append(f"{scale * ref[f'{key}{suffix}']:.5g} {short}")
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_ylabel(label(f"change from N = {reference}", "%"))
        title(ax, f"{quantity}\nat N = {reference}: {', '.join(values)} [{u}]")
    for ax in axes:
        ax.axvline(paper_N, color="0.5", ls=":", label=f"the paper's N = {paper_N}")
        ax.set_xlabel(label("number of beam modes N", "-"))
        integer_ticks(ax.xaxis)
    suptitle(fig, f"convergence in the number of beam modes (reference N = {reference})")
    figure_legend(fig, [axes[1]])
    return fig


# -- linear analysis -------------------------------------------------------------------------------


@checked()
def bode_figure(f_hz: np.ndarray, responses: dict[str, dict[str, np.ndarray]], speed: float) -> Figure:
    """Magnitude and phase from road height to each output, the systems overlaid; the top axis
    gives the road wavelength at ``speed`` [m/s]."""
    from wheelhop.analysis.studies.frequency import UNITS

    outputs = list(next(iter(responses.values())))
    fig = new_figure(4.2 * len(outputs), 7.4)
    axes = fig.subplots(2, len(outputs), sharex=True, squeeze=False)
    for j, out in enumerate(outputs):
        for k, (name, resp) in enumerate(responses.items()):
            H = resp[out]
            axes[0, j].loglog(f_hz, np.abs(H), color=f"C{k}", lw=1.2, label=name)
            axes[1, j].semilogx(f_hz, np.degrees(np.unwrap(np.angle(H))), color=f"C{k}", lw=1.2)
        title(axes[0, j], f"road height to {words(out)}")
        axes[0, j].set_ylabel(label("gain |H|", UNITS.get(out, unit(out) + "/m").replace("^2", "²")))
        axes[1, j].set_ylabel(label("phase", "deg"))
        axes[1, j].set_xlabel(label("frequency f", "Hz"))
        top = axes[0, j].secondary_xaxis("top", functions=(lambda f: speed / np.maximum(f, 1e-12), lambda lam: speed / np.maximum(lam, 1e-12)))
        top.set_xlabel(label(f"road wavelength at {to_kmh(speed):.0f} km/h", "m"))
        top.xaxis.set_minor_locator(NullLocator())  # minor ticks on log axes cost most of the drawing; the decades suffice here
        axes[0, j].yaxis.set_minor_locator(NullLocator())
    figure_legend(fig, [axes[0, 0]])
    return fig


@checked()
def random_road_figure(params: Parameters, structure: Structure, road, study: dict) -> Figure:
    """Response PSDs of the linear model on an ISO 8608 road (band edges and the vehicle's two
    modes marked), and how far the Lyapunov and Monte Carlo RMS values are from the exact band
    integral."""
    from wheelhop.analysis.studies.random_road import response_psd
    from wheelhop.model.linearise import linearise, mechanical_part

    sys = linearise(params, structure)
    lo, hi = road.band_hz
    f = np.geomspace(lo / 2, hi * 2, 1200)
    psd = response_psd(sys, road, f, ("body_acc", "Q_dyn"))
    fig = new_figure(15, 4.6)
    axes = fig.subplots(1, 3)
    poles = np.linalg.eigvals(mechanical_part(sys))
    freqs = np.abs(poles[poles.imag > 0]) / (2 * np.pi)  # the oscillating modes (the wheel hop is overdamped by c2)
    freqs = np.sort(freqs[(freqs >= f[0]) & (freqs <= f[-1])])
    for ax, key, u in ((axes[0], "body_acc", "(m/s²)²/Hz"), (axes[1], "Q_dyn", "N²/Hz")):
        positive = psd[key] > 0
        ax.loglog(f[positive], psd[key][positive], color="C0", label="response PSD (linear model)")
        for edge in (lo, hi):
            ax.axvline(edge, color="0.3", ls="--", lw=0.9)
        for k, fm in enumerate(freqs):
            ax.axvline(fm, color="C3", ls=":", lw=0.9, label="natural frequencies (oscillating modes)" if k == 0 else None)
        ax.plot([], [], color="0.3", ls="--", lw=0.9, label=f"ISO 8608 band {lo:.3g}-{hi:.3g} Hz")
        top = float(psd[key][positive].max()) if positive.any() else 1.0
        ax.set_ylim(top * 1e-6, top * 3)
        ax.set_xlim(f[0], f[-1])
        ax.yaxis.set_minor_locator(NullLocator())
        ax.set_xlabel(label("frequency f", "Hz"))
        ax.set_ylabel(label("power spectral density", u))
        title(ax, f"{words(key)}")
    mc = study["monte_carlo"]
    keys = ["body_acc", "Q_dyn"]
    x = np.arange(2)
    band = study["rms_band_integral"]
    ly = [100.0 * (study["rms_lyapunov"][k] / band[k] - 1.0) for k in keys]
    sim = [100.0 * (mc["rms_bonded"][k] / band[k] - 1.0) for k in keys]
    err = [100.0 * (mc["rms_bonded_sem"][k] or 0.0) / band[k] for k in keys]
    axes[2].bar(x - 0.2, ly, 0.4, color="C1", label="RMS: Lyapunov equation")
    axes[2].bar(x + 0.2, sim, 0.4, yerr=err, capsize=3, color="C2", label=f"RMS: Monte Carlo, {plural(mc['runs'], 'run')} (+- 1 standard error)")
    axes[2].axhline(0.0, color="0.3", lw=0.8)
    axes[2].set_xticks(x, [words(k) for k in keys])
    axes[2].set_xlabel("output")
    axes[2].set_ylabel(label("RMS: difference from the exact band integral", "%"))
    flight = mc["flight_fraction"]
    title(axes[2], f"probability of Q < 0: {study['p_loss_of_contact']:.3f}; simulated flight fraction {'-' if flight is None else f'{flight:.3f}'}")
    suptitle(fig, f"ISO 8608 class {study['class']} road at {study['speed_kmh']:g} km/h, {plural(structure.N, 'beam mode')}")
    figure_legend(fig, list(axes))
    return fig


@checked()
def modes_figure(found: list, state: object) -> Figure:
    """The poles in the complex plane, one legend entry per pole, and each mode's shape over the
    coordinates (normalised to a largest entry of 1, signs kept)."""
    fig = new_figure(14, 5.2)
    ax_poles, ax_shapes = fig.subplots(1, 2, width_ratios=[0.8, 1.0])
    for k, m in enumerate(found):
        lam = m.eigenvalue
        ax_poles.plot(lam.real, abs(lam.imag) / (2 * np.pi), "x" if m.real else "o", ms=8, mew=2, color=f"C{k % 10}", label=_mode_name(m))
    ax_poles.set_xscale("symlog", linthresh=1.0)
    ax_poles.set_xlabel(label(r"real part of the eigenvalue, Re $\lambda$", "1/s"))
    ax_poles.set_ylabel(label(r"damped frequency, Im $\lambda$ / 2$\pi$", "Hz"))
    title(ax_poles, "poles (x: real pole, o: complex pair)")
    legend_outside(ax_poles)
    coordinates = list(found[0].shape) if found else []
    shapes = np.array([[m.shape[c] for c in coordinates] for m in found]).reshape(len(found), len(coordinates))
    image = ax_shapes.imshow(shapes, cmap="RdBu_r", vmin=-1.0, vmax=1.0, aspect="auto")
    if shapes.size <= 120:
        for (i, j), v in np.ndenumerate(shapes):
            ax_shapes.text(
                j, i, f"{0.0 if abs(v) < 0.005 else v:.2f}", ha="center", va="center", fontsize=7, color="white" if abs(v) > 0.6 else "black"
            )
    ax_shapes.set_xticks(range(len(coordinates)), [_coordinate_name(c) for c in coordinates], rotation=45 if len(coordinates) > 6 else 0,
                         ha="right" if len(coordinates) > 6 else "center", fontsize=8)  # fmt: skip
    ax_shapes.set_yticks(range(len(found)), [_mode_name(m, short=True) for m in found], fontsize=8)
    for tick, k in zip(ax_shapes.get_yticklabels(), range(len(found))):
        tick.set_color(f"C{k % 10}")
    ax_shapes.set_xlabel("coordinate")
    ax_shapes.set_ylabel("mode")
    title(ax_shapes, "mode shapes (largest entry 1, signs kept)")
    fig.colorbar(image, ax=ax_shapes, label=label("mode shape entry", "-"))
    beams = sum(1 for c in coordinates if c[:1] == "T" and c[1:].isdigit())
    suptitle(fig, f"modes of the linear model ({getattr(state, 'label', state)}), {plural(beams, 'beam mode')}")
    return fig


def _mode_name(m, short: bool = False) -> str:  # type: ignore[no-untyped-def]
    """A mode's legend entry, distinct for each pole: its label and frequency or time constant."""
    if m.f_hz is not None:
        return f"{m.label}, {m.f_hz:.3g} Hz" if short else f"{m.label}: {m.f_hz:.3g} Hz, damping ratio {m.zeta:.2g}"
    if m.time_constant_s is not None:
        return f"{m.label}, {1e3 * m.time_constant_s:.3g} ms" if short else f"{m.label}: real pole, time constant {1e3 * m.time_constant_s:.3g} ms"
    return f"{m.label}, pole at 0"


def _coordinate_name(c: str) -> str:
    return {"u1": "body u1", "u2": "wheel u2"}.get(c, f"beam mode {c[1:]}" if c.startswith("T") and c[1:].isdigit() else c)


# -- studies over parameters -----------------------------------------------------------------------


@checked()
def preview_figure(runs: dict[str, SimulationResult]) -> Figure:
    """Body acceleration, tyre force and actuator force over time for each controller, from
    where the first controller starts to act (previewing the road) to the response's settling."""
    fig = new_figure(11, 9.5)
    axes = fig.subplots(3, 1, sharex=True)
    lo, hi = activity_window(list(runs.values()))
    acting = [r.t[np.argmax(np.abs(r.u) > 0.01 * np.abs(r.u).max())] for r in runs.values() if np.abs(r.u).max() > 0]
    window = (max(0.0, min([lo, *acting]) - 0.05), hi)
    signals = (lambda r: r.body_acc, lambda r: 1e-3 * r.Q, lambda r: 1e-3 * r.u)
    for k, (name, r) in enumerate(runs.items()):
        for ax, signal in zip(axes, signals):
            ax.plot(r.t, signal(r), lw=1.0, color=f"C{k}", label=name)
    axes[0].set_ylabel(label("body acceleration", ACC))
    axes[1].set_ylabel(label("tyre force Q", FORCE_KN))
    axes[2].set_ylabel(label("actuator force u", FORCE_KN))
    axes[2].set_xlabel(label("time t", "s"))
    for ax, signal, u in zip(axes, signals, (ACC, FORCE_KN, FORCE_KN)):
        ax.set_xlim(*window)
        robust_ylim(ax, [signal(r)[_inside(r.t, window)] for r in runs.values()], unit=u)
    suptitle(fig, f"preview control: {describe_run(next(iter(runs.values())), figures=False)}")
    figure_legend(fig, [axes[0]], where="lower", ncols=min(len(runs), 8))
    return fig


@checked()
def liftoff_map_figure(found: dict) -> Figure:
    """T_LC and the number of lift-offs (a discrete colour bar) over (speed, parameter), with the
    onset found at each speed as points (a triangle at the top: lift-off over the whole range;
    none: no lift-off in it); one legend below the maps."""
    from matplotlib.colors import BoundaryNorm

    speeds = np.array(found["speeds_kmh"])
    values = np.array(found["values"])
    name = found["name"]
    u = found.get("unit", "-") or "-"
    keys = ("t_lc", "lift_offs", *(("first_lift_off_axle",) if "first_lift_off_axle" in found else ()))  # a vehicle with axles: which leaves first
    fig = new_figure(6.5 * len(keys), 5.2)
    axes = fig.subplots(1, len(keys))
    onset = [(o["speed_kmh"], o["onset"]) for o in found["onset"] if o["onset"] is not None]
    whole = [o["speed_kmh"] for o in found["onset"] if o["onset"] is None and o["note"].startswith("lift-off across")]
    integer = found["tolerance"] == 1 and np.issubdtype(values.dtype, np.integer)
    how = "the first integer" if integer else f"bisection to {found['tolerance']:g} {u}"
    for ax, key in zip(axes, keys):
        data = np.array([[np.nan if x is None else x for x in row] for row in found[key]], dtype=float)
        if key == "first_lift_off_axle":
            top = int(np.nanmax(data)) if np.isfinite(data).any() else 1
            cmap = _colormap("viridis", top)
            image = ax.pcolormesh(speeds, values, data, shading="nearest", cmap=cmap, norm=BoundaryNorm(np.arange(0.5, top + 1.5), cmap.N))
            fig.colorbar(image, ax=ax, label=label("first axle to lift off (1: the front)", "-"), ticks=range(1, top + 1))
        elif key == "lift_offs":
            top = int(np.nanmax(data)) if np.isfinite(data).any() else 0
            cmap = _colormap("magma", top + 1)
            image = ax.pcolormesh(speeds, values, data, shading="nearest", cmap=cmap, norm=BoundaryNorm(np.arange(-0.5, top + 1.5), cmap.N))
            fig.colorbar(image, ax=ax, label=axis_label(key), ticks=range(top + 1))
        else:
            image = ax.pcolormesh(speeds, values, data, shading="nearest", cmap="magma")
            fig.colorbar(image, ax=ax, label=label("time without contact $T_{LC}$", "s"))
        if onset:
            ax.plot(*zip(*onset), "co", ms=6, mec="k", label=f"onset of lift-off at each speed ({how})")
        if whole:
            ax.plot(whole, [values.max()] * len(whole), "c^", ms=7, mec="k", label="lift-off over the whole range")
        ax.set_xlabel(label("speed V", "km/h"))
        ax.set_ylabel(axis_label(name))
        if integer:
            integer_ticks(ax.yaxis)
        title(ax, f"{'first axle to lift off' if key == 'first_lift_off_axle' else words(key)} over speed and {words(name)}")
        if len(speeds) <= 12:
            ax.set_xticks(speeds)
    figure_legend(fig, list(axes))
    return fig


def _colormap(name: str, n: int):  # type: ignore[no-untyped-def]
    from matplotlib import colormaps

    return colormaps[name].resampled(max(n, 1))


@checked()
def iri_figure(result, profile: tuple[np.ndarray, np.ndarray] | None = None) -> Figure:
    """The profile (where given: distance [m], height [m]) above the rectified slope along it and
    the IRI of each segment."""
    fig = new_figure(11, 6.6 if profile is not None else 4.2)
    if profile is not None:
        ax_profile, ax = fig.subplots(2, 1, sharex=True)
        d, z = (np.asarray(a, dtype=float) for a in profile)
        ax_profile.plot(d, 1e3 * z, lw=0.7, color="0.2")
        ax_profile.set_ylabel(label("profile height", MM))
        title(ax_profile, "measured profile")
    else:
        ax = fig.subplots()
    ax.plot(result.position, 1e3 * result.rectified_slope, lw=0.6, color="0.5", label="rectified slope of the golden car")
    for s in result.segments:
        ax.hlines(s["iri"], s["start_m"], s["end_m"], color="C3", lw=2)
    ax.axhline(result.iri, color="C0", ls="--", label=f"IRI = {result.iri:.3f} m/km over {result.length:.0f} m")
    if result.segments:
        ax.plot([], [], color="C3", lw=2, label="IRI of each segment")
    ax.set_xlim(result.position[0] if result.position.size else 0, result.position[-1] if result.position.size else 1)
    ax.set_ylim(bottom=0)  # a rectified slope: >= 0 by definition
    ax.set_xlabel(label("distance", "m"))
    ax.set_ylabel(label("rectified slope, IRI", "m/km"))
    title(ax, "International Roughness Index (ASTM E1926)")
    legend_outside(ax)
    return fig


#: Up to this many values of a sweep's second quantity are drawn as one line each; more, as colours.
SWEEP_SERIES = 8


@checked()
def sweep_figure(rows: list[dict], names: list[str]) -> Figure:
    """Each result column against the first varied quantity; the second (where varied) as one
    line per value (up to :data:`SWEEP_SERIES` values, a choice such as the pressure law by its
    names) or as the colour of each point (one colour bar); failed runs marked."""
    from matplotlib.colors import Normalize

    fig = new_figure(15, 4.8)
    axes = fig.subplots(1, 3)
    ok = [r for r in rows if r.get("status") == "ok"]
    bad = [r for r in rows if r.get("status") == "failed"]
    first = names[0]
    x, x_names = _coded([r[first] for r in ok + bad])
    x_ok, x_bad = x[: len(ok)], x[len(ok) :]
    c = c_names = levels = colour = None
    if len(names) > 1 and ok:
        c, c_names = _coded([r[names[1]] for r in ok])
        levels = np.unique(c) if c_names or np.unique(c).size <= SWEEP_SERIES else None
    for ax, key, scale, u in zip(axes, ("acc_rms", "Q_rms", "t_lc"), (1.0, 1e-3, 1.0), (ACC, FORCE_KN, "s")):
        y = np.array([scale * float(r[key]) for r in ok])
        if levels is not None:
            for k, level in enumerate(levels):
                sel = np.nonzero(c == level)[0]
                sel = sel[np.argsort(x_ok[sel], kind="stable")]
                ax.plot(x_ok[sel], y[sel], "o-", ms=4, lw=1, color=f"C{k % 10}", label=_level(names[1], level, c_names))
        elif c is not None:
            colour = ax.scatter(x_ok, y, c=c, norm=Normalize(float(c.min()), float(c.max())), s=16, cmap="viridis")
        else:
            order = np.argsort(x_ok, kind="stable")
            ax.plot(x_ok[order], y[order], "o-", ms=4, lw=1, color="C0")
        for k, xb in enumerate(x_bad):
            ax.axvline(xb, color="C3", lw=0.6, alpha=0.6, label="failed run" if k == 0 else None)
        if x_names:
            ax.set_xticks(range(len(x_names)), x_names)
        elif is_count(first):
            integer_ticks(ax.xaxis)
        ax.set_xlabel(axis_label(first))
        ax.set_ylabel(label(words(key), u))
        title(ax, words(key))
    if colour is not None:
        fig.colorbar(colour, ax=list(axes), label=axis_label(names[1]))
    figure_legend(fig, [axes[0]], ncols=min(SWEEP_SERIES // 2, 4) + 1)
    failed = f", {len(bad)} failed (red lines)" if bad else ""
    suptitle(fig, f"sweep over {' and '.join(words(n) for n in names)}: {plural(len(ok), 'run')}{failed}")
    return fig


def _level(name: str, value: float, names: list[str] | None) -> str:
    """A legend entry for one value of a swept quantity: ``"tyre damping c_2 = 30000 N s/m"``."""
    if names:
        return f"{words(name)}: {names[int(value)]}"
    u = unit(name)
    return f"{words(name)} = {value:g}" + ("" if u == "-" else f" {u}")


def _coded(values: list) -> tuple[np.ndarray, list[str] | None]:
    """Numbers as floats (names None); names (a choice field) as their index among the sorted names."""
    try:
        return np.array([float(v) for v in values]), None
    except ValueError:
        names = sorted({str(v) for v in values})
        return np.array([float(names.index(str(v))) for v in values]), names


@checked()
def matrices_figure(params: Parameters, structure: Structure) -> Figure:
    """The static M, C and K of Eqs. (31)-(34), each entry with its sign (a symmetric logarithmic
    colour scale: zero white)."""
    from wheelhop.model.export import static_matrices

    data = static_matrices(params, structure)
    n = data["M"].shape[0]
    labels = ["u1", "u2"] + [f"T{k}" for k in range(1, n - 1)]
    return _matrix_panels(data, labels, "static matrices of Eqs. (31)-(34), signed, on a logarithmic colour scale (blank: zero)", "kg")


@checked()
def axle_matrices_figure(vehicle: Any) -> Figure:
    """The M, C and K of a vehicle with axles on a flat rigid road, every tyre in contact
    (:func:`~wheelhop.model.axle_export.numeric_matrices`), as :func:`matrices_figure` draws the
    quarter car's: the bodies' coordinates (bounce [m], pitch [rad]) then each axle's, front first."""
    from wheelhop.model.axle_export import numeric_matrices

    data = numeric_matrices(vehicle)
    n = data["M"].shape[0]
    words = {"z": "bounce z", "theta": "pitch", "theta_trailer": "trailer pitch"}
    labels = [words.get(name, f"axle {int(name[2:]) + 1} u" if name.startswith("u_") else name) for name in type(vehicle).crossing_states[:n]]
    return _matrix_panels(data, labels, "matrices of the vehicle with axles, tyres in contact, signed, on a logarithmic colour scale (blank: zero)",
                          "kg or kg m^2")  # fmt: skip


def _matrix_panels(data: dict[str, np.ndarray], labels: list[str], heading: str, mass_unit: str) -> Figure:
    from matplotlib.colors import SymLogNorm

    fig = new_figure(15, 4.8)
    axes = fig.subplots(1, 3)
    n = data["M"].shape[0]
    names = {"M": ("mass matrix M", mass_unit), "C": ("damping matrix C", "N s/m"), "K": ("stiffness matrix K", "N/m")}
    for ax, key in zip(axes, ("M", "C", "K")):
        mat = np.asarray(data[key], dtype=float)
        top = float(np.max(np.abs(mat))) or 1.0
        nonzero = np.abs(mat[mat != 0])
        linthresh = max(float(nonzero.min()) if nonzero.size else top, 1e-6 * top)
        shown = np.where(mat == 0, np.nan, mat)
        image = ax.imshow(shown, cmap="RdBu_r", norm=SymLogNorm(linthresh=linthresh, vmin=-top, vmax=top))
        fig.colorbar(image, ax=ax, label=label(f"entry of {key}", names[key][1]))
        if n <= 6:
            for (i, j), v in np.ndenumerate(mat):
                if v:
                    ax.text(j, i, f"{v:.3g}", ha="center", va="center", fontsize=7, color="white" if abs(v) > 0.3 * top else "black")
        ax.set_xticks(range(n), labels, fontsize=7)
        ax.set_yticks(range(n), labels, fontsize=7)
        ax.set_xlabel("coordinate (column)")
        ax.set_ylabel("coordinate (row)")
        title(ax, f"{names[key][0]} at the static state")
    suptitle(fig, heading)
    return fig
