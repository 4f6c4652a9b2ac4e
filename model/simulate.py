"""One entry point for every solver of the hybrid vehicle-road problem."""

from __future__ import annotations

from wheelhop.model.errors import ParameterError
from wheelhop.model.events import contact_law
from wheelhop.model.hybrid import Actuator, SolverOptions, simulate_hybrid
from wheelhop.model.paper_procedure import simulate_paper_rk4
from wheelhop.model.parameters import Parameters
from wheelhop.model.result import SimulationResult
from wheelhop.model.roads import RoadProfile

#: Integration methods: IDAS with event detection, or the paper's fixed-step RK4 procedure.
METHODS = ("idas", "paper-rk4")


def simulate(
    params: Parameters,
    road: RoadProfile | None = None,
    contact: str = "unilateral",
    method: str = "idas",
    options: SolverOptions | None = None,
    actuator: Actuator | None = None,
) -> SimulationResult:
    """Simulate the car crossing a road, with loss of contact.

    Parameters
    ----------
    params : Parameters
        Parameters; ``params.run`` holds the speed V [m/s], the horizon tmax [s] and the output
        step dt [s] (for ``"paper-rk4"`` also the integration step).
    road : RoadProfile, optional
        Road profile; default the paper's parabolic bump of ``params.bump`` (Fig. 6).
    contact : {"unilateral", "paper", "bonded"}
        Contact law (:mod:`wheelhop.model.events`).
    method : {"idas", "paper-rk4"}
        IDAS with event detection (:mod:`wheelhop.model.hybrid`), or the paper's procedure
        (:mod:`wheelhop.model.paper_procedure`).
    options : SolverOptions, optional
        IDAS settings (``"idas"`` only).
    actuator : Actuator, optional
        Active suspension force (``"idas"`` only).

    Returns
    -------
    SimulationResult

    Examples
    --------
    >>> from wheelhop.model import Parameters
    >>> from wheelhop.model.simulate import simulate
    >>> result = simulate(Parameters())                       # 15 km/h over the paper's bump
    >>> round(result.acc_rms, 2), result.lift_offs
    (4.87, 1)
    """
    contact_law(contact)
    if method == "idas":
        return simulate_hybrid(params, road, contact, options, actuator)
    if method == "paper-rk4":
        if actuator is not None:
            raise ParameterError("actuator", type(actuator).__name__, "is supported by method 'idas' only")
        return simulate_paper_rk4(params, road, contact)
    raise ParameterError("method", method, f"must be one of {', '.join(METHODS)}")
