"""Table 1 of the paper: RMS body acceleration and tyre force, with and without loss of contact.

The paper's "NO" columns are the bonded law (s = 1). Its "YES" columns leave the touch-down rule
under-specified (see the notes to the paper); wheelhop shows both the unilateral law (its default)
and the paper's own rule of section 3.5, step 10, beside the printed values.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from wheelhop.model.arguments import checked
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters, from_kmh
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.base import Solver
from wheelhop.model.solvers.result import SimulationResult
from wheelhop.model.solvers.simulate import simulate


@dataclass(frozen=True)
class PaperRow:
    """One column of the paper's Table 1 (the paper prints speeds as columns)."""

    speed_kmh: float
    acc_rms_yes: float
    acc_rms_no: float
    Q_rms_yes: float
    Q_rms_no: float
    t_lc: float


#: Table 1 as printed (the speed row lost its header and its first entry, 5 km/h, in the text).
PAPER_TABLE1: tuple[PaperRow, ...] = (
    PaperRow(5, 4.1897, 4.6052, 20860, 21052, 0.2111),
    PaperRow(10, 5.9293, 7.2719, 21677, 22877, 0.2736),
    PaperRow(15, 4.5593, 6.2176, 20904, 22605, 0.1955),
    PaperRow(20, 3.7019, 5.2483, 20657, 22948, 0.0976),
    PaperRow(25, 3.9686, 4.5286, 21025, 23841, 0.1422),
    PaperRow(30, 4.2066, 3.9934, 21441, 25135, 0.2370),
)

#: The acceptance bounds for the "NO" columns: relative error of acceleration and force RMS.
NO_TOLERANCE = {"acc_rms": 0.01, "Q_rms": 0.03}

WHY_YES_DIFFERS = (
    "The paper's YES columns cannot be reproduced: its touch-down rule (section 3.5, step 10) "
    "switches back to contact as soon as k2 dz + c2 dz' > 0, even with the wheel still above the road, "
    "and the paper gives neither its time step nor how it locates switches; the unilateral law touches "
    "down only when the wheel reaches the road and presses on it. Neither rule, located exactly, gives "
    "the printed values (up to {acc:.0f} % apart in acceleration RMS and up to {tlc:.1f}x in T_LC, computed above). "
    "wheelhop does not tune parameters or rules to hit them."
)


@checked()
def yes_gap(rows: Sequence[Table1Row]) -> tuple[float, float]:
    """How far the YES columns are from the paper's, over both rules and every row: the largest
    |relative gap| of the acceleration RMS [-] and the largest ratio of T_LC either way [-] (the
    figures :data:`WHY_YES_DIFFERS` and the README quote)."""
    acc, tlc = 0.0, 1.0
    for r in rows:
        for run in (r.yes, r.yes_paper_rule):
            acc = max(acc, abs(_relative(run.acc_rms, r.paper.acc_rms_yes)))
            if run.t_lc > 0.0:
                tlc = max(tlc, run.t_lc / r.paper.t_lc, r.paper.t_lc / run.t_lc)
    return acc, tlc


def _relative(value: float, reference: float) -> float:
    return (value - reference) / reference


@dataclass(frozen=True)
class Table1Row:
    """wheelhop's values at one speed, beside the paper's."""

    paper: PaperRow
    no: SimulationResult
    yes: SimulationResult
    yes_paper_rule: SimulationResult

    def as_dict(self) -> dict[str, Any]:
        p = self.paper
        return {
            "speed_kmh": p.speed_kmh,
            "acc_rms_yes": self.yes.acc_rms,
            "acc_rms_no": self.no.acc_rms,
            "Q_rms_yes": self.yes.Q_rms,
            "Q_rms_no": self.no.Q_rms,
            "t_lc": self.yes.t_lc,
            "lift_offs": self.yes.lift_offs,
            "acc_rms_yes_paper_rule": self.yes_paper_rule.acc_rms,
            "Q_rms_yes_paper_rule": self.yes_paper_rule.Q_rms,
            "t_lc_paper_rule": self.yes_paper_rule.t_lc,
            "paper": {
                "acc_rms_yes": p.acc_rms_yes,
                "acc_rms_no": p.acc_rms_no,
                "Q_rms_yes": p.Q_rms_yes,
                "Q_rms_no": p.Q_rms_no,
                "t_lc": p.t_lc,
            },
            "relative_error": {
                "acc_rms_no": _relative(self.no.acc_rms, p.acc_rms_no),
                "Q_rms_no": _relative(self.no.Q_rms, p.Q_rms_no),
                "acc_rms_yes": _relative(self.yes.acc_rms, p.acc_rms_yes),
                "Q_rms_yes": _relative(self.yes.Q_rms, p.Q_rms_yes),
                "t_lc": _relative(self.yes.t_lc, p.t_lc),
                "acc_rms_yes_paper_rule": _relative(self.yes_paper_rule.acc_rms, p.acc_rms_yes),
                "Q_rms_yes_paper_rule": _relative(self.yes_paper_rule.Q_rms, p.Q_rms_yes),
                "t_lc_paper_rule": _relative(self.yes_paper_rule.t_lc, p.t_lc),
            },
            "no_within_tolerance": self.no_within_tolerance,
        }

    @property
    def no_within_tolerance(self) -> bool:
        """Whether the NO columns meet the acceptance bounds of :data:`NO_TOLERANCE`."""
        p = self.paper
        return (
            abs(_relative(self.no.acc_rms, p.acc_rms_no)) <= NO_TOLERANCE["acc_rms"]
            and abs(_relative(self.no.Q_rms, p.Q_rms_no)) <= NO_TOLERANCE["Q_rms"]
        )


