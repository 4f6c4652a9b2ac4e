"""The hybrid IDAS simulator against closed forms, a second solver and physical balances.

Tolerances are scaled by the solver's (scipy's practice): IDAS runs at rtol = 1e-8, atol = 1e-10.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from reference_solve_ivp import simulate_baseline

from wheelhop.model import IDAS, PaperRK4, Parameters, Scenario, Structure, from_kmh, simulate
from wheelhop.model.errors import ChatteringError, ParameterError, ProfileError, SolverError
from wheelhop.model.physics.roads import Pothole, Sine, TabularProfile
from wheelhop.model.solvers.events import EventKind

OPTIONS = IDAS()
SCALE = 1e3  # global error allowed, in units of the local tolerances


@pytest.fixture(scope="module")
def unilateral(paper: Parameters):
    return simulate(paper, contact="unilateral")


def at(kmh: float, **values: float) -> Scenario:
    return Scenario(V=from_kmh(kmh)).with_values(**values)


def test_flight_follows_the_free_two_mass_system(paper: Parameters, unilateral) -> None:
    """In flight the wheel and body obey M x'' + C x' + K x = g M: compare with expm."""
    v, g = paper.vehicle, paper.g
    lift = next(e.t for e in unilateral.switches if e.name == "lift-off")
    touch = next(e.t for e in unilateral.switches if e.name == "touch-down" and e.t > lift)
    A = np.zeros((5, 5))
    A[0, 2] = A[1, 3] = 1.0
    A[2, :4] = [-v.k1 / v.m1, v.k1 / v.m1, -v.c1 / v.m1, v.c1 / v.m1]
    A[3, :4] = [v.k1 / v.m2, -v.k1 / v.m2, v.c1 / v.m2, -v.c1 / v.m2]
    A[2, 4] = A[3, 4] = g
    n = unilateral.n
    k0 = int(np.nonzero((unilateral.t == lift) & (unilateral.s == 0.0))[0][0])
    y0 = np.array([*unilateral.x[k0, [0, 1]], *unilateral.x[k0, [n, n + 1]], 1.0])
    inside = np.nonzero((unilateral.t > lift) & (unilateral.t < touch))[0]
    assert inside.size > 100
    for k in inside[::10]:
        y = scipy.linalg.expm(A * (unilateral.t[k] - lift)) @ y0
        np.testing.assert_allclose(unilateral.x[k, [0, 1]], y[:2], atol=SCALE * (OPTIONS.rtol * 0.1 + OPTIONS.atol))
        np.testing.assert_allclose(unilateral.x[k, [n, n + 1]], y[2:4], atol=SCALE * (OPTIONS.rtol * 2.0 + OPTIONS.atol))


@pytest.mark.parametrize("contact", ["unilateral", "paper"])
@pytest.mark.parametrize("kmh", [15, 25])
def test_switch_conditions_hold(paper: Parameters, contact: str, kmh: int) -> None:
    """At each lift-off Q = 0; at each unilateral touch-down the wheel touches and presses
    (min(k2 dz, Q) = 0); at each paper touch-down Q = 0 - unless the switch is forced by a jump of
    the road rate at a kink, where the guard changes sign across the jump."""
    result = simulate(paper, at(kmh), contact=contact)
    v = paper.vehicle
    kinks = [e.t for e in result.events if e.kind is EventKind.DISCONTINUITY]
    assert result.switches
    tol = v.k2 * SCALE * (OPTIONS.rtol * 0.05 + OPTIONS.atol) + 1e-3  # [N]
    for e in result.switches:
        k = int(np.nonzero(result.t == e.t)[0][0])  # left limit: the mode that ends
        assert result.s[k] != result.s[k + 1] and result.t[k + 1] == e.t
        ends_contact = result.s[k] > 0.5
        Qraw = result.Q_if_contact[k]
        if min(abs(e.t - t) for t in kinks) < 1e-8:
            j = int(np.nonzero(np.isclose(result.t, e.t, atol=1e-8))[0][0])  # left limit at the kink
            before = result.Q_if_contact[j]
            assert (before > 0.0) == ends_contact  # the guard was positive before the jump
            continue
        if ends_contact or contact == "paper":
            assert abs(Qraw) < tol, (e, Qraw)
        else:
            assert min(v.k2 * result.dz[k], Qraw) == pytest.approx(0.0, abs=tol), e
            assert Qraw >= -tol and v.k2 * result.dz[k] >= -tol


