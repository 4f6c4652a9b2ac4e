"""The figure of the preview study of a vehicle with axles: per axle (a column each, front first),
the tyre force, the suspension travel and the actuator force of every controller over time."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

from wheelhop.analysis.studies.figure_style import FORCE_KN, MM, figure_legend, label, new_figure, robust_ylim, suptitle, title
from wheelhop.analysis.studies.plots import LEAD, SETTLE
from wheelhop.model.arguments import checked
from wheelhop.model.physics.parameters import to_kmh
from wheelhop.ocp.case import ControlCase


def _strokes(result: Any, case: ControlCase) -> np.ndarray:
    """Each axle's suspension travel from its static value (n, axles) [m]."""
    vehicle = case.vehicle
    y = result.x[:, 2 * result.N :]
    Cb = np.array([[float(c) for c in row] for row in type(vehicle).bodies(vehicle.values())[3]])  # type: ignore[union-attr]
    nq, n = Cb.shape[1], Cb.shape[0]
    stroke = y[:, :nq] @ Cb.T - y[:, nq : nq + n]
    return stroke - stroke[0]


@checked()
def axle_preview_figure(runs: dict[str, Any], case: ControlCase) -> Figure:
    """Tyre force, suspension travel and actuator force at each axle (columns, front first) for each
    controller, over the window from just before the front axle meets the road's first kink to
    the settling after the rear axle's last."""
    vehicle = case.vehicle
    if vehicle is None or not runs:
        from wheelhop.model.errors import ParameterError

        raise ParameterError("runs", len(runs), "must hold runs of a vehicle with axles")
    n = vehicle.n_axles
    fig = new_figure(3.0 + 3.2 * n, 8.5)
    axes = np.atleast_2d(fig.subplots(3, n, sharex=True, squeeze=False))
    kinks = case.scenario.kink_times()
    delays = np.array(vehicle.offsets()) / case.scenario.V
    tmax = case.scenario.tmax
    window = (max(0.0, min(kinks) - LEAD), min(tmax, max(kinks) + float(delays[-1]) + SETTLE)) if kinks else (0.0, tmax)
    for k, (name, r) in enumerate(runs.items()):
        travel = 1e3 * _strokes(r, case)
        u = r.u if r.u is not None else np.zeros((r.t.size, n))
        for i in range(n):
            for row, values in enumerate((1e-3 * r.signals["R"][:, i], travel[:, i], 1e-3 * u[:, i])):
                axes[row, i].plot(r.t, values, lw=1.0, color=f"C{k}", label=name)
    inside = [(r.t >= window[0]) & (r.t <= window[1]) for r in runs.values()]
    for i in range(n):
        title(axes[0, i], "front axle" if i == 0 else f"axle {i + 1}, {vehicle.offsets()[i]:.2f} m behind the front axle")
        series = (
            [1e-3 * r.signals["R"][m, i] for r, m in zip(runs.values(), inside)],
            [1e3 * _strokes(r, case)[m, i] for r, m in zip(runs.values(), inside)],
            [1e-3 * (r.u[m, i] if r.u is not None else np.zeros(int(m.sum()))) for r, m in zip(runs.values(), inside)],
        )
        for row, (values, unit) in enumerate(zip(series, (FORCE_KN, MM, FORCE_KN))):
            axes[row, i].set_xlim(*window)
            robust_ylim(axes[row, i], values, unit=unit)
        axes[2, i].set_xlabel(label("time t", "s"))
    for i in range(n):
        axes[0, i].set_ylabel(label("tyre force Q", FORCE_KN))
        axes[1, i].set_ylabel(label("suspension travel", MM))
        axes[2, i].set_ylabel(label("actuator force u", FORCE_KN))
    road = "rigid road" if case.structure.N == 0 else f"the paper's road, {case.structure.N} beam modes"
    suptitle(fig, f"preview control of a vehicle with {n} axles at {to_kmh(case.scenario.V):.1f} km/h, {road}")
    figure_legend(fig, [axes[0, 0]], where="lower", ncols=min(len(runs), 8))
    return fig
