"""Table 1: acceptance of the "NO" columns against the paper's printed values."""

from __future__ import annotations

import pytest

from wheelhop.analysis.studies.table1 import NO_TOLERANCE, PAPER_TABLE1, format_table, table1


@pytest.fixture(scope="module")
def rows():
    return table1()


def test_no_columns_reproduce_the_paper(rows) -> None:
    """Within 1 % (acceleration RMS) and 3 % (force RMS) at every speed."""
    for r in rows:
        d = r.as_dict()
        assert abs(d["relative_error"]["acc_rms_no"]) <= NO_TOLERANCE["acc_rms"], d["speed_kmh"]
        assert abs(d["relative_error"]["Q_rms_no"]) <= NO_TOLERANCE["Q_rms"], d["speed_kmh"]
        assert r.no_within_tolerance


def test_rows_carry_both_contact_laws_and_the_papers_values(rows) -> None:
    assert [r.paper.speed_kmh for r in rows] == [5, 10, 15, 20, 25, 30]
    for r, printed in zip(rows, PAPER_TABLE1):
        d = r.as_dict()
        assert d["paper"]["t_lc"] == printed.t_lc
        assert d["t_lc"] > 0 and d["t_lc_paper_rule"] > 0  # the wheel leaves the road at every speed
        assert r.no.t_lc == 0.0 and r.no.Q_min < 0.0  # bonded: the tyre goes into tension
        assert r.yes.Q_min > -1e-3 and r.yes_paper_rule.Q_min > -1e-3  # unilateral: it never pulls
    text = format_table(rows)
    assert "within 1% (acceleration) and 3% (force) of the paper at every speed: yes" in text
    assert "cannot be reproduced" in text


def test_table1_unchanged_since_the_redesign() -> None:
    """Every figure of Table 1 as the code before the redesign computed it (to solver tolerance),
    with IDAS, the solver it was recorded with."""
    from regression_values import BEFORE, same, summary

    from wheelhop.model import IDAS

    rows = table1(solver=IDAS())
    now = [{"speed_kmh": r.paper.speed_kmh, "no": summary(r.no), "yes": summary(r.yes), "paper_rule": summary(r.yes_paper_rule)} for r in rows]
    same(now, BEFORE["table1"])


def test_the_yes_gap_in_the_text_is_the_computed_one(rows) -> None:
    """The text's "up to X % ... Y x" figures are computed from the rows, and the user guide's
    Table 1 section quotes the same figures."""
    from doc_sources import DOCS

    from wheelhop.analysis.studies.table1 import yes_gap

    acc, tlc = yes_gap(rows)
    worst = max(abs(run.acc_rms / r.paper.acc_rms_yes - 1.0) for r in rows for run in (r.yes, r.yes_paper_rule))
    assert acc == pytest.approx(worst, rel=1e-12) and tlc > 1.0
    text = format_table(rows)
    assert f"up to {100 * acc:.0f} % apart in acceleration RMS and up to {tlc:.1f}x in T_LC" in text
    guide = " ".join((DOCS / "guide" / "simulation.rst").read_text(encoding="utf-8").split())
    assert f"up to {100 * acc:.0f} % apart in acceleration RMS and up to {tlc:.1f}x in T_LC" in guide
