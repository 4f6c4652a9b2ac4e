"""Matplotlib figures of wheelhop's results. Every function returns a :class:`matplotlib.figure.Figure`
(made without pyplot, so no backend is chosen and no global figure is kept); :func:`save_figure`
writes one atomically."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.files import write_with_atomic
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters, to_kmh
from wheelhop.model.physics.pressure import pressure_law
from wheelhop.model.physics.statics import StaticState
from wheelhop.model.solvers.result import SimulationResult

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
def statics_figure(params: Parameters, structure: Structure, state: StaticState) -> Figure:
    """Static beam shape w0(x) (Eq. 37) and the pressure over the static patch (Eqs. 4-7)."""
    fig = Figure(figsize=(11, 4))
    (ax_beam, ax_patch) = fig.subplots(1, 2)
    L = params.road.L
    x = np.linspace(0.0, L, 801)
    ax_beam.plot(x, 1e3 * state.w0(x), color="C0")
    ax_beam.invert_yaxis()
    ax_beam.axvline(L / 2, color="0.6", lw=0.8, ls=":")
    ax_beam.set_xlabel("x [m]")
    ax_beam.set_ylabel("w0(x) [mm], positive down")
    ax_beam.set_title(f"Static road deflection: the {structure.N}-mode Galerkin shape (Eq. 37, truncated)")
    law = pressure_law(structure.pressure_law)
    xi = np.linspace(-state.dC0 / 2, state.dC0 / 2, 201)
    P = state.Q0 / (law.I0(state.dC0) * params.vehicle.bL)
    ax_patch.plot(1e3 * xi, 1e-3 * P * law.shape(xi, state.dC0), color="C1")
    ax_patch.set_xlabel("distance from patch centre [mm]")
    ax_patch.set_ylabel("contact pressure p [kPa]")
    ax_patch.set_title(f"'{law.name}' law, dC0 = {1e3 * state.dC0:.1f} mm")
    ax_patch.set_ylim(bottom=0.0)
    fig.tight_layout()
    return fig


def _shade_flight(ax, result: SimulationResult) -> None:
    """Shade the flight intervals of ``result``."""
    t = result.switches
    starts = [e.t for e in t if e.name == "lift-off"]
    ends = [e.t for e in t if e.name == "touch-down"]
    for k, start in enumerate(starts):
        end = next((e for e in ends if e > start), result.t[-1])
        ax.axvspan(start, end, color="C3", alpha=0.15, lw=0, label="flight" if k == 0 else None)


@checked()
def time_histories(axes, results: dict[str, SimulationResult], window: tuple[float, float] | None = None, what: str | None = None) -> None:
    """Body acceleration and tyre force over time on two axes (the paper's Figs. 7 and 8 for
    its bump), flight shaded; y-limits fit the window and leave out isolated spikes (noted)."""
    ax_acc, ax_Q = axes
    shaded = False
    for k, (label, r) in enumerate(results.items()):
        ax_acc.plot(r.t, r.body_acc, lw=1.0, color=f"C{k}", label=label)
        ax_Q.plot(r.t, 1e-3 * r.Q, lw=1.0, color=f"C{k}", label=label)
        if r.switches and not shaded:
            _shade_flight(ax_acc, r)
            _shade_flight(ax_Q, r)
            shaded = True
    what = what or describe_run(next(iter(results.values())))
    ax_acc.set_ylabel("body acceleration d2u1/dt2 [m/s^2] (down +)")
    ax_acc.set_title(f"body acceleration: {what}", fontsize=10)
    ax_Q.set_ylabel("tyre force Q [kN]")
    ax_Q.set_title(f"tyre force: {what}", fontsize=10)
    for ax, signal in ((ax_acc, lambda r: r.body_acc), (ax_Q, lambda r: 1e-3 * r.Q)):
        ax.set_xlabel("t [s]")
        ax.legend(loc="upper right", fontsize=8)
        if window:
            ax.set_xlim(*window)
        robust_ylim(ax, [signal(r)[_inside(r.t, window)] for r in results.values()])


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
def robust_ylim(ax, arrays: list[np.ndarray], pad: float = 0.08) -> None:
    """y-limits that fit the data, except that isolated spikes (beyond the 0.5-99.5 %
    percentiles by more than half their span: a tyre-force jump at a road kink) are cut off and
    their extreme written in the corner."""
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
    if lo != lo_f:
        cut.append(f"min {lo_f:.4g}")
    if hi != hi_f:
        cut.append(f"max {hi_f:.4g}")
    margin = pad * max(hi - lo, 1e-12)
    ax.set_ylim(lo - margin, hi + margin)
    if cut:
        ax.text(0.01, 0.01, "spikes cut off: " + ", ".join(cut), transform=ax.transAxes, fontsize=7, color="0.35", va="bottom")


@checked()
def road_field(ax, result: SimulationResult, window: tuple[float, float] | None = None):
    """The road deflection w(x, t) as an image (x along the beam, t up)."""
    x, w = result.beam_field(points=201)
    keep = slice(None) if window is None else (result.t >= window[0]) & (result.t <= window[1])
    t = result.t[keep]
    image = ax.pcolormesh(x, t, 1e3 * w[:, keep].T, shading="auto", cmap="viridis")
    ax.set_xlabel("x along the beam [m]")
    ax.set_ylabel("t [s]")
    ax.set_title(f"road deflection w(x, t), N = {result.structure.N}")
    ax.figure.colorbar(image, ax=ax, label="w [mm] (down +)")
    return image


@checked()
def simulation_figure(result: SimulationResult, bonded: SimulationResult | None = None) -> Figure:
    """Figs. 7 and 8 (with and without loss of contact, flight shaded) and w(x, t)."""
    fig = Figure(figsize=(16, 4.5))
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
        axes[2].plot(result.t, 1e3 * (result.q[:, 0] - result.q[:, 1]), label="suspension travel")
        axes[2].plot(result.t, 1e3 * result.dz, label="tyre deflection dz")
        axes[2].set_xlim(*window)
        robust_ylim(axes[2], [1e3 * (result.q[keep, 0] - result.q[keep, 1]), 1e3 * result.dz[keep]])
        axes[2].set_xlabel("t [s]")
        axes[2].set_ylabel("[mm]")
        axes[2].legend(fontsize=8)
        axes[2].set_title("rigid road (N = 0)")
    fig.tight_layout()
    return fig


@checked()
def table1_figure(rows, highlight_kmh: float = 15.0) -> Figure:
    """Table 1 against speed, and Figs. 7-8 at ``highlight_kmh``."""
    fig = Figure(figsize=(16, 9))
    grid = fig.add_gridspec(2, 6)
    ax_acc, ax_Q, ax_t = (fig.add_subplot(grid[0, 2 * i : 2 * i + 2]) for i in range(3))
    speeds = [r.paper.speed_kmh for r in rows]
    d = [r.as_dict() for r in rows]
    for ax, key, paper_key, unit, scale in (
        (ax_acc, "acc_rms", "acc_rms", "m/s^2", 1.0),
        (ax_Q, "Q_rms", "Q_rms", "kN", 1e-3),
    ):
        ax.plot(speeds, [scale * x[f"{key}_no"] for x in d], "o-", color="C1", label="NO: wheelhop (bonded)")
        ax.plot(speeds, [scale * x["paper"][f"{paper_key}_no"] for x in d], "s--", color="C1", mfc="none", label="NO: paper")
        ax.plot(speeds, [scale * x[f"{key}_yes"] for x in d], "o-", color="C0", label="YES: wheelhop unilateral")
        ax.plot(speeds, [scale * x[f"{key}_yes_paper_rule"] for x in d], "^-", color="C2", label="YES: wheelhop paper rule")
        ax.plot(speeds, [scale * x["paper"][f"{paper_key}_yes"] for x in d], "s--", color="C0", mfc="none", label="YES: paper")
        ax.set_xlabel("V [km/h]")
        ax.set_ylabel(f"RMS [{unit}]")
        ax.legend(fontsize=7)
    ax_acc.set_title("Table 1: body acceleration RMS")
    ax_Q.set_title("Table 1: tyre force RMS")
    ax_t.plot(speeds, [x["t_lc"] for x in d], "o-", color="C0", label="wheelhop unilateral")
    ax_t.plot(speeds, [x["t_lc_paper_rule"] for x in d], "^-", color="C2", label="wheelhop paper rule")
    ax_t.plot(speeds, [x["paper"]["t_lc"] for x in d], "s--", color="C0", mfc="none", label="paper")
    ax_t.set_xlabel("V [km/h]")
    ax_t.set_ylabel("T_LC [s]")
    ax_t.set_title("Table 1: time without contact")
    ax_t.legend(fontsize=7)
    pick = min(rows, key=lambda r: abs(r.paper.speed_kmh - highlight_kmh))
    axes = [fig.add_subplot(grid[1, 0:3]), fig.add_subplot(grid[1, 3:6])]
    time_histories(axes, {"with loss of contact (unilateral)": pick.yes, "without (bonded)": pick.no}, activity_window([pick.yes, pick.no]),
                   f"Figs. 7-8 at {pick.paper.speed_kmh:g} km/h")  # fmt: skip
    fig.tight_layout()
    return fig


@checked()
def convergence_figure(rows: list[dict], reference: int, paper_N: int) -> Figure:
    """T_LC against the number of beam modes N, and the RMS values' relative change from the
    reference N, with and without loss of contact on one scale each."""
    from matplotlib.ticker import MaxNLocator

    fig = Figure(figsize=(15, 4))
    axes = fig.subplots(1, 3)
    N = [r["N"] for r in rows]
    ref = next(r for r in rows if r["N"] == reference)
    corrected = "t_lc_sc" in rows[0]
    axes[0].plot(N, [r["t_lc"] for r in rows], "o-", label="with loss of contact")
    if corrected:
        axes[0].plot(N, [r["t_lc_sc"] for r in rows], "^--", label="with the static correction")
    axes[0].set_ylabel("T_LC [s]")
    series = (("", "o-", "with loss of contact"), ("_no", "s-", "bonded")) + ((("_sc", "^--", "static correction"),) if corrected else ())
    for ax, key, label in ((axes[1], "acc_rms", "acc RMS"), (axes[2], "Q_rms", "Q RMS")):
        for suffix, marker, name in series:
            base = key if suffix == "_sc" else f"{key}{suffix}"  # the correction against the uncorrected reference
            change = [100.0 * (r[f"{key}{suffix}"] / ref[base] - 1.0) for r in rows]
            ax.plot(N, change, marker, label=f"{name} (N = {reference}: {ref[f'{key}{suffix}']:.4g})")
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_ylabel(f"{label}: change from N = {reference} [%]")
    for ax in axes:
        ax.axvline(paper_N, color="0.5", ls=":", label=f"paper's N = {paper_N}")
        ax.set_xlabel("beam modes N")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.legend(fontsize=8)
    axes[0].set_title(f"convergence in N (reference N = {reference})")
    fig.tight_layout()
    return fig


@checked()
def bode_figure(f_hz: np.ndarray, responses: dict[str, dict[str, np.ndarray]], speed: float) -> Figure:
    """Magnitude and phase from road height to each output, the systems overlaid; the top axis
    gives the road wavelength at ``speed`` [m/s]."""
    outputs = list(next(iter(responses.values())))
    units = {"body_acc": "(m/s^2)/m", "Q_dyn": "N/m", "travel": "m/m", "tyre_deflection": "m/m", "wC": "m/m"}
    fig = Figure(figsize=(4.2 * len(outputs), 7))
    axes = fig.subplots(2, len(outputs), sharex=True)
    for j, out in enumerate(outputs):
        for k, (name, resp) in enumerate(responses.items()):
            H = resp[out]
            axes[0, j].loglog(f_hz, np.abs(H), color=f"C{k}", lw=1.2, label=name)
            axes[1, j].semilogx(f_hz, np.degrees(np.unwrap(np.angle(H))), color=f"C{k}", lw=1.2)
        axes[0, j].set_title(f"road height -> {out}")
        axes[0, j].set_ylabel(f"|H| [{units.get(out, '')}]")
        axes[1, j].set_ylabel("phase [deg]")
        axes[1, j].set_xlabel("f [Hz]")
        top = axes[0, j].secondary_xaxis("top", functions=(lambda f: speed / np.maximum(f, 1e-12), lambda lam: speed / np.maximum(lam, 1e-12)))
        top.set_xlabel(f"wavelength [m] at {to_kmh(speed):.0f} km/h")
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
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
    fig = Figure(figsize=(15, 4.2))
    axes = fig.subplots(1, 3)
    poles = np.linalg.eigvals(mechanical_part(sys))
    freqs = np.abs(poles[poles.imag > 0]) / (2 * np.pi)  # the oscillating modes (the wheel hop is overdamped by c2)
    freqs = np.sort(freqs[(freqs >= f[0]) & (freqs <= f[-1])])
    for ax, key, unit in ((axes[0], "body_acc", "(m/s^2)^2/Hz"), (axes[1], "Q_dyn", "N^2/Hz")):
        positive = psd[key] > 0
        ax.loglog(f[positive], psd[key][positive], color="C0")
        for edge in (lo, hi):
            ax.axvline(edge, color="0.3", ls="--", lw=0.9)
        for k, fm in enumerate(freqs):
            ax.axvline(fm, color="C3", ls=":", lw=0.9, label="oscillating modes" if k == 0 else None)
        ax.plot([], [], color="0.3", ls="--", lw=0.9, label=f"ISO 8608 band {lo:.3g}-{hi:.3g} Hz")
        top = float(psd[key][positive].max()) if positive.any() else 1.0
        ax.set_ylim(top * 1e-6, top * 3)
        ax.set_xlim(f[0], f[-1])
        ax.set_xlabel("f [Hz]")
        ax.set_ylabel(f"PSD [{unit}]")
        ax.set_title(f"{key}: class {study['class']}, {study['speed_kmh']:g} km/h")
        ax.legend(fontsize=8, loc="lower left")
    mc = study["monte_carlo"]
    labels = ["body_acc", "Q_dyn"]
    x = np.arange(2)
    band = study["rms_band_integral"]
    ly = [100.0 * (study["rms_lyapunov"][k] / band[k] - 1.0) for k in labels]
    sim = [100.0 * (mc["rms_bonded"][k] / band[k] - 1.0) for k in labels]
    err = [100.0 * (mc["rms_bonded_sem"][k] or 0.0) / band[k] for k in labels]
    axes[2].bar(x - 0.2, ly, 0.4, label="Lyapunov")
    axes[2].bar(x + 0.2, sim, 0.4, yerr=err, capsize=3, label=f"Monte Carlo, {mc['runs']} runs (+- 1 s.e.)")
    axes[2].axhline(0.0, color="0.3", lw=0.8)
    axes[2].set_xticks(x, labels)
    axes[2].set_ylabel("RMS against the exact band integral [%]")
    flight = mc["flight_fraction"]
    axes[2].set_title(f"P(Q<0) = {study['p_loss_of_contact']:.3f}; simulated flight fraction "
                      f"{'-' if flight is None else f'{flight:.3f}'}", fontsize=10)  # fmt: skip
    axes[2].legend(fontsize=8)
    fig.tight_layout()
    return fig


@checked()
def preview_figure(runs: dict[str, SimulationResult]) -> Figure:
    """Body acceleration, tyre force and actuator force over time for each controller, from
    where the first controller starts to act (previewing the road) to the response's settling."""
    fig = Figure(figsize=(11, 9))
    axes = fig.subplots(3, 1, sharex=True)
    lo, hi = activity_window(list(runs.values()))
    acting = [r.t[np.argmax(np.abs(r.u) > 0.01 * np.abs(r.u).max())] for r in runs.values() if np.abs(r.u).max() > 0]
    window = (max(0.0, min([lo, *acting]) - 0.05), hi)
    signals = (lambda r: r.body_acc, lambda r: 1e-3 * r.Q, lambda r: 1e-3 * r.u)
    for k, (name, r) in enumerate(runs.items()):
        for ax, signal in zip(axes, signals):
            ax.plot(r.t, signal(r), lw=1.0, color=f"C{k}", label=name)
    axes[0].set_ylabel("body acceleration [m/s^2]")
    axes[1].set_ylabel("tyre force Q [kN]")
    axes[2].set_ylabel("actuator force u [kN]")
    axes[2].set_xlabel("t [s]")
    axes[0].set_title(f"preview control: {describe_run(next(iter(runs.values())), figures=False)}")
    for ax, signal in zip(axes, signals):
        ax.set_xlim(*window)
        robust_ylim(ax, [signal(r)[_inside(r.t, window)] for r in runs.values()])
        ax.legend(fontsize=8, ncol=3)
    fig.tight_layout()
    return fig


