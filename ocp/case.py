"""The control case: one active-suspension problem, resolved once from the configuration.

A :class:`ControlCase` holds what every controller, the optimal control and the preview study
share: the physical parameters, the scenario (road, speed, horizon), the model's structure, the
limits with the derived ones resolved (u_max = m1 g, travel_max from the road's samples), the
objective's weights, the controllers' settings and the static state. It is built once, at the
entry point (:meth:`ControlCase.build`), and everything downstream reads its values from it: the
limits are never re-derived and the road never re-sampled for them.

A case may carry a vehicle with axles (:class:`~wheelhop.model.physics.axles.BodiesOnAxles`,
an actuator at each axle, on the rigid road: :mod:`wheelhop.ocp.optimal.axle_plant`); without
one it is the quarter car of ``params``. Its per-axle limits are :attr:`ControlCase.axles`
(for the quarter car, its one axle's).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.physics.axles import BodiesOnAxles
from wheelhop.model.physics.equations import Structure, build_model
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.statics import StaticState, static_state
from wheelhop.model.scenario import Scenario
from wheelhop.ocp.settings import AxleLimits, ControllerSettings, ControlLimits, ControlWeights, axle_limits


@dataclass(frozen=True, eq=False)
class ControlCase:
    """One control problem with every derived value resolved (build it with :meth:`build`).

    Attributes
    ----------
    params : Parameters
        Vehicle and road beam.
    scenario : Scenario
        Road, speed [m/s], horizon and output step [s].
    structure : Structure
        Beam modes, pressure law, load width of the controllers' and the OCP's model.
    limits : ControlLimits
        The limits in force: u_max [N] and travel_max [m] always set (derived where the
        configuration left them unset), Q_min [N].
    configured : ControlLimits
        The limits as configured (None where derived), for :meth:`describe_limits`.
    weights : ControlWeights
        The objective's weights.
    settings : ControllerSettings
        Horizons, sample times and the other settings of the controllers and the OCP.
    static : StaticState
        The static state of the model (x0, Q0 = (m1 + m2) g [N], the patch length dC0 [m], ...).
    compiled : bool
        Compile the OCP's and the NMPC's interval Functions (cached on disk).
    vehicle : BodiesOnAxles or None
        A vehicle with axles, an actuator at each (None: the quarter car of ``params``).
    axles : AxleLimits
        The limits in force at each axle, front first (the quarter car: its one axle, ``limits``).
    """

    params: Parameters
    scenario: Scenario
    structure: Structure
    limits: ControlLimits
    configured: ControlLimits
    weights: ControlWeights
    settings: ControllerSettings
    static: StaticState
    compiled: bool = False
    vehicle: BodiesOnAxles | None = None
    axles: AxleLimits | None = None

    @classmethod
    @checked()
    def build(
        cls,
        params: Parameters,
        scenario: Scenario | None = None,
        structure: Structure | None = None,
        limits: ControlLimits | None = None,
        weights: ControlWeights | None = None,
        settings: ControllerSettings | None = None,
        compiled: bool = False,
        cache: Cache | None = None,
        vehicle: BodiesOnAxles | None = None,
    ) -> ControlCase:
        """The case of a configuration: unset parts take their defaults (the paper's bump, the
        default structure, derived limits), the limits are resolved and the static state solved,
        once (its model taken from ``cache``, default :data:`wheelhop.model.cache.default_cache`).
        A structure with the static correction is refused (the controllers' linear model and the
        OCP's plant do not support it). With a ``vehicle`` with axles, u_max derived is each axle's
        sprung static load (:func:`~wheelhop.ocp.settings.axle_limits`) and ``limits.u_max`` the
        largest of them."""
        if not isinstance(params, Parameters):
            raise ParameterError("params", type(params).__name__, "must be Parameters")
        scenario = scenario or Scenario()
        structure = structure or Structure()
        structure.refuse_static_correction("the controllers and the OCP")
        configured = limits or ControlLimits()
        if vehicle is not None and not isinstance(vehicle, BodiesOnAxles):
            raise ParameterError("vehicle", type(vehicle).__name__, "must be a vehicle with axles (or None: the quarter car)")
        resolved = configured.resolved(params, scenario)
        if vehicle is None:
            axles = AxleLimits.of(resolved)
        else:
            sprung = [W - a.mass * params.g for (W, _), a in zip(vehicle.static_loads(params.g), vehicle.all_axles())]
            axles = axle_limits(configured, sprung, scenario)
            resolved = dataclasses.replace(resolved, u_max=max(axles.u_max))
        return cls(params, scenario, structure, resolved, configured, weights or ControlWeights(), settings or ControllerSettings(),
                   static_state(params, build_model(structure, cache)), bool(compiled), vehicle, axles)  # fmt: skip

    @property
    def patch(self) -> float:
        """The static contact patch length d_C^0 [m]."""
        return float(self.static.dC0)

    def describe_axles(self) -> list[dict[str, float]]:
        """The limits in force at each axle, front first."""
        ax = self.axles
        return (
            []
            if ax is None
            else [{"axle": i + 1, "u_max": u, "travel_max": tr, "Q_min": q} for i, (u, tr, q) in enumerate(zip(ax.u_max, ax.travel_max, ax.Q_min))]
        )

    def describe_limits(self) -> dict[str, float | str]:
        """The limits in force, and whether each was set or derived."""
        r, c = self.limits, self.configured
        return {
            "u_max": float(r.u_max), "u_max_from": "set" if c.u_max is not None else ("m1 g" if self.vehicle is None else "sprung loads"),  # type: ignore[arg-type]
            "travel_max": float(r.travel_max), "travel_max_from": "set" if c.travel_max is not None else "road height",  # type: ignore[arg-type]
            "Q_min": r.Q_min,
        }  # fmt: skip
