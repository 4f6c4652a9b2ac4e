"""wheelhop.model: the physics of the vehicle on its deformable road and how it evolves.

- :mod:`wheelhop.model.physics`: parameters, the symbolic equations, contact, road profiles,
  statics, energy;
- :mod:`wheelhop.model.scenario`: what a run drives (road, speed, horizon, output step);
  :mod:`wheelhop.model.traffic`: what a crossing drives (vehicles, their paths, the deck's road);
- :mod:`wheelhop.model.solvers`: the one symbolic problem, the solvers (IDAS, compiled RK4, the
  paper's procedure), events and results;
- :mod:`wheelhop.model.linearise`, :mod:`wheelhop.model.export`: the linear model and the export
  of the symbolic one.
"""

from importlib.metadata import PackageNotFoundError as _NotInstalled
from importlib.metadata import version as _version

try:
    __version__ = _version("wheelhop")
except _NotInstalled:  # pragma: no cover - a source tree that was not installed
    __version__ = "unknown"

_LAZY = {
    "Auto": "wheelhop.model.solvers.choose",
    "Registry": "wheelhop.model.registry",
    "load_plugins": "wheelhop.model.registry",
    "Bonded": "wheelhop.model.physics.contact",
    "CVODES": "wheelhop.model.solvers.idas",
    "Compiled": "wheelhop.model.solvers.choose",
    "GeneralisedAlpha": "wheelhop.model.solvers.alpha",
    "Bump": "wheelhop.model.scenario",
    "CONTACT_LAWS": "wheelhop.model.physics.contact",
    "Cache": "wheelhop.model.cache",
    "ChatteringError": "wheelhop.model.errors",
    "CompiledRK4": "wheelhop.model.solvers.rk4",
    "CompilerError": "wheelhop.model.errors",
    "ContactLaw": "wheelhop.model.physics.contact",
    "ContactState": "wheelhop.model.physics.contact",
    "CosineBump": "wheelhop.model.physics.roads",
    "CrossingResult": "wheelhop.model.solvers.crossing_result",
    "CrossingStructure": "wheelhop.model.physics.crossing",
    "Exponential": "wheelhop.model.solvers.exponential",
    "Flat": "wheelhop.model.physics.roads",
    "MovingForce": "wheelhop.model.physics.vehicles",
    "MovingMass": "wheelhop.model.physics.vehicles",
    "Passage": "wheelhop.model.physics.vehicles",
    "Span": "wheelhop.model.physics.span",
    "SprungMass": "wheelhop.model.physics.vehicles",
    "Traffic": "wheelhop.model.traffic",
    "simulate_crossing": "wheelhop.model.solvers.crossing",
    "IDAS": "wheelhop.model.solvers.idas",
    "ISO8608": "wheelhop.model.physics.iso8608",
    "ISO8608Profile": "wheelhop.model.physics.iso8608",
    "InfeasibleError": "wheelhop.model.errors",
    "MODEL_PARAMETERS": "wheelhop.model.physics.equations",
    "PaperRK4": "wheelhop.model.solvers.paper",
    "PaperRule": "wheelhop.model.physics.contact",
    "ParabolicBump": "wheelhop.model.physics.roads",
    "ParameterError": "wheelhop.model.errors",
    "Parameters": "wheelhop.model.physics.parameters",
    "Pothole": "wheelhop.model.physics.roads",
    "ProfileError": "wheelhop.model.errors",
    "QuarterCarModel": "wheelhop.model.physics.equations",
    "RampedStep": "wheelhop.model.physics.roads",
    "Road": "wheelhop.model.physics.parameters",
    "RoadProfile": "wheelhop.model.physics.roads",
    "Scenario": "wheelhop.model.scenario",
    "SimulationResult": "wheelhop.model.solvers.result",
    "Sine": "wheelhop.model.physics.roads",
    "Solver": "wheelhop.model.solvers.base",
    "SolverError": "wheelhop.model.errors",
    "StaticState": "wheelhop.model.physics.statics",
    "Structure": "wheelhop.model.physics.equations",
    "TabularProfile": "wheelhop.model.physics.roads",
    "Unilateral": "wheelhop.model.physics.contact",
    "Vehicle": "wheelhop.model.physics.parameters",
    "WheelhopError": "wheelhop.model.errors",
    "build_model": "wheelhop.model.physics.equations",
    "default_cache": "wheelhop.model.cache",
    "from_kmh": "wheelhop.model.physics.parameters",
    "simulate": "wheelhop.model.solvers.simulate",
    "static_state": "wheelhop.model.physics.statics",
    "to_kmh": "wheelhop.model.physics.parameters",
}


def __getattr__(name: str) -> object:
    """Import the public names on first use, so that ``import wheelhop.model.errors`` (and the
    CLI's ``--help``) does not load CasADi."""
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'wheelhop.model' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = ["__version__", *_LAZY]
