"""Export of a vehicle with axles' symbolic M, C, K, F on a rigid road (as the quarter car's).

M x'' + C x' + K x = F in x = (the bodies' coordinates, the axles' u_1..u_n), from
:meth:`~wheelhop.model.physics.axles.BodiesOnAxles.symbolic_matrices`. The Functions take
``p``: the vehicle kind's ``crossing_values`` then g; ``s``: the axles' contact states; ``rC``,
``rCd``: the road input under each axle (down positive: minus the height) and its rate.

Formats: ``casadi`` (``M``, ``C``, ``K``, ``F`` as ``.casadi`` files for
:meth:`casadi.Function.load`), ``npz`` and ``json`` (the numeric matrices with every tyre in
contact on a flat road, the static state x0, the parameter values and the state names). Every file
is written atomically.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.files import write_bytes_atomic, write_text_atomic, write_with_atomic
from wheelhop.model.physics.axles import BodiesOnAxles
from wheelhop.model.physics.vehicle_kind import StaticDeck

AXLE_EXPORT_FORMATS = ("casadi", "npz", "json")


def axle_functions(cls: type[BodiesOnAxles]) -> dict[str, ca.Function]:
    """``{"M", "C", "K", "F"}``: M(p), C(s, p), K(s, p), F(s, rC, rCd, p) of a vehicle kind with axles."""
    if not (isinstance(cls, type) and issubclass(cls, BodiesOnAxles)) or cls.n_axles == 0:
        raise ParameterError("vehicle", getattr(cls, "__name__", cls), "must be a kind of vehicle with axles")
    n = cls.n_axles
    p = ca.SX.sym("p", len(cls.crossing_values) + 1)
    s, rC, rCd = ca.SX.sym("s", n), ca.SX.sym("rC", n), ca.SX.sym("rCd", n)
    values = {name: p[i] for i, name in enumerate(cls.crossing_values)}
    M, C, K, F = cls.symbolic_matrices(values, s, rC, rCd, p[-1])
    return {
        "M": ca.Function("M", [p], [M], ["p"], ["M"]),
        "C": ca.Function("C", [s, p], [C], ["s", "p"], ["C"]),
        "K": ca.Function("K", [s, p], [K], ["s", "p"], ["K"]),
        "F": ca.Function("F", [s, rC, rCd, p], [F], ["s", "rC", "rCd", "p"], ["F"]),
    }


@checked()
def numeric_matrices(vehicle: BodiesOnAxles, g: float = 9.81) -> dict[str, np.ndarray]:
    """M, C, K, F with every tyre in contact on a flat rigid road, and the static state x0 (its
    positions; K x0 = F)."""
    fns = axle_functions(type(vehicle))
    n = vehicle.n_axles
    p = [*vehicle.values().values(), g]
    ones, zeros = np.ones(n), np.zeros(n)
    x0 = vehicle.static_state(g, [StaticDeck(0.0, 0.0, 0.0)] * n)[: len(vehicle.crossing_states) // 2]
    return {"M": np.array(fns["M"](p)), "C": np.array(fns["C"](ones, p)), "K": np.array(fns["K"](ones, p)),
            "F": np.array(fns["F"](ones, zeros, zeros, p)).ravel(), "x0": x0, "p": np.array(p)}  # fmt: skip


@checked()
def export_axle_vehicle(vehicle: BodiesOnAxles, fmt: str, out_dir: str | os.PathLike[str], g: float = 9.81) -> list[Path]:
    """Write the vehicle's M, C, K, F in format ``fmt`` (:data:`AXLE_EXPORT_FORMATS`) into
    ``out_dir`` (created if missing); returns the files written."""
    if fmt not in AXLE_EXPORT_FORMATS:
        raise ParameterError("format", fmt, f"must be one of {', '.join(AXLE_EXPORT_FORMATS)}")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ParameterError("out", str(out), "must be a directory")
    out.mkdir(parents=True, exist_ok=True)
    if fmt == "casadi":
        paths = []
        for name, fn in axle_functions(type(vehicle)).items():
            path = out / f"{name}.casadi"
            with tempfile.TemporaryDirectory() as tmp:
                fn.save(str(Path(tmp) / "f.casadi"))
                write_bytes_atomic(path, (Path(tmp) / "f.casadi").read_bytes())
            paths.append(path)
        return paths
    data = numeric_matrices(vehicle, g)
    names = {"parameters": [*type(vehicle).crossing_values, "g"], "states": list(type(vehicle).crossing_states[: len(data["x0"])])}
    if fmt == "npz":
        path = out / "axle_vehicle.npz"
        write_with_atomic(path, lambda tmp: np.savez(tmp, **data, **{k: np.array(v) for k, v in names.items()}), suffix=".npz")
    else:
        path = out / "axle_vehicle.json"
        write_text_atomic(path, json.dumps({**{k: v.tolist() for k, v in data.items()}, **names}, indent=1))
    return [path]
