"""ISO 8608 random roads: Lyapunov RMS against the band integral and Monte Carlo simulation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import norm

from wheelhop.analysis.random_road import (
    RoadSpectrum,
    loss_of_contact_probability,
    monte_carlo,
    response_psd,
    rms_band_integral,
    rms_lyapunov,
)
from wheelhop.model.linearise import linearise
from wheelhop.model.parameters import ISO8608, Parameters, from_kmh
from wheelhop.model.statics import static_state


@pytest.fixture(scope="module")
def sixty(paper: Parameters) -> Parameters:
    return paper.with_values(V=from_kmh(60))


def test_road_velocity_is_white_in_the_band(sixty: Parameters) -> None:
    road = RoadSpectrum("C", sixty.run.V)
    lo, hi = road.band_hz
    assert (lo, hi) == pytest.approx((0.011 * sixty.run.V, 2.83 * sixty.run.V))
    f = np.geomspace(lo, hi, 7)
    np.testing.assert_allclose((2 * math.pi * f) ** 2 * road.height_psd(f), road.velocity_psd, rtol=1e-12)
    assert road.height_psd(np.array([lo / 2, 2 * hi])).tolist() == [0.0, 0.0]
    # G_d(n) of the class, converted from space to time: G(f) = G_d(f / V) / V
    n = 0.5
    assert road.height_psd(np.array([n * sixty.run.V]))[0] == pytest.approx(256e-6 * (n / 0.1) ** -2 / sixty.run.V)


@pytest.mark.parametrize("kmh", [30, 60, 100])
def test_lyapunov_matches_the_band_integral(paper: Parameters, kmh: float) -> None:
    params = paper.with_values(V=from_kmh(kmh))
    sys = linearise(params)
    road = RoadSpectrum("D", params.run.V)
    lyap, band = rms_lyapunov(sys, road), rms_band_integral(sys, road)
    for key in ("body_acc", "Q_dyn", "travel", "tyre_deflection"):
        assert lyap[key] == pytest.approx(band[key], rel=0.035), key
    # RMS scales with sqrt(G_d(n0)): class D has 4x class C's G_d
    c = rms_lyapunov(sys, RoadSpectrum("C", params.run.V))
    assert lyap["body_acc"] == pytest.approx(2.0 * c["body_acc"], rel=1e-9)


def test_response_psd_integrates_to_the_band_rms(sixty: Parameters) -> None:
    sys = linearise(sixty)
    road = RoadSpectrum("C", sixty.run.V)
    lo, hi = road.band_hz
    f = np.geomspace(lo, hi, 20000)
    psd = response_psd(sys, road, f)
    band = rms_band_integral(sys, road, points=20000)
    assert math.sqrt(np.trapezoid(psd["body_acc"], f)) == pytest.approx(band["body_acc"], rel=1e-12)


def test_lyapunov_against_monte_carlo(sixty: Parameters) -> None:
    """Bonded hybrid simulations on six seeded ISO 8608 profiles, 40 s each: the RMS values agree
    with the Lyapunov prediction within 5 %."""
    sys = linearise(sixty)
    lyap = rms_lyapunov(sys, RoadSpectrum("C", sixty.run.V))
    mc = monte_carlo(sixty, "C", runs=6, duration=40.0, flight=False, show_progress=False)
    for key in ("body_acc", "Q_dyn"):
        assert mc.rms[key] == pytest.approx(lyap[key], rel=0.05), key
        assert mc.rms_sem[key] < 0.02 * mc.rms[key]  # the comparison is resolved


def test_loss_of_contact_probability(sixty: Parameters) -> None:
    st = static_state(sixty)
    sigma = 8000.0
    assert loss_of_contact_probability(st.Q0, sigma) == pytest.approx(norm.cdf(-st.Q0 / sigma), rel=1e-12)
    assert loss_of_contact_probability(st.Q0, 0.0) == 0.0


def test_bad_class(sixty: Parameters) -> None:
    from wheelhop.model.errors import ParameterError

    with pytest.raises(ParameterError, match="class = 'J'"):
        _ = RoadSpectrum("J", sixty.run.V).velocity_psd
    assert ISO8608().classes() == tuple("ABCDEFGH")
