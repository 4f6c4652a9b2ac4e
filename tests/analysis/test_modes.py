"""Modal analysis: labels, real poles for overdamped modes, damping ratios."""

from __future__ import annotations

import math

import pytest

from wheelhop.analysis.studies.modes import modes
from wheelhop.model import ContactState, Parameters, Structure
from wheelhop.model.linearise import linearise


def test_paper_wheel_hop_is_overdamped(paper: Parameters) -> None:
    found = modes(linearise(paper), paper)
    hop = [m for m in found if m.label == "wheel hop"]
    assert len(hop) == 2 and all(m.real and m.f_hz is None for m in hop)
    l1, l2 = (m.eigenvalue.real for m in hop)
    for m in hop:
        assert m.zeta >= 1.0 and m.zeta == pytest.approx(-(l1 + l2) / (2 * math.sqrt(l1 * l2)))
        assert m.time_constant_s == pytest.approx(-1.0 / m.eigenvalue.real)
    body = next(m for m in found if m.label == "body bounce")
    assert not body.real and 1.5 < body.f_hz < 2.2 and 0 < body.zeta < 1
    labels = [m.label for m in found if not m.real]
    assert sorted(labels) == sorted(["body bounce"] + [f"beam mode {k}" for k in range(1, 6)])  # one each
    for m in found:
        assert sum(m.shares.values()) == pytest.approx(1.0)
        assert max(abs(v) for v in m.shape.values()) == pytest.approx(1.0)


def test_rigid_road_pair_zeta_from_closed_form(paper: Parameters) -> None:
    """With a small tyre damping the wheel hop is a complex pair: f and zeta follow from its
    eigenvalue, and it sits near sqrt((k1 + k2) / m2) / 2 pi."""
    params = paper.with_values(c2=300.0)
    found = modes(linearise(params, Structure(N=0)), params)
    hop = next(m for m in found if m.label == "wheel hop")
    v = params.vehicle
    assert not hop.real
    assert hop.f_hz == pytest.approx(math.sqrt((v.k1 + v.k2) / v.m2) / (2 * math.pi), rel=0.05)
    assert hop.zeta == pytest.approx(-hop.eigenvalue.real / abs(hop.eigenvalue))
    assert hop.f_damped_hz == pytest.approx(hop.eigenvalue.imag / (2 * math.pi))


def test_flight_has_rigid_body_motion(paper: Parameters) -> None:
    found = modes(linearise(paper, Structure(N=2), ContactState.FLIGHT), paper)
    rigid = [m for m in found if m.label == "rigid-body motion"]
    assert len(rigid) == 2 and all(m.zeta is None and m.time_constant_s is None for m in rigid)
    beam = [m for m in found if m.label.startswith("beam mode")]
    assert all(m.beam_share == pytest.approx(1.0) for m in beam)
