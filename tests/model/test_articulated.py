"""The articulated tractor-semitrailer against references written here: its reduced mass and
stiffness matrices from the two free bodies and the hinge constraint, its natural frequencies,
its static loads against the statics of the two bodies, and on a span the energy balance, the
axles' spacing and a lift-off per axle."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
import scipy.linalg

from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.articulated import articulated
from wheelhop.model.physics.axles import Axle
from wheelhop.model.physics.crossing import CrossingStructure, build_crossing_model
from wheelhop.model.physics.roads import Flat, ParabolicBump, Sine
from wheelhop.model.physics.span import Span
from wheelhop.model.physics.vehicle_library import built_in
from wheelhop.model.physics.vehicles import Passage
from wheelhop.model.solvers.crossing import crossing_problem, simulate_crossing
from wheelhop.model.solvers.idas import IDAS
from wheelhop.model.traffic import Traffic

G = 9.81
EPS = np.finfo(float).eps
TRUCK = built_in("tractor-semitrailer")


def free_body_matrices(v):  # type: ignore[no-untyped-def]
    """M and K in (z1, theta1, theta2, u_1..u_5), from the free bodies (z1, theta1, z2, theta2)
    and the hinge z2 = z1 + h1 theta1 - h2 theta2 as the map T: q -> free coordinates."""
    h1, h2 = v.hinge_tractor, v.hinge_trailer
    axles = v.tractor_axles + v.trailer_axles
    n = len(axles)
    T = np.zeros((4 + n, 3 + n))
    T[0, 0] = T[1, 1] = T[3, 2] = 1.0
    T[2, :3] = [1.0, h1, -h2]
    T[4:, 3:] = np.eye(n)
    M = np.diag([v.tractor_mass, v.tractor_pitch_inertia, v.trailer_mass, v.trailer_pitch_inertia] + [a.mass for a in axles])
    K = np.zeros((4 + n, 4 + n))
    for i, a in enumerate(axles):
        e = np.zeros(4 + n)
        if i < len(v.tractor_axles):
            e[0], e[1] = 1.0, a.position  # the tractor's point above the axle
        else:
            e[2], e[3] = 1.0, a.position  # the semitrailer's
        e[4 + i] = -1.0
        K += a.k_suspension * np.outer(e, e)
        K[4 + i, 4 + i] += a.k_tyre
    return T.T @ M @ T, T.T @ K @ T


def test_matrices_from_the_free_bodies_and_the_hinge() -> None:
    M, K = free_body_matrices(TRUCK)
    Mm, _, Km = TRUCK.matrices()
    np.testing.assert_allclose(Mm, M, rtol=0.0, atol=16 * EPS * np.abs(M).max())
    np.testing.assert_allclose(Km, K, rtol=0.0, atol=16 * EPS * np.abs(K).max())
    expected = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True)) / (2.0 * math.pi)
    np.testing.assert_allclose(TRUCK.natural_frequencies(), np.sort(expected), rtol=1e-10)
    # The crossing block, linearised off the span, is [[0, I], [-M^-1 K, -M^-1 C]].
    structure = CrossingStructure(N=2).fitted((Passage(TRUCK),))
    model, problem = build_crossing_model(structure, Flat()), crossing_problem(structure, Flat())
    base = problem.base_vector((Span(), G), Traffic(passages=(Passage(TRUCK, V=20.0, entry=5.0),), approach=200.0))
    Jac = np.array(ca.Function("J", [model.t, model.x, model.s, model.base], [ca.jacobian(model.xdot, model.x)])(0.0, np.zeros(model.nx), 1.0, base))
    o, n = model.state_offsets[0], 8
    block = Jac[o + n :, o : o + n]
    ref = -np.linalg.solve(M, K)
    np.testing.assert_allclose(block, ref, rtol=0.0, atol=1e-12 * np.abs(ref).max())


def test_static_loads_against_the_statics_of_the_two_bodies() -> None:
    """Sum of the loads = the weight; the semitrailer's moment about the hinge, sum F_j (h2 - b_j)
    = M_t g h2; the whole vehicle's moment about the tractor's centre of gravity (F the sprung
    loads, stiffness-independent relations)."""
    v = TRUCK
    loads = np.array([W for W, _ in v.static_loads(G)])
    axles = v.tractor_axles + v.trailer_axles
    F = loads - G * np.array([a.mass for a in axles])
    assert loads.sum() == pytest.approx(G * (v.tractor_mass + v.trailer_mass + sum(a.mass for a in axles)), rel=1e-12)
    b = np.array([a.position for a in v.trailer_axles])
    h1, h2 = v.hinge_tractor, v.hinge_trailer
    assert F[3:] @ (h2 - b) == pytest.approx(v.trailer_mass * G * h2, rel=1e-12)
    a = np.array([x.position for x in v.tractor_axles])
    arms = np.concatenate([a, h1 + b - h2])
    assert F @ arms == pytest.approx(v.trailer_mass * G * (h1 - h2), rel=1e-10)
    with pytest.raises(ParameterError, match="behind the tractor"):
        articulated(v.tractor_axles, (Axle(position=9.0), Axle(position=8.0)), hinge_tractor=-2.15, hinge_trailer=6.15)
    with pytest.raises(ParameterError, match="layouts"):
        articulated(v.tractor_axles, v.trailer_axles[:1])


def test_a_crossing_balances_its_energy_and_spaces_its_axles() -> None:
    """On a damped span over a sine road, bonded: E(t) - E(0) = -D + W_road + W_patch + W_conv;
    the axles ride at their offsets behind the front axle."""
    traffic = Traffic(passages=(Passage(TRUCK, V=22.0, entry=0.1),), road=Sine(0.003, 3.0), approach=15.0)
    r = simulate_crossing(Span(zeta=0.02), traffic, structure=CrossingStructure(N=6, kinds=(Passage(TRUCK).kind,), contact="bonded"), solver=IDAS())
    E, c = r.signals["energy"], r.cumulative
    residual = np.sum(np.diff(E - (-c[:, 0] + c[:, 1] + c[:, 2] + c[:, 3])))
    assert abs(residual) < 1e-5 * np.max(np.abs(c)) and abs(r.integral("convective_work")) > 100 * abs(residual)
    np.testing.assert_allclose(r.signals["position"][:, :1] - r.signals["position"], np.broadcast_to(TRUCK.offsets(), r.signals["position"].shape),
                               rtol=0.0, atol=1e-9)  # fmt: skip


def test_each_axle_lifts_off_on_its_own() -> None:
    """Over a deck bump, unilateral tyres: the switches name their axle, and the per-axle summary
    counts them."""
    traffic = Traffic(passages=(Passage(TRUCK, V=25.0, entry=0.2),), road=ParabolicBump(0.5, 0.08, start=12.0), approach=10.0, after=0.1)
    r = simulate_crossing(Span(), traffic, structure=CrossingStructure(N=4, kinds=(Passage(TRUCK).kind,)))
    lifted = {e.contact for e in r.switches() if e.name == "lift-off"}
    assert len(lifted) >= 2 and lifted <= {p.name for p in TRUCK.contact_points}
    summary = r.summary()["vehicles"][0]
    assert [a["lift_offs"] for a in summary["axles"]] == [sum(1 for e in r.switches() if e.contact == p.name and e.name == "lift-off")
                                                          for p in TRUCK.contact_points]  # fmt: skip
