"""Export of the symbolic model for use in other tools.

Formats
-------
casadi
    ``M``, ``C``, ``K``, ``F``, ``rhs`` and ``outputs`` as serialised :class:`casadi.Function`
    files (``<name>.casadi``) that :meth:`casadi.Function.load` reads back.
c
    ``wheelhop_model.c`` and ``wheelhop_model.h``: C code of the same Functions, which gcc
    compiles into a shared library that :func:`casadi.external` loads.
npz, mat, json
    The numeric matrices at the static state (s = 1, r_C = 0) with the static state, the
    parameter values and the state names.
txt
    A readable rendering of the symbolic matrices in the paper's notation (mu_k, H_k).

Every file is written atomically.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache, resolve_cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.files import write_bytes_atomic, write_text_atomic, write_with_atomic
from wheelhop.model.native import interruptible
from wheelhop.model.physics.equations import MODEL_PARAMETERS, QuarterCarModel, Structure, build_model
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.statics import static_state

EXPORT_FORMATS = ("casadi", "c", "npz", "mat", "json", "txt")
C_BASENAME = "wheelhop_model"


@checked()
def model_functions(model: QuarterCarModel) -> dict[str, ca.Function]:
    """The Functions that are exported, by name: M, C, K, F, rhs, outputs."""
    return {**model.matrices, "rhs": model.rhs, "outputs": model.outputs}


@checked()
def static_matrices(params: Parameters, structure: Structure | QuarterCarModel | None = None, cache: Cache | None = None) -> dict[str, np.ndarray]:
    """Numeric M, C, K, F at the static state, with q0, the parameter vector and the input matrix
    (the model built once, kept in ``cache``; None: the default cache).

    Returns
    -------
    dict of ndarray
        ``M``, ``C``, ``K`` (n x n), ``F``, ``q0``, ``B_u`` (n,), ``p`` (parameter values in the
        order of :data:`~wheelhop.model.equations.MODEL_PARAMETERS`).
    """
    model = structure if isinstance(structure, QuarterCarModel) else build_model(structure, resolve_cache(cache))
    st = static_state(params, model)
    p = model.parameter_vector(params)
    f = model.matrices
    return {
        "M": np.array(f["M"](p)),
        "C": np.array(f["C"](st.q0, 1.0, 0.0, p)),
        "K": np.array(f["K"](st.q0, 1.0, 0.0, p)),
        "F": np.array(f["F"](st.q0, 1.0, 0.0, 0.0, 0.0, p)).ravel(),
        "q0": st.q0,
        "B_u": np.array(model.B_u).ravel(),
        "p": p,
    }


@checked()
def render_text(model: QuarterCarModel) -> str:
    """The symbolic M, C, K, F in the paper's notation, entry by entry, with mu_k and H_k defined."""
    M, C, K, F, mu, H = model.display_matrices()
    names = model.state_names()[: model.n]
    width = "b_L" if model.structure.load_width == "paper" else "b"
    lines = [
        f"wheelhop symbolic model: N = {model.N} beam modes, pressure law '{model.pressure.name}', load width '{model.structure.load_width}'",
        f"q = [{', '.join(names)}]   (Eq. 30; displacements positive down)",
        "M q'' + C q' + K q = F + B_u u   (Eq. 29; u = actuator force, B_u = [-1, 1, 0, ...])",
        "",
    ]
    for label, mat in (("M", M), ("C", C), ("K", K)):
        lines.append(f"{label} (nonzero entries):")
        for i in range(model.n):
            for j in range(model.n):
                if mat.has_nz(i, j):
                    lines.append(f"  {label}[{names[i]}, {names[j]}] = {mat[i, j]}")
        lines.append("")
    lines.append("F:")
    for i in range(model.n):
        lines.append(f"  F[{names[i]}] = {F[i]}")
    lines += [
        "",
        "where",
        f"  mu_k = 2 s I_k / (I_0 {width} L)        (Eq. 27; I_k / I_0 = (-1)^(k+1) R(beta_k^2))",
        "  H_k  = kS + E I (2k-1)^4 pi^4 / (b L^4),  I = b h^3 / 12",
        "  beta_k = (2k-1) pi d_C / (2 L),  d_C^2 = 4 (2 r0 dz - dz^2),  dz = u2 - w_C - r_C",
        "  w_C = sum_l (-1)^(l+1) T_l   (Eq. 24)",
        f"  parameters: {', '.join(MODEL_PARAMETERS)}",
    ]
    return "\n".join(lines) + "\n"


@checked()
def export_model(
    params: Parameters, fmt: str, out_dir: str | os.PathLike[str], structure: Structure | None = None, cache: Cache | None = None
) -> list[Path]:
    """Write the model in format ``fmt`` into ``out_dir``.

    Parameters
    ----------
    params : Parameters
        The values, for the numeric formats.
    fmt : {"casadi", "c", "npz", "mat", "json", "txt"}
        Export format.
    out_dir : path-like
        Folder to write into; created if missing.
    structure : Structure, optional
        N, pressure law and load width; default :class:`Structure`.
    cache : Cache, optional
        Where the model is kept; None (default): the default cache.

    Returns
    -------
    list of Path
        The files written.
    """
    if fmt not in EXPORT_FORMATS:
        raise ParameterError("format", fmt, f"must be one of {', '.join(EXPORT_FORMATS)}")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ParameterError("out", str(out), "must be a directory")
    model = build_model(structure, resolve_cache(cache))
    model.structure.refuse_static_correction("export")
    out.mkdir(parents=True, exist_ok=True)
    if fmt == "casadi":
        paths = []
        for name, fn in model_functions(model).items():
            path = out / f"{name}.casadi"
            write_with_atomic(path, fn.save)
            paths.append(path)
        return paths
    if fmt == "c":
        return _export_c(model, out)
    if fmt == "txt":
        path = out / f"{C_BASENAME}.txt"
        write_text_atomic(path, render_text(model))
        return [path]
    data = static_matrices(params, model)
    meta = {
        "parameters": params.as_dict(),
        "structure": {"N": model.N, "pressure_law": model.pressure.name, "load_width": model.structure.load_width},
        "parameter_order": list(MODEL_PARAMETERS),
        "state_names": model.state_names()[: model.n],
    }
    if fmt == "json":
        path = out / "static_matrices.json"
        payload = {**meta, **{k: v.tolist() for k, v in data.items()}}
        write_text_atomic(path, json.dumps(payload, indent=2) + "\n")
    elif fmt == "npz":
        path = out / "static_matrices.npz"
        write_with_atomic(path, lambda tmp: np.savez(tmp, **data, state_names=np.array(meta["state_names"])), ".npz")
    else:
        import scipy.io

        path = out / "static_matrices.mat"
        write_with_atomic(path, lambda tmp: scipy.io.savemat(tmp, {**data, "state_names": meta["state_names"]}), ".mat")
    return [path]


def _export_c(model: QuarterCarModel, out: Path) -> list[Path]:
    with tempfile.TemporaryDirectory(dir=out) as tmp:
        gen = ca.CodeGenerator(f"{C_BASENAME}.c", {"with_header": True})
        for fn in model_functions(model).values():
            gen.add(fn)
        interruptible(gen.generate, tmp + os.sep)
        paths = []
        for suffix in (".c", ".h"):
            src = Path(tmp) / f"{C_BASENAME}{suffix}"
            dst = out / src.name
            write_bytes_atomic(dst, src.read_bytes())
            paths.append(dst)
    return paths