@checked()
def liftoff_map_figure(found: dict) -> Figure:
    """T_LC and the number of lift-offs (a discrete colour bar) over (speed, parameter), with the
    onset found at each speed as points (a triangle at the top: lift-off over the whole range;
    none: no lift-off in it)."""
    from matplotlib.colors import BoundaryNorm

    speeds = np.array(found["speeds_kmh"])
    values = np.array(found["values"])
    name = f"{found['name']} [{found.get('unit', '-')}]"
    fig = Figure(figsize=(13, 4.8))
    axes = fig.subplots(1, 2)
    onset = [(o["speed_kmh"], o["onset"]) for o in found["onset"] if o["onset"] is not None]
    whole = [o["speed_kmh"] for o in found["onset"] if o["onset"] is None and o["note"].startswith("lift-off across")]
    how = "first integer" if found["tolerance"] == 1 and np.issubdtype(values.dtype, np.integer) else f"bisection to {found['tolerance']:g}"
    for ax, key, label in ((axes[0], "t_lc", "T_LC [s]"), (axes[1], "lift_offs", "lift-offs")):
        data = np.array([[np.nan if x is None else x for x in row] for row in found[key]], dtype=float)
        if key == "lift_offs":
            top = int(np.nanmax(data)) if np.isfinite(data).any() else 0
            cmap = _colormap("magma", top + 1)
            image = ax.pcolormesh(speeds, values, data, shading="nearest", cmap=cmap, norm=BoundaryNorm(np.arange(-0.5, top + 1.5), cmap.N))
            fig.colorbar(image, ax=ax, label=label, ticks=range(top + 1))
        else:
            image = ax.pcolormesh(speeds, values, data, shading="nearest", cmap="magma")
            fig.colorbar(image, ax=ax, label=label)
        if onset:
            ax.plot(*zip(*onset), "co", ms=6, mec="k", label=f"onset at each speed ({how})")
        if whole:
            ax.plot(whole, [values.max()] * len(whole), "c^", ms=7, mec="k", label="lift-off over the whole range")
        ax.set_xlabel("V [km/h]")
        ax.set_ylabel(name)
        ax.set_title(f"{label} over speed and {found['name']}")
        ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    return fig


