"""One entry point for every solver of the hybrid vehicle-road problem."""

from __future__ import annotations

from wheelhop.model.arguments import checked, either, instance_of, one_of
from wheelhop.model.cache import Cache, resolve_cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.contact import CONTACT_LAWS, ContactLaw
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.scenario import Scenario
from wheelhop.model.solvers.base import Actuator, Progress, Run, Solver
from wheelhop.model.solvers.choose import Auto
from wheelhop.model.solvers.problem import problem_for
from wheelhop.model.solvers.result import SimulationResult


@checked(contact=either(one_of(CONTACT_LAWS), instance_of(ContactLaw)))
def simulate(
    params: Parameters | None = None,
    scenario: Scenario | None = None,
    *,
    structure: Structure | None = None,
    contact: str | ContactLaw = "unilateral",
    solver: Solver | None = None,
    actuator: Actuator | None = None,
    cache: Cache | None = None,
    progress: Progress | None = None,
) -> SimulationResult:
    """Simulate the car crossing a road, with loss of contact, from the static state.

    Parameters
    ----------
    params : Parameters, optional
        Physical parameters; default the paper's data.
    scenario : Scenario, optional
        Road, speed [m/s], horizon tmax [s] and output step dt [s]; default the paper's case
        (15 km/h over the parabolic bump of Fig. 6, 5 s, 1 ms).
    structure : Structure, optional
        Beam modes N, pressure law and load width; default N = 5, uniform, the paper's width.
    contact : {"unilateral", "paper", "bonded"} or ContactLaw
        Contact law (:mod:`wheelhop.model.physics.contact`).
    solver : Solver, optional
        Any solver (:data:`~wheelhop.model.solvers.base.SOLVERS` lists them by name; a
        subclass of :class:`~wheelhop.model.solvers.hybrid.HybridSolver` or
        :class:`~wheelhop.model.solvers.base.Solver` defined anywhere runs too):
        :class:`~wheelhop.model.solvers.choose.Auto` (default: CVODES's Adams method for an
        oscillatory model, the exponential integrator for fast modes, IDAS's BDF for a stiff
        one, chosen from the linear model's eigenvalues and reported in ``stats["scheme"]``),
        :class:`~wheelhop.model.solvers.idas.IDAS`,
        :class:`~wheelhop.model.solvers.idas.CVODES`,
        :class:`~wheelhop.model.solvers.choose.Compiled` (compiled RK4 or
        :class:`~wheelhop.model.solvers.alpha.GeneralisedAlpha`),
        :class:`~wheelhop.model.solvers.rk4.CompiledRK4` or
        :class:`~wheelhop.model.solvers.paper.PaperRK4`.
    actuator : Actuator, optional
        Active suspension force; default none.
    cache : Cache, optional
        Where built models and solvers are kept; None (default): :data:`wheelhop.model.cache.default_cache`.
    progress : callable, optional
        ``progress(t)`` with the simulated time reached [s], as the run goes (for a progress bar).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ParameterError
        For an argument of the wrong type or value, or a run the solver does not support (the
        static correction, an actuator: :class:`~wheelhop.model.solvers.base.Capability`).
    ProfileError
        If the road ends before V tmax.
    SolverError, ChatteringError
        If the solver fails (the message carries the time and the contact state); a run never
        returns a partial result.

    Examples
    --------
    >>> from wheelhop.model import simulate
    >>> result = simulate()                       # 15 km/h over the paper's bump
    >>> round(result.acc_rms, 2), result.lift_offs
    (4.87, 1)
    """
    params = Parameters() if params is None else params
    scenario = Scenario() if scenario is None else scenario
    solver = Auto() if solver is None else solver
    for name, value, cls in (("params", params, Parameters), ("scenario", scenario, Scenario), ("solver", solver, Solver)):
        if not isinstance(value, cls):
            raise ParameterError(name, type(value).__name__, f"must be a {cls.__name__}")
    if actuator is not None and not (hasattr(actuator, "force") and hasattr(actuator, "sample_times")):
        raise ParameterError("actuator", type(actuator).__name__, "must have force(t, x, state) and sample_times(tmax)")
    scenario.check_road()
    cache = resolve_cache(cache)
    problem = problem_for(structure, contact, cache).driven(scenario.profile, cache)
    problem.check_parameters(params)  # before a solver looks at the model (Auto takes its eigenvalues)
    return solver.solve(Run(problem, params, scenario, cache, actuator, progress))
