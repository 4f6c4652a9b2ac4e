"""Accelerations' maxima between output points (wheelhop.model.solvers.peaks): re-integrated from
the stored state at the point before each candidate, with the run's solver and tolerances. Against
Frýba's closed form (one mode: the force's passage and the free vibration after it, whose peaks
fall between output points 3 rad apart), and against a run at a 10x finer output step."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reference_moving_loads import fryba_modal

from wheelhop.model.physics.crossing import CrossingStructure
from wheelhop.model.physics.span import Span
from wheelhop.model.physics.vehicles import MovingForce, Passage
from wheelhop.model.solvers.crossing import simulate_crossing
from wheelhop.model.solvers.idas import IDAS
from wheelhop.model.solvers.peaks import FINE_TURN
from wheelhop.model.traffic import Traffic

SPAN = Span()
P = 1e5
SOLVER = IDAS(rtol=1e-10, atol=1e-12)


def _run(N: int, dt: float, after: float, alpha: float = 0.5):  # type: ignore[no-untyped-def]
    V = alpha * SPAN.critical_speed()
    traffic = Traffic(passages=(Passage(MovingForce(P), V=V),), after=after, dt=dt)
    return V, simulate_crossing(SPAN, traffic, structure=CrossingStructure(N=N, kinds=("force",)), solver=SOLVER)


def test_one_modes_acceleration_peak_against_the_closed_form() -> None:
    """Mode 1 alone, output every 0.1 s (3 rad of the mode per step): the largest mid-span
    acceleration and its time against T_1'' from Frýba's closed form on a 1 us grid (the force's
    load 2 P / (mu L) sin(pi V t / L) - omega_1^2 T_1 on the span, -omega_1^2 T_1 after it)."""
    omega = float(SPAN.frequencies(1)[0])
    dt = 3.0 / omega
    V, r = _run(1, dt, after=0.1)
    assert not r.acceleration_resolved and "re-integrated" in r.summary()["accelerations_read"]
    t = np.arange(0.0, r.t[-1], 1e-6)
    T, _ = fryba_modal(t, 1, P, SPAN.L, SPAN.EI, SPAN.mu, V)
    on = t <= SPAN.L / V
    acc = np.where(on, 2 * P / (SPAN.mu * SPAN.L) * np.sin(math.pi * V * t / SPAN.L), 0.0) - omega**2 * T
    k = int(np.argmax(np.abs(acc)))
    value, when = r.midspan_acceleration_peak()
    # The fine step turns the mode 0.5 rad: the cubic through it is within turn^4 / 384 (1.6e-4) of
    # the peak (measured: 3e-6); the grid of the closed form within (omega 1 us)^2 / 8. A relative
    # error e of a peak's value moves its time by up to sqrt(2 e) / omega.
    bound = FINE_TURN**4 / 384 + 1e-8
    assert value == pytest.approx(abs(acc[k]), rel=bound)
    assert when == pytest.approx(t[k], abs=math.sqrt(2 * bound) / omega)
    points = np.max(np.abs(r.signals["acc_mid"]))
    assert points < 0.5 * value  # the output points alone miss the peak (by 59 %)


def test_five_modes_against_a_run_at_a_ten_times_finer_step() -> None:
    """Five modes at 10 ms (the fastest turning 7.5 rad per step: maxima re-integrated) against the
    same run at 1 ms (0.75 rad: the cubic through the points, within turn^4 / 384 = 8e-4):
    mid-span and anywhere on the deck."""
    omega = float(SPAN.frequencies(5)[-1])
    coarse_dt = 7.5 / omega
    _, coarse = _run(5, coarse_dt, after=0.1, alpha=0.2)
    _, fine = _run(5, coarse_dt / 10, after=0.1, alpha=0.2)
    assert not coarse.acceleration_resolved and fine.acceleration_resolved
    bound = (omega * coarse_dt / 10) ** 4 / 384 + FINE_TURN**4 / 384
    # The values (measured: 7e-7 apart, the points alone 13 % low); not where and when: the undamped
    # span has peaks equal to within the bound elsewhere (the time is checked on the closed form).
    value, reference = coarse.midspan_acceleration_peak()[0], fine.midspan_acceleration_peak()[0]
    assert value == pytest.approx(reference, rel=bound)
    assert value > (1 + 1e-1) * np.max(np.abs(coarse.signals["acc_mid"]))  # what the points alone miss
    deck, deck_reference = coarse.deck_acceleration(), fine.deck_acceleration()
    assert deck[0] == pytest.approx(deck_reference[0], rel=bound)


def test_a_pickled_result_reads_its_accelerations_at_the_output_points() -> None:
    """The solver does not travel with a pickled result (to or from a worker): it says so."""
    import pickle

    _, r = _run(1, 3.0 / float(SPAN.frequencies(1)[0]), after=0.1)
    back = pickle.loads(pickle.dumps(r))
    assert back.reintegration is None and "output points only" in back.summary()["accelerations_read"]
    assert back.summary()["max_midspan_acceleration"] == pytest.approx(float(np.max(np.abs(r.signals["acc_mid"]))), rel=1e-12)


def test_the_vehicles_peaks_say_how_far_off_the_output_points_can_be() -> None:
    """A vehicle's body_acc_peak is read at the output points, and the summary says by how much a
    peak can be missed: the fastest own mode of the vehicles (the half car's axle hop, from its
    M, C, K here) and the angle it turns per step; a cosine sampled every ``turn`` rad has its
    largest sample at least cos(turn / 2) of the peak (checked on a dense phase sweep)."""
    from wheelhop.model.physics.vehicle_library import built_in

    car = built_in("half-car")
    traffic = Traffic(passages=(Passage(car, V=20.0),), dt=2e-3)
    r = simulate_crossing(SPAN, traffic, structure=CrossingStructure(N=2).fitted(traffic.passages))
    note = r.summary()["vehicle_accelerations_read"]
    M, _, K = car.matrices()
    f = float(np.sqrt(np.max(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * math.pi))  # undamped, the fastest
    turn = 2 * math.pi * max(car.natural_frequencies()) * traffic.dt
    assert f"({max(car.natural_frequencies()):.3g} Hz)" in note and f"turns {turn:.2g} rad" in note
    assert max(car.natural_frequencies()) == pytest.approx(f, rel=0.05)  # damped against undamped
    worst = min(np.max(np.cos(phase + turn * np.arange(-3, 4))) for phase in np.linspace(0.0, turn, 101))
    assert worst >= math.cos(turn / 2) - 1e-15 and f"{100 * (1 - math.cos(turn / 2)):.2g} % low at most" in note
