"""Convergence of the results in the number of beam modes N (the paper chose N = 5)."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

from wheelhop.analysis.studies.progress import progress
from wheelhop.model.arguments import checked
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters, to_kmh
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.base import Solver
from wheelhop.model.solvers.simulate import simulate


@checked()
def convergence(
    params: Parameters,
    structure: Structure | None = None,
    scenario: Scenario | None = None,
    modes: Sequence[int] = tuple(range(1, 21)),
    contact: str = "unilateral",
    solver: Solver | None = None,
    show_progress: bool = True,
    static_correction: bool = False,
) -> list[dict[str, Any]]:
    """T_LC and the RMS values for each N, with and without loss of contact.

    ``structure`` gives the pressure law and load width; its N is replaced by each of ``modes``.
    With ``static_correction`` each N is also run with the modes above N kept quasi-statically
    (``truncation = "static"``; keys ``acc_rms_sc``, ``Q_rms_sc``, ``t_lc_sc``). Each row also
    holds the relative change against the reference: the largest N computed, without the
    correction. ``structure``, ``scenario``, ``solver`` None: the defaults of :func:`simulate`.
    """
    structure = dataclasses.replace(structure or Structure(), truncation="dropped")
    rows = []
    for N in progress(modes, "beam modes", show_progress):
        at = dataclasses.replace(structure, N=int(N))
        yes = simulate(params, scenario, structure=at, contact=contact, solver=solver)
        no = simulate(params, scenario, structure=at, contact="bonded", solver=solver)
        row = {"N": int(N), "acc_rms": yes.acc_rms, "Q_rms": yes.Q_rms, "t_lc": yes.t_lc, "lift_offs": yes.lift_offs,
               "acc_rms_no": no.acc_rms, "Q_rms_no": no.Q_rms}  # fmt: skip
        if static_correction:
            sc = simulate(params, scenario, structure=dataclasses.replace(at, truncation="static"), contact=contact, solver=solver)
            row.update(acc_rms_sc=sc.acc_rms, Q_rms_sc=sc.Q_rms, t_lc_sc=sc.t_lc)
        rows.append(row)
    ref = rows[-1]
    for row in rows:
        row["change_vs_reference"] = {
            key: (row[key] - ref[base]) / ref[base] if ref[base] else row[key] - ref[base] for key, base in CHANGES if key in row
        }
    return rows


#: The relative changes reported, each against the reference's uncorrected value.
CHANGES = (("acc_rms", "acc_rms"), ("Q_rms", "Q_rms"), ("t_lc", "t_lc"), ("acc_rms_no", "acc_rms_no"), ("Q_rms_no", "Q_rms_no"),
           ("acc_rms_sc", "acc_rms"), ("Q_rms_sc", "Q_rms"), ("t_lc_sc", "t_lc"))  # fmt: skip


@checked()
def format_table(rows: list[dict[str, Any]], V: float, contact: str, reference: int, paper_N: int) -> str:
    """The rows as text, with the change against the reference N."""
    lines = [
        f"convergence in N at {to_kmh(V):.1f} km/h ({contact}); change against N = {reference}",
        f"{'N':>3} {'T_LC s':>9} {'acc RMS':>9} {'Q RMS N':>9} {'acc NO':>9} {'Q NO':>9}   change: T_LC, acc, Q",
    ]
    corrected = "t_lc_sc" in rows[0]
    if corrected:
        lines[1] += "   | static correction: T_LC, acc, Q and their change"
    for r in rows:
        c = r["change_vs_reference"]
        mark = "  <- paper" if r["N"] == paper_N else ""
        line = (f"{r['N']:3d} {r['t_lc']:9.5f} {r['acc_rms']:9.5f} {r['Q_rms']:9.1f} {r['acc_rms_no']:9.5f} {r['Q_rms_no']:9.1f}"
                f"   {c['t_lc']:+.2e} {c['acc_rms']:+.2e} {c['Q_rms']:+.2e}")  # fmt: skip
        if corrected:
            line += (f"   | {r['t_lc_sc']:9.5f} {r['acc_rms_sc']:9.5f} {r['Q_rms_sc']:9.1f}"
                     f"   {c['t_lc_sc']:+.2e} {c['acc_rms_sc']:+.2e} {c['Q_rms_sc']:+.2e}")  # fmt: skip
        lines.append(line + mark)
    return "\n".join(lines)