@pytest.mark.parametrize("load_width", ["consistent", "paper"])
@pytest.mark.parametrize("contact", ["bonded", "unilateral"])
def test_energy_balance(paper: Parameters, contact: str, load_width: str) -> None:
    """E(t) - E(0) + dissipated - road work - patch work - switch jumps = 0 (see model.energy)."""
    result = simulate(paper, at(20), structure=Structure(load_width=load_width), contact=contact)
    E = result.energy
    jumps = np.zeros_like(E)
    for e in result.switches:
        k = int(np.nonzero(result.t == e.t)[0][0])
        jumps[k + 1 :] += E[k + 1] - E[k]
    c = result.cumulative_of
    work = c("road_work") + c("actuator_work") + c("patch_work") - c("dissipated")
    residual = E - E[0] - jumps - work
    scale = np.abs(c("dissipated")).max()
    assert np.abs(residual).max() < SCALE * OPTIONS.rtol * scale + 1e-6
    if load_width == "consistent":
        # The patch-mismatch work is small against the road's: the patch is short.
        assert abs(c("patch_work")[-1]) < 1e-3 * np.abs(c("road_work")).max()


def test_event_methods_agree(paper: Parameters) -> None:
    runs = {m: simulate(paper, solver=IDAS(events=m)) for m in ("auto", "casadi", "chunked")}
    ref = runs["chunked"]
    for name, r in runs.items():
        assert [e.name for e in r.switches] == [e.name for e in ref.switches], name
        np.testing.assert_allclose([e.t for e in r.switches], [e.t for e in ref.switches], atol=1e-6)
        assert r.acc_rms == pytest.approx(ref.acc_rms, rel=1e-6)
        assert r.t_lc == pytest.approx(ref.t_lc, abs=1e-6)


def test_auto_falls_back_where_casadi_events_fail(paper: Parameters) -> None:
    """At 30 km/h CasADi's events fail (IDAS 'tout too far back'); auto completes and agrees with
    the chunked root finding."""
    with pytest.raises(SolverError, match=r"at t = \d+\.\d+ s, mode (contact|flight)"):
        simulate(paper, at(30), solver=IDAS(events="casadi"), contact="paper")
    auto = simulate(paper, at(30), contact="paper")
    chunked = simulate(paper, at(30), contact="paper", solver=IDAS(events="chunked"))
    assert auto.stats["fallback_chunks"] >= 1
    np.testing.assert_allclose([e.t for e in auto.switches], [e.t for e in chunked.switches], atol=1e-6)


@pytest.mark.parametrize("N", [0, 5])
@pytest.mark.parametrize("contact", ["bonded", "unilateral", "paper"])
def test_idas_agrees_with_solve_ivp(paper: Parameters, N: int, contact: str) -> None:
    """An independent numpy + scipy solve_ivp implementation (tests/reference_solve_ivp.py)."""
    ref = simulate_baseline(paper, Scenario(), N, contact)
    r = simulate(paper, structure=Structure(N=N), contact=contact)
    assert [e.name for e in r.switches] == [k for _, k in ref.switches]
    np.testing.assert_allclose([e.t for e in r.switches], [t for t, _ in ref.switches], atol=1e-6)
    assert r.acc_rms == pytest.approx(ref.acc_rms, rel=SCALE * OPTIONS.rtol)
    assert r.Q_rms == pytest.approx(ref.Q_rms, rel=SCALE * OPTIONS.rtol)
    assert r.t_lc == pytest.approx(ref.t_lc, abs=1e-6)


def observed_order(dts: list[float], errors: list[float]) -> float:
    return float(np.polyfit(np.log(dts), np.log(errors), 1)[0])


@pytest.mark.parametrize("contact", ["bonded", "paper"])
def test_paper_rk4_converges_to_idas(paper: Parameters, contact: str) -> None:
    """The paper's fixed-step procedure converges to the IDAS solution as dt -> 0. Holding the patch
    and the mode over a step makes it first order; the test measures the order."""
    ref = simulate(paper, contact=contact, solver=IDAS(rtol=1e-10, atol=1e-12))
    dts = [1e-3, 5e-4, 2.5e-4]
    errors = []
    for dt in dts:
        r = simulate(paper, contact=contact, solver=PaperRK4(dt))
        errors.append(abs(r.acc_rms - ref.acc_rms) + abs(r.Q_rms - ref.Q_rms) / 1e4)
        if contact != "bonded":
            assert [e.name for e in r.switches] == [e.name for e in ref.switches]
            np.testing.assert_allclose([e.t for e in r.switches], [e.t for e in ref.switches], atol=2 * dt)
    assert errors[0] > errors[1] > errors[2]
    assert observed_order(dts, errors) == pytest.approx(1.0, abs=0.3)


