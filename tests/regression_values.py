"""The figures recorded before the redesign, and how the regression tests compare them.

``tests/data/regression_before_redesign.json`` was written once by the pre-redesign code (commit
a662cb2) from the cases of tests/regression/test_unchanged_since_redesign.py and of Table 1.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

BEFORE = json.loads((Path(__file__).parent / "data" / "regression_before_redesign.json").read_text())
REL = 1e-7  # relative, on every figure of a simulation (IDAS at rtol 1e-8)


def summary(r) -> dict:
    return {"acc_rms": r.acc_rms, "Q_rms": r.Q_rms, "t_lc": r.t_lc, "acc_peak": r.acc_peak, "Q_peak": r.Q_peak,
            "travel_max": r.travel_max, "lift_offs": r.lift_offs, "switches": [[e.t, e.name] for e in r.switches],
            "energy_end": float(r.energy[-1]), "dissipated": float(r.cumulative_of("dissipated")[-1])}  # fmt: skip


def same(now: object, before: object, rel: float = REL, where: str = "") -> None:
    if isinstance(before, dict):
        for key, value in before.items():
            same(now[key], value, rel, f"{where}/{key}")  # type: ignore[index]
    elif isinstance(before, list):
        assert len(now) == len(before), where  # type: ignore[arg-type]
        for i, (a, b) in enumerate(zip(now, before)):  # type: ignore[call-overload]
            same(a, b, rel, f"{where}[{i}]")
    elif isinstance(before, float):
        assert now == pytest.approx(before, rel=rel, abs=1e-12), where
    else:
        assert now == before, where
