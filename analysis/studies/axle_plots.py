"""The figure of a vehicle with axles' run on the quarter car's road (``simulate --vehicle``)."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

from wheelhop.analysis.studies.axle_run import pitch_acceleration
from wheelhop.analysis.studies.figure_style import ACC, FORCE_KN, figure_legend, label, new_figure, robust_ylim, suptitle, title
from wheelhop.analysis.studies.plots import LEAD, SETTLE
from wheelhop.model.arguments import checked
from wheelhop.model.solvers.crossing_result import CrossingResult


def _window(result: CrossingResult) -> tuple[float, float]:
    """From just before the first axle meets the road's first kink (or the first switch) to the
    settling after the last axle's last (or the last switch), where the road is flat beyond its
    features; the whole run otherwise (as the quarter car's figure)."""
    t_end = float(result.t[-1])
    passage = result.traffic.passages[0]
    profile, V = result.traffic.profile, passage.V
    delays = np.array(passage.vehicle.offsets()) / V
    kinks = [k / V + d for k in profile.kinks for d in delays if 0.0 <= k / V + d <= t_end]
    marks = kinks + [e.t for e in result.switches()]
    if not kinks or not marks:
        return 0.0, t_end
    xi = V * np.linspace(max(kinks) - delays[-1], t_end, 400)[1:]
    if np.max(np.abs(profile.slope_at(xi)), initial=0.0) > 1e-12:
        return 0.0, t_end
    return max(0.0, min(marks) - LEAD), min(t_end, max(marks) + SETTLE)


@checked()
def axle_run_figure(result: CrossingResult, summary: dict[str, Any]) -> Figure:
    """Body acceleration at the centre of gravity, pitch acceleration, and each axle's tyre force
    with its flight shaded and its lift-offs marked."""
    fig = new_figure(16, 4.8)
    ax_a, ax_p, ax_Q = fig.subplots(1, 3)
    t = result.t
    window = _window(result)
    keep = (t >= window[0]) & (t <= window[1])
    acc, pitch = result.signals["body_acc"][:, 0], pitch_acceleration(result)
    ax_a.plot(t, acc, lw=1.0, color="C0", label="body at the centre of gravity")
    ax_p.plot(t, pitch, lw=1.0, color="C1", label="pitch (nose down +)")
    R = result.signals["R"][:, result.contact_columns(0)]
    names = [a["name"] for a in summary["axles"]]
    for i, name in enumerate(names):
        color = f"C{i + 2}"
        ax_Q.plot(t, 1e-3 * R[:, i], lw=1.0, color=color, label=f"tyre force, {name}")
        lifts = [e["t"] for e in summary["events"] if e["axle"] == i + 1 and e["kind"] == "lift-off"]
        lands = [e["t"] for e in summary["events"] if e["axle"] == i + 1 and e["kind"] == "touch-down"]
        for start in lifts:
            end = next((x for x in lands if x > start), t[-1])
            ax_Q.axvspan(start, end, color=color, alpha=0.15, lw=0)
        ax_Q.plot(lifts, np.zeros(len(lifts)), "v", color=color, ms=7, label=f"lift-off, {name}" if lifts else None)
    ax_a.set_ylabel(label("body acceleration (down +)", ACC))
    title(ax_a, "body acceleration at the centre of gravity")
    ax_p.set_ylabel(label("pitch acceleration (nose down +)", "rad/s²"))
    title(ax_p, "pitch acceleration")
    ax_Q.set_ylabel(label("tyre force", FORCE_KN))
    title(ax_Q, "tyre force per axle (flight shaded)")
    for ax, y in ((ax_a, [acc[keep]]), (ax_p, [pitch[keep]]), (ax_Q, [1e-3 * R[keep]])):
        ax.set_xlabel(label("time t", "s"))
        ax.set_xlim(*window)
        robust_ylim(ax, y, unit=ax.get_ylabel().rpartition("[")[2].rstrip("]"))
    s = summary
    where = "rigid road" if s["structure"]["N"] == 0 else f"the paper's road, N = {s['structure']['N']}"
    suptitle(fig, f"{s['vehicle']['name']} ({len(names)} axles) on {s['road'].get('road', 'the road')} at {3.6 * s['scenario']['V']:g} km/h, {where}, "
                  f"{s['contact']} contact")  # fmt: skip
    figure_legend(fig, [ax_a, ax_p, ax_Q])
    return fig


def _where(x: float) -> str:
    return f"{abs(x):g} m {'ahead of' if x > 0 else 'behind'} it" if x else "at the centre of gravity too"


@checked()
def axle_bode_figure(study: dict[str, Any], name: str) -> Figure:
    """Magnitude and phase from road height to the body's acceleration (at the centre of gravity,
    and at the study's point), the pitch acceleration and each axle's dynamic tyre force."""
    f = np.asarray(study["f_hz"])
    H = study["responses"]["rigid road"]
    forces = [k for k in H if k.startswith("Q_dyn_")]
    body = [("body_acc", "at the centre of gravity")] + ([("point_acc", _where(study["point_m"]))] if "point_acc" in H else [])
    panels = [
        ("body acceleration", "(m/s²)/m", [(k, words) for k, words in body]),
        ("pitch acceleration", "(rad/s²)/m", [("pitch_acc", "pitch")]),
        ("dynamic tyre force", "N/m", [(k, f"axle {k.rpartition('_')[2]}") for k in forces]),
    ]
    fig = new_figure(13.5, 7.4)
    axes = fig.subplots(2, 3, sharex=True)
    colour = 0
    for j, (quantity, u, lines) in enumerate(panels):
        for key, words in lines:
            axes[0, j].loglog(f, np.abs(H[key]), color=f"C{colour}", lw=1.2, label=f"{quantity}, {words}")
            axes[1, j].semilogx(f, np.degrees(np.unwrap(np.angle(H[key]))), color=f"C{colour}", lw=1.2)
            colour += 1
        title(axes[0, j], f"road height to {quantity}")
        axes[0, j].set_ylabel(label("gain |H|", u))
        axes[1, j].set_ylabel(label("phase", "deg"))
        axes[1, j].set_xlabel(label("frequency f", "Hz"))
    suptitle(fig, f"{name} on the rigid road at {study['speed_kmh']:g} km/h: frequency responses with the exact wheelbase delay")
    figure_legend(fig, list(axes[0]))
    return fig


@checked()
def axle_random_road_figure(vehicle: Any, road: Any, study: dict[str, Any], name: str) -> Figure:
    """The response PSDs |H|^2 G_z over the ISO 8608 band, with the axles' correlated inputs: the
    body's acceleration, the pitch acceleration and each axle's dynamic tyre force, each labelled
    with its RMS (band integral, and Monte Carlo)."""
    from wheelhop.analysis.studies.axle_bode import axle_responses

    f = np.geomspace(*road.band_hz, 800)
    G = road.height_psd(f)
    H = axle_responses(vehicle, f, road.speed)
    band, mc = study["rms_band_integral"], study["monte_carlo"]["rms_bonded"]
    fig = new_figure(13.5, 4.8)
    axes = fig.subplots(1, 3)
    panels = [("body acceleration", "(m/s²)²/Hz", ACC, ["body_acc"]), ("pitch acceleration", "(rad/s²)²/Hz", "rad/s²", ["pitch_acc"]),
              ("dynamic tyre force", "N²/Hz", "N", [k for k in H if k.startswith("Q_dyn_")])]  # fmt: skip
    colour = 0
    for ax, (quantity, psd_unit, u, keys) in zip(axes, panels):
        for key in keys:
            who = f"axle {key.rpartition('_')[2]}" if key.startswith("Q_dyn_") else quantity
            ax.loglog(f, np.abs(H[key]) ** 2 * G, color=f"C{colour}", lw=1.0, label=f"{who}: RMS {band[key]:.3g} {u} (Monte Carlo {mc[key]:.3g})")
            colour += 1
        ax.set_xlabel(label("frequency f", "Hz"))
        ax.set_ylabel(label(f"PSD of the {quantity}", psd_unit))
        title(ax, f"{quantity}, correlated axle inputs")
    suptitle(fig, f"{name} on an ISO 8608 class {study['class']} road at {study['speed_kmh']:g} km/h (rigid)")
    figure_legend(fig, list(axes))
    return fig