def test_paper_rk4_agrees_with_solve_ivp_on_rigid_road(paper: Parameters) -> None:
    ref = simulate_baseline(paper, Scenario(), 0, "paper")
    r = simulate(paper, structure=Structure(N=0), contact="paper", solver=PaperRK4(1e-4))
    assert r.acc_rms == pytest.approx(ref.acc_rms, rel=2e-3)
    np.testing.assert_allclose([e.t for e in r.switches], [t for t, _ in ref.switches], atol=2e-4)


def test_paper_rk4_diverges_at_10_ms(paper: Parameters) -> None:
    """The notes: the fixed-step procedure blows up at dt = 10 ms with N = 5."""
    with pytest.raises(SolverError, match=r"diverged with dt = 0.01 s.*\(at t = [\d.]+ s, mode (contact|flight)\)"):
        simulate(paper, solver=PaperRK4(0.01))


def test_rms_does_not_depend_on_the_output_grid(paper: Parameters) -> None:
    fine = simulate(paper)
    coarse = simulate(paper, Scenario(dt=2e-3))
    assert coarse.acc_rms == pytest.approx(fine.acc_rms, rel=SCALE * OPTIONS.rtol)
    assert coarse.t_lc == pytest.approx(fine.t_lc, abs=1e-6)
    # whereas sampling the output grid does depend on it
    sampled = np.sqrt(np.mean(coarse.body_acc[::1] ** 2))
    assert abs(sampled - fine.acc_rms) > 1e3 * OPTIONS.rtol * fine.acc_rms


def test_result_contents(paper: Parameters, unilateral, tmp_path: Path) -> None:
    r = unilateral
    scenario = Scenario()
    n = Structure().N + 2
    assert r.x.shape == (r.t.size, 2 * n) and r.qdd.shape == (r.t.size, n)
    assert np.all(np.diff(r.t) >= 0) and r.t[0] == 0.0 and r.t[-1] == pytest.approx(scenario.tmax)
    kinks = [e.t for e in r.events if e.kind is EventKind.DISCONTINUITY]
    t0 = scenario.bump.t0
    assert kinks == pytest.approx([t0, t0 + scenario.bump.LE / scenario.V])
    # Q jumps by c2 * (jump of dr_C/dt) at bump entry: both limits are in the output.
    k = int(np.nonzero(r.t == kinks[0])[0][0])
    assert r.Q[k + 1] - r.Q[k] == pytest.approx(paper.vehicle.c2 * 4 * 0.15 / 0.8 * scenario.V, rel=1e-9)
    np.testing.assert_allclose(r.body_acc, r.qdd[:, 0], atol=1e-12)
    assert r.Q[r.s == 0.0].max() == 0.0 and r.lift_offs >= 1
    x, w = r.beam_field(np.array([paper.road.L / 2]))
    np.testing.assert_allclose(w[0], r.wC, atol=1e-15)
    # files
    for name in ("run.npz", "run.csv"):
        path = r.save(tmp_path / name)
        assert path.stat().st_size > 1000
    data = np.load(tmp_path / "run.npz")
    np.testing.assert_array_equal(data["body_acc"], r.body_acc)
    assert list(data["event_name"]).count("lift-off") == r.lift_offs
    text = (tmp_path / "run.csv").read_text().splitlines()
    assert text[0].startswith("# event t=")
    header = next(line for line in text if not line.startswith("#"))
    assert header.split(",")[:4] == ["t", "s", "u1", "u2"]
    with pytest.raises(ParameterError, match="must end in .npz or .csv"):
        r.save(tmp_path / "run.txt")


def test_integrals_over_windows(unilateral) -> None:
    r = unilateral
    whole = r.integral("acc_sq")
    assert r.integral("acc_sq", 0.0, 1.0) + r.integral("acc_sq", 1.0, r.t[-1]) == pytest.approx(whole, rel=1e-12)
    assert r.rms("acc", 0.0, 0.4) < 1e-6  # the car is at rest before the bump
    with pytest.raises(ParameterError, match="window"):
        r.integral("acc_sq", 2.0, 9.0)


