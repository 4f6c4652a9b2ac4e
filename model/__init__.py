"""wheelhop.model: parameters, road profiles, contact geometry, the symbolic equations, statics,
the hybrid simulator, linearisation and export."""

from wheelhop.model.equations import MODEL_PARAMETERS, QuarterCarModel, Structure, build_model
from wheelhop.model.errors import (
    ChatteringError,
    InfeasibleError,
    ParameterError,
    ProfileError,
    SolverError,
    WheelhopError,
)
from wheelhop.model.parameters import Bump, Parameters, Road, Run, Vehicle
from wheelhop.model.statics import StaticState, static_state

__all__ = [
    "MODEL_PARAMETERS",
    "Bump",
    "ChatteringError",
    "InfeasibleError",
    "ParameterError",
    "Parameters",
    "ProfileError",
    "QuarterCarModel",
    "Road",
    "Run",
    "SolverError",
    "StaticState",
    "Structure",
    "Vehicle",
    "WheelhopError",
    "build_model",
    "static_state",
]
