"""Convergence of the results in the number of beam modes N (the paper chose N = 5)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from wheelhop.analysis.progress import progress
from wheelhop.model.parameters import Parameters
from wheelhop.model.simulate import simulate


def convergence(
    params: Parameters,
    modes: Sequence[int] = tuple(range(1, 21)),
    contact: str = "unilateral",
    show_progress: bool = True,
) -> list[dict[str, Any]]:
    """T_LC and the RMS values for each N, with and without loss of contact.

    Each row also holds the relative change against the largest N computed (the reference).
    """
    rows = []
    for N in progress(modes, "beam modes", show_progress):
        p = params.with_values(N=int(N))
        yes = simulate(p, contact=contact)
        no = simulate(p, contact="bonded")
        rows.append(
            {
                "N": int(N),
                "acc_rms": yes.acc_rms,
                "Q_rms": yes.Q_rms,
                "t_lc": yes.t_lc,
                "lift_offs": yes.lift_offs,
                "acc_rms_no": no.acc_rms,
                "Q_rms_no": no.Q_rms,
            }
        )
    ref = rows[-1]
    for row in rows:
        row["change_vs_reference"] = {
            key: (row[key] - ref[key]) / ref[key] if ref[key] else row[key] - ref[key]
            for key in ("acc_rms", "Q_rms", "t_lc", "acc_rms_no", "Q_rms_no")
        }
    return rows
