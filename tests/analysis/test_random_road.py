"""ISO 8608 random roads: Lyapunov RMS against the band integral and Monte Carlo simulation."""

from __future__ import annotations

import math
import shutil
import warnings

import numpy as np
import pytest

from wheelhop.analysis.studies.random_road import (
    RoadSpectrum,
    _check_conditions,
    loss_of_contact_probability,
    monte_carlo,
    random_road_study,
    response_psd,
    rms_band_integral,
    rms_lyapunov,
)
from wheelhop.model import CompiledRK4, Parameters, Structure, from_kmh
from wheelhop.model.errors import ParameterError, WheelhopWarning
from wheelhop.model.linearise import linearise
from wheelhop.model.physics.iso8608 import ISO8608

V60 = from_kmh(60)


def test_road_velocity_is_white_in_the_band() -> None:
    road = RoadSpectrum("C", V60)
    lo, hi = road.band_hz
    assert (lo, hi) == pytest.approx((0.011 * V60, 2.83 * V60))
    f = np.geomspace(lo, hi, 7)
    np.testing.assert_allclose((2 * math.pi * f) ** 2 * road.height_psd(f), road.velocity_psd, rtol=1e-12)
    assert road.height_psd(np.array([lo / 2, 2 * hi])).tolist() == [0.0, 0.0]
    # G_d(n) of the class, converted from space to time: G(f) = G_d(f / V) / V
    n = 0.5
    assert road.height_psd(np.array([n * V60]))[0] == pytest.approx(256e-6 * (n / 0.1) ** -2 / V60)


@pytest.mark.parametrize("kmh", [30, 60, 100])
def test_lyapunov_matches_the_band_integral(paper: Parameters, kmh: float) -> None:
    sys = linearise(paper)
    road = RoadSpectrum("D", from_kmh(kmh))
    lyap, band = rms_lyapunov(sys, road), rms_band_integral(sys, road)
    for key in ("body_acc", "Q_dyn", "travel", "tyre_deflection"):
        assert lyap[key] == pytest.approx(band[key], rel=0.035), key
    # RMS scales with sqrt(G_d(n0)): class D has 4x class C's G_d
    c = rms_lyapunov(sys, RoadSpectrum("C", from_kmh(kmh)))
    assert lyap["body_acc"] == pytest.approx(2.0 * c["body_acc"], rel=1e-9)


def test_response_psd_against_a_direct_solve(paper: Parameters) -> None:
    """|H(j w)|^2 G_z(f), H = (C (j w I - A)^-1 B + D) j w by a dense complex solve (not python-control)."""
    sys = linearise(paper)
    road = RoadSpectrum("C", V60)
    f = np.array([0.7, 1.85, 9.0, 31.0])
    psd = response_psd(sys, road, f, ("body_acc", "Q_dyn"))
    A, B, C, D = (np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D))
    iv = sys.input_labels.index("road_velocity")
    for k, name in ((sys.output_labels.index("body_acc"), "body_acc"), (sys.output_labels.index("Q_dyn"), "Q_dyn")):
        for i, fi in enumerate(f):
            s = 2j * math.pi * fi
            H = (C[k] @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B[:, iv]) + D[k, iv]) * s
            assert psd[name][i] == pytest.approx(abs(H) ** 2 * road.height_psd(np.array([fi]))[0], rel=1e-9)


@pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None, reason="no C compiler")
@pytest.mark.slow
def test_lyapunov_against_monte_carlo(paper: Parameters) -> None:
    """Bonded hybrid simulations on six seeded ISO 8608 profiles, 40 s each: the RMS values agree
    with the Lyapunov prediction within 5 %. The rigid road keeps it short: each profile is a new
    road shape, hence a new compiled library (1.4 s at N = 0, 4.6 s at N = 5); the runs use the
    compiled RK4 path (tested against IDAS in tests/model/test_compiled.py), 3x faster than IDAS
    on this road at N = 0 and 25x at N = 5."""
    structure = Structure(N=0)
    sys = linearise(paper, structure)
    road = RoadSpectrum("C", V60)
    lyap = rms_lyapunov(sys, road)
    mc = monte_carlo(paper, road, structure, runs=6, duration=40.0, flight=False, solver=CompiledRK4(), show_progress=False)
    for key in ("body_acc", "Q_dyn"):
        assert mc.rms[key] == pytest.approx(lyap[key], rel=0.05), key
        assert mc.rms_sem[key] < 0.02 * mc.rms[key]  # the comparison is resolved


def test_loss_of_contact_probability() -> None:
    """P(Q < 0) of a Gaussian: one sigma below the mean is 15.87 %, two sigma 2.275 % (tables)."""
    assert loss_of_contact_probability(8000.0, 8000.0) == pytest.approx(0.158655, rel=1e-5)
    assert loss_of_contact_probability(16000.0, 8000.0) == pytest.approx(0.0227501, rel=1e-5)
    assert loss_of_contact_probability(19620.0, 0.0) == 0.0


def test_bad_class() -> None:
    with pytest.raises(ParameterError, match="class = 'J'"):
        RoadSpectrum("J", V60)
    assert ISO8608().classes() == tuple("ABCDEFGH")


def test_studies_outside_their_methods_conditions_warn(paper: Parameters) -> None:
    """At 2 km/h the band ends at 1.57 Hz, on the body mode: the Lyapunov solve's rational band
    edge is 28 % off the exact band integral; and 5 s hold 8 periods of the band's top. Both are
    said, the study still returns; at 60 km/h with 30 s neither is."""
    rigid = Structure(N=0)
    with pytest.warns(WheelhopWarning) as caught:
        study = random_road_study(paper, RoadSpectrum("C", from_kmh(2)), rigid, runs=1, duration=5.0, show_progress=False)
    messages = [str(w.message) for w in caught]
    assert any("Lyapunov RMS of body_acc is +28 %" in m for m in messages)
    assert any("holds 8 periods" in m and "at least 64 s" in m for m in messages)
    assert study["monte_carlo"]["runs"] == 1
    sys = linearise(paper, rigid)
    road = RoadSpectrum("C", V60)
    with warnings.catch_warnings():
        warnings.simplefilter("error", WheelhopWarning)
        _check_conditions(rms_lyapunov(sys, road), rms_band_integral(sys, road), road, 30.0)