def test_chattering_is_an_error(paper: Parameters) -> None:
    with pytest.raises(ChatteringError, match=r"more than max_events = 1 switches \(at t = 0.88\d+ s, mode contact\)"):
        simulate(paper, solver=IDAS(max_events=1))
    with pytest.raises(ChatteringError, match="Zeno"):
        simulate(paper, solver=IDAS(chatter_events=1, chatter_window=1.0))


def test_solver_failure_names_time_and_mode(paper: Parameters) -> None:
    with pytest.raises(SolverError, match=r"idas failed: .* \(at t = [\d.]+ s, mode contact\)"):
        simulate(paper, contact="bonded", solver=IDAS(max_num_steps=3))


def test_bad_inputs(paper: Parameters) -> None:
    with pytest.raises(ParameterError, match="^contact = 'sticky': must be one of unilateral, paper, bonded or a ContactLaw$"):
        simulate(paper, contact="sticky")
    with pytest.raises(ParameterError, match=r"^solver = 'euler': must be a Solver \(got str\)$"):
        simulate(paper, solver="euler")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"^scenario = 'bump': must be a Scenario \(got str\)$"):
        simulate(paper, "bump")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"^params = 3: must be a Parameters \(got int\)$"):
        simulate(3)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="^structure = 5: must be a Structure"):
        simulate(paper, structure=5)  # type: ignore[arg-type]
    with pytest.raises(ProfileError, match="covers 5.000 m but the run needs 20.833 m"):
        simulate(paper, Scenario(road=TabularProfile(np.arange(6.0), np.zeros(6))))
    with pytest.raises(ParameterError, match="events = 'fast': must be one of auto, casadi, chunked"):
        IDAS(events="fast")
    with pytest.raises(ParameterError, match="actuator = 'Skyhookish': must have force"):
        simulate(paper, actuator=type("Skyhookish", (), {})())
    skyhookish = type("Skyhookish", (), {"force": lambda self, t, x, s: 0.0, "sample_times": lambda self, tmax: np.zeros(0)})()
    with pytest.raises(ParameterError, match="^actuator = 'Skyhookish': is not supported by PaperRK4 .*: use Auto, IDAS, CVODES"):
        simulate(paper, solver=PaperRK4(), actuator=skyhookish)


def test_sine_road_starts_smoothly_from_rest(paper: Parameters) -> None:
    r = simulate(paper, Scenario(tmax=2.0, road=Sine(0.005, 4.0, 1.0)), contact="bonded")
    assert r.rms("acc", 0.0, 0.2) < 1e-6 and r.rms("acc", 1.0, 2.0) > 0.01


def test_a_switch_forced_by_a_kink_is_at_the_kink(paper: Parameters) -> None:
    """A pothole's edge under the wheel: the road's rate jumps, and with it the tyre damper's force
    by c2 x 12.5 m/s, from +20 kN to about -755 kN (the bonded law shows the jump). With unilateral
    contact the wheel lifts off at the edge itself, so no output point holds the contact-mode
    force past the edge: the smallest tyre force of the run is zero (to the root finder's last
    bits), not -755 kN."""
    scenario = Scenario(road=Pothole(0.15, 0.8, 0.05, start=Scenario().V * 0.5), tmax=1.0)
    bonded = simulate(paper, scenario, contact="bonded")
    unilateral = simulate(paper, scenario, contact="unilateral")
    assert bonded.Q_min < -5e5
    assert unilateral.Q_min >= -1e-3
    assert unilateral.switches[0].t == pytest.approx(0.5, abs=1e-12)  # the edge
    assert unilateral.switches[0].name == "lift-off"


def test_an_empty_cache_passed_in_is_the_one_used(paper: Parameters) -> None:
    """A fresh Cache() is empty, hence falsy: it must still be used, not the default one (it was
    not, and a test's fresh cache silently reused steppers built by other tests)."""
    from wheelhop.model import Cache, default_cache

    mine = Cache()
    before = len(default_cache)
    simulate(paper, Scenario(tmax=0.2), structure=Structure(N=1, pressure_law="cosine2"), cache=mine)
    assert len(mine) >= 3 and len(default_cache) == before  # model, problem, driven problem, stepper