@checked()
def table1(
    params: Parameters | None = None,
    structure: Structure | None = None,
    scenario: Scenario | None = None,
    rows: Sequence[PaperRow] = PAPER_TABLE1,
    solver: Solver | None = None,
) -> list[Table1Row]:
    """Recompute Table 1: at each speed, the bonded run and the two contact laws.

    Parameters
    ----------
    params : Parameters, optional
        Physical parameters; default the paper's data.
    structure : Structure, optional
        Beam modes, pressure law, load width; default the paper's N = 5, uniform.
    scenario : Scenario, optional
        The bump, horizon and output step; its speed is replaced by each row's.
    rows : sequence of PaperRow
        Speeds (and printed values) to recompute.
    solver : Solver, optional
        Default IDAS.
    """
    scenario = scenario or Scenario()
    out = []
    for row in rows:
        at = dataclasses.replace(scenario, V=from_kmh(row.speed_kmh))
        runs = {law: simulate(params, at, structure=structure, contact=law, solver=solver) for law in ("bonded", "unilateral", "paper")}
        out.append(Table1Row(paper=row, no=runs["bonded"], yes=runs["unilateral"], yes_paper_rule=runs["paper"]))
    return out


@checked()
def format_table(rows: Sequence[Table1Row]) -> str:
    """Table 1 as text: wheelhop beside the paper, with relative errors."""
    lines = [
        "Table 1: RMS over [0, tmax]; Q includes the static load. wheelhop (paper) [relative error]",
        f"{'V km/h':>6} | {'acc NO m/s2':>26} | {'Q NO N':>24} | {'acc YES unilateral':>26} | "
        f"{'acc YES paper rule':>19} | {'Q YES unilateral':>24} | {'T_LC unilateral s':>25} | {'T_LC paper rule':>15}",
    ]
    for r in rows:
        d = r.as_dict()
        e, p = d["relative_error"], d["paper"]
        lines.append(
            f"{d['speed_kmh']:6.0f} | {d['acc_rms_no']:7.4f} ({p['acc_rms_no']:.4f}) [{e['acc_rms_no']:+6.2%}] | "
            f"{d['Q_rms_no']:6.0f} ({p['Q_rms_no']:.0f}) [{e['Q_rms_no']:+6.2%}] | "
            f"{d['acc_rms_yes']:7.4f} ({p['acc_rms_yes']:.4f}) [{e['acc_rms_yes']:+6.1%}] | "
            f"{d['acc_rms_yes_paper_rule']:7.4f} [{e['acc_rms_yes_paper_rule']:+6.1%}] | "
            f"{d['Q_rms_yes']:6.0f} ({p['Q_rms_yes']:.0f}) [{e['Q_rms_yes']:+6.1%}] | "
            f"{d['t_lc']:6.4f} ({p['t_lc']:.4f}) [{e['t_lc']:+7.1%}] | "
            f"{d['t_lc_paper_rule']:6.4f} [{e['t_lc_paper_rule']:+7.1%}]"
        )
    ok = all(r.no_within_tolerance for r in rows)
    lines.append(
        f"NO columns within {NO_TOLERANCE['acc_rms']:.0%} (acceleration) and {NO_TOLERANCE['Q_rms']:.0%} (force) "
        f"of the paper at every speed: {'yes' if ok else 'NO'}"
    )
    acc, tlc = yes_gap(rows)
    lines.append(WHY_YES_DIFFERS.format(acc=100.0 * acc, tlc=tlc))
    return "\n".join(lines)