def _colormap(name: str, n: int):  # type: ignore[no-untyped-def]
    from matplotlib import colormaps

    return colormaps[name].resampled(max(n, 1))


@checked()
def check_figure_path(path: str | os.PathLike[str]) -> None:
    """Refuse, before any work, a figure path with an unknown extension or an unwritable place."""
    from wheelhop.model.files import check_writable

    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in _FORMATS:
        raise ParameterError("figure", str(path), f"extension must be one of {', '.join(sorted(_FORMATS))}")
    check_writable(path)


@checked()
def modes_figure(found: list, state: object) -> Figure:
    """The poles in the complex plane, labelled, and each mode's energy shares."""
    fig = Figure(figsize=(13, 4.8))
    ax_poles, ax_shares = fig.subplots(1, 2)
    for k, m in enumerate(found):
        lam = m.eigenvalue
        ax_poles.plot(lam.real, abs(lam.imag) / (2 * np.pi), "x" if m.real else "o", color=f"C{k % 10}", label=m.label)
    ax_poles.set_xscale("symlog", linthresh=1.0)
    ax_poles.set_xlabel("Re(lambda) [1/s]")
    ax_poles.set_ylabel("Im(lambda) / 2 pi [Hz]")
    ax_poles.set_title(f"poles of the linear model ({getattr(state, 'label', state)})")
    handles, labels = ax_poles.get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    ax_poles.legend(unique.values(), unique.keys(), fontsize=7, ncol=2)
    names = list(found[0].shares) if found else []
    x = np.arange(len(found))
    bottom = np.zeros(len(found))
    for j, name in enumerate(names):
        values = np.array([m.shares[name] for m in found])
        ax_shares.bar(x, values, bottom=bottom, color=f"C{j % 10}", label=name)
        bottom += values
    ax_shares.set_xticks(x, [m.label for m in found], rotation=60, ha="right", fontsize=7)
    ax_shares.set_ylim(0, 1)
    ax_shares.set_ylabel("kinetic-energy share [-]")
    ax_shares.set_title("where each mode's motion lives")
    ax_shares.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig


