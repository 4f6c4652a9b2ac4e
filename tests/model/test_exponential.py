"""The exponential integrator (ETDRK4 on the linear model's modes): its phi-functions against the
exponential of an augmented matrix, its order measured against IDAS at a tight tolerance, and its
accuracy with loss of contact."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from wheelhop.model import IDAS, Parameters, Scenario, Structure, simulate
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.statics import static_state
from wheelhop.model.solvers import exponential
from wheelhop.model.solvers.exponential import Exponential, Propagator
from wheelhop.model.solvers.problem import problem_for


@pytest.mark.parametrize("s", [1.0, 0.0])
@pytest.mark.parametrize("h", [1e-3, 3.7e-5, 1e-11])
def test_phi_functions_match_the_augmented_exponential(s: float, h: float) -> None:
    """In contact (one coupled block, eigenvectors) and in flight (the free fall's defective
    block by the augmented exponential, the beam's modes by eigenvectors), at steps down to 1e-11 s
    (the Taylor series)."""
    params = Parameters()
    problem = problem_for(Structure(N=12), "unilateral")
    m = problem.model
    A = np.array(problem.jacobians(static_state(params, m).x0, s, 0.0, 0.0, 0.0, m.parameter_vector(params))[0])
    propagator = Propagator(A)
    assert bool(propagator.defective) == (s == 0.0)
    # The reference, written here: phi_k(hA) = the top-right blocks of expm of the block matrix
    # [[hA, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [0, 0, 0, 0]] (Higham's augmented form).
    n = A.shape[0]
    Z = np.zeros((4 * n, 4 * n))
    Z[:n, :n] = h * A
    Z[:n, n : 2 * n] = Z[n : 2 * n, 2 * n : 3 * n] = Z[2 * n : 3 * n, 3 * n :] = np.eye(n)
    E = scipy.linalg.expm(Z)
    for k, got in enumerate(propagator.phis(h)):
        ref = E[:n, k * n : (k + 1) * n]
        assert np.max(np.abs(got - ref)) < 1e-11 * np.max(np.abs(ref))


def test_fourth_order_against_idas() -> None:
    """The Q RMS error over the paper's bump (bonded, N = 5) falls 16-fold per halving of the step."""
    structure = Structure(N=5)
    ref = simulate(structure=structure, contact="bonded", solver=IDAS(rtol=1e-12, atol=1e-14))
    errors = [abs(simulate(structure=structure, contact="bonded", solver=Exponential(substeps=k)).Q_rms / ref.Q_rms - 1) for k in (1, 2, 4)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 3.7), orders


def test_loss_of_contact_at_twenty_modes_against_idas() -> None:
    """The default two steps per output step at N = 20, over the bump and its flights (to 1 s; the
    last touch-down is at 0.88 s): the same switches within 3e-7 s, RMS values within 1e-6
    (measured: 8e-8 s, 8e-8), the time in flight within the sum of the switch times' errors (it is
    the sum of the flights' lengths)."""
    structure, scenario = Structure(N=20), Scenario(tmax=1.0)
    ref = simulate(scenario=scenario, structure=structure, solver=IDAS(rtol=1e-11, atol=1e-13))
    r = simulate(scenario=scenario, structure=structure, solver=Exponential())
    assert len(r.switches) == len(ref.switches) == 4
    errors = np.abs(np.array([e.t for e in r.switches]) - np.array([e.t for e in ref.switches]))
    assert np.max(errors) < 3e-7
    assert r.acc_rms == pytest.approx(ref.acc_rms, rel=1e-6) and r.Q_rms == pytest.approx(ref.Q_rms, rel=1e-6)
    assert abs(r.t_lc - ref.t_lc) <= np.sum(errors) + 1e-12
    # The integrals of fast-ringing quantities follow the stages less closely (measured: 2e-6 to 7e-6).
    for name in ("dissipated", "road_work", "patch_work"):
        assert r.integral(name) == pytest.approx(ref.integral(name), rel=3e-5)


def test_a_flat_road_keeps_the_static_state() -> None:
    """Nothing drives the model: the exponential step holds the static state (the remainder
    balances A x0 exactly), in contact, over 5 s."""
    from wheelhop.model.physics.roads import Flat

    r = simulate(scenario=Scenario(road=Flat()), structure=Structure(N=8), solver=Exponential())
    assert np.max(np.abs(r.x - r.x[0])) < 1e-12


def test_auto_routes_around_what_it_cannot_do() -> None:
    """No exponential with the static correction (even where c2 makes it not stiff), nor at a
    coarse output step (switches would be looked for every 2.5 ms)."""
    heavy_damper = Parameters().with_values(c2=1e6)
    static = simulate(heavy_damper, Scenario(tmax=0.2), structure=Structure(N=20, truncation="static"))
    assert static.method in ("cvodes", "idas")
    coarse = simulate(scenario=Scenario(tmax=0.5, dt=5e-3), structure=Structure(N=20))
    assert coarse.method == "cvodes"


def test_one_stepper_serves_two_parameter_sets() -> None:
    """Operators built for one parameter set are not reused for another: runs sharing a cache (a
    set, another, the first again) equal runs on fresh caches, bit for bit (over the bump's entry
    and the flight that follows, 0.7 s)."""
    from wheelhop.model.cache import Cache

    shared, scenario, structure = Cache(), Scenario(tmax=0.7), Structure(N=14)
    soft = Parameters().with_values(k1=200_000.0)
    fresh = {params: simulate(params, scenario, structure=structure, solver=Exponential(), cache=Cache()) for params in (Parameters(), soft)}
    assert not np.array_equal(fresh[Parameters()].x, fresh[soft].x)
    for params in (Parameters(), soft, Parameters()):
        got = simulate(params, scenario, structure=structure, solver=Exponential(), cache=shared)
        assert np.array_equal(got.x, fresh[params].x)


def test_numpy_and_casadi_chunks_agree(monkeypatch: pytest.MonkeyPatch) -> None:
    """The numpy path (BLAS products in a Python loop) and the CasADi path (one Function, its own
    C loops) run the same arithmetic in another order, so they differ by rounding only, bounded
    here from what floating point guarantees, not from one CPU's rounding.

    Each step makes ten matrix-vector products of size n (E x, E2 x, ... in ``etdrk4_step``); each
    is off by at most gamma_n |M| |v| componentwise (gamma_n = n eps / (1 - n eps), Higham,
    Accuracy and Stability, Thm 3.5), so one step's rounding is at most
    delta = 10 gamma_n max(|| |E| ||, || |E2| ||) max|x| (the remainder's terms are smaller: h N << x).
    A rounding made at step k is carried by E^(n-k) (bonded contact, no switch, so no switch time
    to shift; the remainder's dependence on x is small beside A's at this step), so after n steps
    the two runs differ by at most sum_k ||E^k|| delta, summed here. The tyre force is then within
    ||dQ/dx||_1 of that (its row of the linearisation). Measured: 4e-13 here, 1.4e-9 on an AMD EPYC
    (OpenBLAS 0.3.31, unilateral contact); the bound is about 1e-7 [m or m/s]."""
    from wheelhop.model.cache import Cache
    from wheelhop.model.solvers.outputs import LINEAR_OUTPUTS

    structure, params, solver = Structure(N=3), Parameters(), Exponential()
    casadi_run = simulate(params, structure=structure, contact="bonded", solver=solver, cache=Cache())
    monkeypatch.setattr(exponential, "NUMPY_ABOVE", 0)
    numpy_run = simulate(params, structure=structure, contact="bonded", solver=solver, cache=Cache())
    problem = problem_for(structure, "bonded")
    m = problem.model
    jac = problem.jacobians(static_state(params, m).x0, 1.0, 0.0, 0.0, 0.0, m.parameter_vector(params))
    A = np.array(jac[0])
    h = casadi_run.scenario.dt / solver.substeps
    propagator = Propagator(A)
    E, E2 = propagator.phis(h)[0], propagator.phis(h / 2.0)[0]
    n, nx, eps = round(casadi_run.scenario.tmax / h), A.shape[0], np.finfo(float).eps
    gamma = nx * eps / (1.0 - nx * eps)
    delta = 10 * gamma * max(np.linalg.norm(np.abs(E), np.inf), np.linalg.norm(np.abs(E2), np.inf)) * np.max(np.abs(casadi_run.x))
    carried, power = 0.0, np.eye(nx)
    for _ in range(n):
        carried += np.linalg.norm(power, np.inf)
        power = E @ power
    bound = carried * delta
    assert np.max(np.abs(casadi_run.x - numpy_run.x)) < bound
    dQ = np.array(jac[4])[LINEAR_OUTPUTS.index("Q")]
    assert np.max(np.abs(casadi_run.Q - numpy_run.Q)) < np.sum(np.abs(dQ)) * bound
    assert bound < 1e-6 * np.max(np.abs(casadi_run.x))  # still "rounding": far below the integrator's own error


def test_bad_settings() -> None:
    with pytest.raises(ParameterError, match="substeps"):
        Exponential(substeps=0)
    with pytest.raises(ParameterError, match="truncation"):
        simulate(structure=Structure(N=3, truncation="static"), solver=Exponential())
