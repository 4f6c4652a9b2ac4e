"""Text reports of a single run and of the static state, as the CLI prints them."""

from __future__ import annotations

from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import to_kmh
from wheelhop.model.physics.statics import StaticState
from wheelhop.model.solvers.result import SimulationResult


def format_run(result: SimulationResult) -> str:
    """The summary figures and the switches of a run."""
    s = result.summary()
    lines = [
        f"{result.road['road']} at {to_kmh(result.scenario.V):.1f} km/h, N = {result.structure.N}, "
        f"{result.contact} contact, {result.method}"
    ]
    for key in ("acc_rms", "Q_rms", "t_lc", "acc_peak", "Q_peak", "Q_min", "travel_max", "lift_offs"):
        lines.append(f"  {key:>10} = {s[key]:.6g}")
    for e in s["events"]:
        lines.append(f"  {e['kind']:>10} at t = {e['t']:.6f} s")
    return "\n".join(lines)


def format_statics(state: StaticState, structure: Structure) -> str:
    """The static state, Eqs. (35)-(37)."""
    lines = [f"static state, N = {structure.N}, law '{structure.pressure_law}' (lengths in m, forces in N)"]
    for key, value in state.as_dict().items():
        text = ", ".join(f"{v:.6e}" for v in value) if isinstance(value, list) else f"{value:.6e}"
        lines.append(f"  {key:>4} = {text}")
    return "\n".join(lines)