@checked()
def iri_figure(result) -> Figure:
    """The rectified slope along the profile and the IRI of each segment."""
    fig = Figure(figsize=(11, 4.2))
    ax = fig.subplots()
    ax.plot(result.position, 1e3 * result.rectified_slope, lw=0.6, color="0.5", label="rectified slope RS [m/km]")
    for s in result.segments:
        ax.hlines(s["iri"], s["start_m"], s["end_m"], color="C3", lw=2)
    ax.axhline(result.iri, color="C0", ls="--", label=f"IRI = {result.iri:.3f} m/km over {result.length:.0f} m")
    if result.segments:
        ax.plot([], [], color="C3", lw=2, label="IRI per segment")
    ax.set_xlim(result.position[0] if result.position.size else 0, result.position[-1] if result.position.size else 1)
    ax.set_ylim(bottom=0)
    ax.set_xlabel("distance [m]")
    ax.set_ylabel("[m/km]")
    ax.set_title("International Roughness Index (ASTM E1926)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


@checked()
def sweep_figure(rows: list[dict], names: list[str]) -> Figure:
    """Each result column against the first varied quantity; failed runs marked."""
    fig = Figure(figsize=(15, 4.2))
    axes = fig.subplots(1, 3)
    ok = [r for r in rows if r.get("status") == "ok"]
    bad = [r for r in rows if r.get("status") == "failed"]
    first = names[0]
    for ax, key, label in zip(axes, ("acc_rms", "Q_rms", "t_lc"), ("acc RMS [m/s^2]", "Q RMS [N]", "T_LC [s]")):
        x = [float(r[first]) for r in ok]
        y = [float(r[key]) for r in ok]
        c = [float(r[names[1]]) for r in ok] if len(names) > 1 else None
        if c is None:
            ax.scatter(x, y, s=14)
        else:
            fig.colorbar(ax.scatter(x, y, c=c, s=14, cmap="viridis"), ax=ax, label=names[1])
        for r in bad:
            ax.axvline(float(r[first]), color="C3", lw=0.5, alpha=0.5)
        ax.set_xlabel(first + (" [km/h]" if first == "speed" else ""))
        ax.set_ylabel(label)
    axes[0].set_title(f"{len(ok)} runs ({len(bad)} failed, red lines)")
    fig.tight_layout()
    return fig


@checked()
def matrices_figure(params: Parameters, structure: Structure) -> Figure:
    """The static M, C and K of Eqs. (31)-(34): log-magnitude of each entry."""
    from wheelhop.model.export import static_matrices

    data = static_matrices(params, structure)
    fig = Figure(figsize=(14, 4.4))
    axes = fig.subplots(1, 3)
    n = data["M"].shape[0]
    labels = ["u1", "u2"] + [f"T{k}" for k in range(1, n - 1)]
    for ax, key in zip(axes, ("M", "C", "K")):
        mat = np.abs(data[key])
        shown = np.where(mat > 0, np.log10(np.where(mat > 0, mat, 1.0)), np.nan)
        image = ax.imshow(shown, cmap="magma")
        fig.colorbar(image, ax=ax, label=f"log10 |{key}|")
        ax.set_xticks(range(n), labels, fontsize=7)
        ax.set_yticks(range(n), labels, fontsize=7)
        ax.set_title(f"{key} at the static state")
    fig.tight_layout()
    return fig
