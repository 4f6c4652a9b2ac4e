"""The whole set-up of a study or a command, addressed by flat names and read from TOML.

:class:`Config` gathers what the library keeps apart: the physical :class:`Parameters`, the
model's :class:`Structure`, the :class:`Scenario` (speed, horizon, output step and the paper's
bump), the control limits, weights and settings, the IRI's golden car and the ISO 8608 generator.
Every field has one flat name (``m1``, ``N``, ``hE``, ``u_max``, ...), which is what
``--set NAME=VALUE``, sweeps and lift-off maps use, and every field can be set in a TOML file:

.. code-block:: toml

    g = 9.81
    [vehicle]      # m1 k1 c1 m2 k2 c2 r0 bL
    [road]         # E L b h rho kS cS
    [structure]    # N pressure_law load_width
    [scenario]     # V tmax dt
    [bump]         # LE hE t0
    [limits]       # u_max travel_max Q_min
    [weights]      # w_u w_Q w_T
    [controller]   # ocp_dt ocp_lead ocp_horizon sample_time mpc_horizon nmpc_horizon preview ...
    [golden_car]   # kt ks mu cs speed base initial_length
    [iso8608]      # n0 waviness n_min n_max dx lead_in

Files written before the redesign still load: their ``[run]`` section (tmax, V, dt, N, law,
load_width) is read field by field into ``[scenario]`` and ``[structure]``, and ``law`` is the
pressure law's old name.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wheelhop.analysis.studies.iri import GoldenCar
from wheelhop.model.arguments import checked
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import Composite, parse_assignments, parse_toml
from wheelhop.model.files import write_text_atomic
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.iso8608 import ISO8608
from wheelhop.model.physics.parameters import Parameters, read_text
from wheelhop.model.scenario import Scenario
from wheelhop.ocp.settings import ControllerSettings, ControlLimits, ControlWeights

#: Old field names and the names they have now.
LEGACY_NAMES = {"law": "pressure_law"}
#: Old sections whose fields are routed by name to where they live now.
LEGACY_SECTIONS = ("run",)


@dataclass(frozen=True)
class Config(Composite):
    """Everything a study is set up with (see the module docstring)."""

    INLINE = ("params",)

    params: Parameters = field(default_factory=Parameters)
    structure: Structure = field(default_factory=Structure)
    scenario: Scenario = field(default_factory=Scenario)
    limits: ControlLimits = field(default_factory=ControlLimits)
    weights: ControlWeights = field(default_factory=ControlWeights)
    controller: ControllerSettings = field(default_factory=ControllerSettings)
    golden_car: GoldenCar = field(default_factory=GoldenCar)
    iso8608: ISO8608 = field(default_factory=ISO8608)

    @classmethod
    def _lookup(cls, name: str) -> Any:
        return super()._lookup(LEGACY_NAMES.get(name, name))

    def with_values(self, **values: Any) -> Config:
        return super().with_values(**{LEGACY_NAMES.get(k, k): v for k, v in values.items()})

    @checked()
    def with_assignments(self, assignments: Iterable[str]) -> Config:
        values = parse_assignments(type(self), assignments)
        renamed = [k for k in values if k in LEGACY_NAMES and LEGACY_NAMES[k] in values]
        if renamed:
            raise ParameterError("assignment", renamed[0], f"sets {LEGACY_NAMES[renamed[0]]} a second time (under its old name)")
        return self.with_values(**values)

    @classmethod
    @checked()
    def from_toml(cls, text: str, source: str = "parameter file") -> Config:
        """Parse TOML text (see the module docstring); missing fields keep their defaults."""
        data = parse_toml(text, source)
        layout = cls.section_names()
        where = {name: section for section, names in layout.items() for name in names}
        for legacy in LEGACY_SECTIONS:
            for name, value in (data.pop(legacy, None) or {}).items():
                new = LEGACY_NAMES.get(name, name)
                if new not in where:
                    raise ParameterError(f"{legacy}.{name}", value, f"unknown field; valid fields are {', '.join(sorted(where))}")
                data.setdefault(where[new], {})[new] = value
        for item in data.values():
            if isinstance(item, dict):
                for old, new in LEGACY_NAMES.items():
                    if old in item and new not in item:
                        item[new] = item.pop(old)
        return cls.from_mapping(data, source=source)

    @classmethod
    @checked()
    def load(cls, path: str | os.PathLike[str]) -> Config:
        """Read a TOML file."""
        return cls.from_toml(read_text(path), source=str(path))

    @checked()
    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the whole configuration to a TOML file atomically."""
        write_text_atomic(Path(path), self.to_toml())
