"""Matplotlib figures of wheelhop's results. Every function returns a :class:`matplotlib.figure.Figure`;
:func:`save_figure` writes one atomically."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from wheelhop.model.atomic import write_with_atomic  # noqa: E402
from wheelhop.model.contact import pressure_law  # noqa: E402
from wheelhop.model.errors import ParameterError  # noqa: E402
from wheelhop.model.parameters import Parameters  # noqa: E402
from wheelhop.model.statics import StaticState  # noqa: E402

_FORMATS = {"png", "pdf", "svg", "jpg", "jpeg", "eps", "ps", "tif", "tiff", "webp"}


def save_figure(fig: Figure, path: str | os.PathLike[str]) -> Path:
    """Save ``fig`` to ``path`` atomically; the format follows the file extension."""
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in _FORMATS:
        raise ParameterError("--plot", str(path), f"extension must be one of {', '.join(sorted(_FORMATS))}")
    write_with_atomic(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=130, bbox_inches="tight"), path.suffix)
    plt.close(fig)
    return path


def statics_figure(params: Parameters, state: StaticState) -> Figure:
    """Static beam shape w0(x) (Eq. 37) and the pressure over the static patch (Eqs. 4-7)."""
    fig, (ax_beam, ax_patch) = plt.subplots(1, 2, figsize=(11, 4))
    L = params.road.L
    x = np.linspace(0.0, L, 801)
    ax_beam.plot(x, 1e3 * state.w0(x), color="C0")
    ax_beam.invert_yaxis()
    ax_beam.axvline(L / 2, color="0.6", lw=0.8, ls=":")
    ax_beam.set_xlabel("x [m]")
    ax_beam.set_ylabel("w0(x) [mm], positive down")
    ax_beam.set_title(f"Static road deflection, N = {params.run.N}")
    law = pressure_law(params.run.law)
    xi = np.linspace(-state.dC0 / 2, state.dC0 / 2, 201)
    P = state.Q0 / (law.I0(state.dC0) * params.vehicle.bL)
    ax_patch.plot(1e3 * xi, 1e-3 * P * law.shape(xi, state.dC0), color="C1")
    ax_patch.set_xlabel("distance from patch centre [mm]")
    ax_patch.set_ylabel("contact pressure p [kPa]")
    ax_patch.set_title(f"'{law.name}' law, dC0 = {1e3 * state.dC0:.1f} mm")
    ax_patch.set_ylim(bottom=0.0)
    fig.tight_layout()
    return fig
