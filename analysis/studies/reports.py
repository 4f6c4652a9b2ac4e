"""Text reports of a single run and of the static state, as the CLI prints them."""

from __future__ import annotations

from wheelhop.model.arguments import checked
from wheelhop.model.physics.equations import Structure
from wheelhop.model.physics.parameters import to_kmh
from wheelhop.model.physics.statics import StaticState
from wheelhop.model.solvers.result import SimulationResult

#: The figures of a run as printed: name, unit, decimals (forces to 0.1 N, times to 0.1 ms).
FIGURES = (("acc_rms", "m/s^2", 4), ("Q_rms", "N", 1), ("t_lc", "s", 4), ("acc_peak", "m/s^2", 4), ("Q_peak", "N", 1),
           ("Q_min", "N", 1), ("travel_max", "m", 4), ("lift_offs", "", 0))  # fmt: skip


@checked()
def format_run(result: SimulationResult) -> str:
    """The summary figures and the switches of a run."""
    s = result.summary()
    lines = [f"{result.road['road']} at {to_kmh(result.scenario.V):.1f} km/h, N = {result.structure.N}, {result.contact} contact, {result.method}"]
    for key, unit, digits in FIGURES:
        value = s[key]
        text = f"{value:d}" if isinstance(value, int) else f"{value:.{digits}f}"
        text = text.lstrip("-") if float(text) == 0.0 else text  # no "-0.0" from a root finder's last bit
        lines.append(f"  {key:>10} = {text} {unit}".rstrip())
    for e in s["events"]:
        lines.append(f"  {e['kind']:>10} at t = {e['t']:.6f} s")
    return "\n".join(lines)


@checked()
def format_statics(state: StaticState, structure: Structure) -> str:
    """The static state, Eqs. (35)-(37)."""
    lines = [f"static state, N = {structure.N}, law '{structure.pressure_law}' (lengths in m, forces in N)"]
    for key, value in state.as_dict().items():
        text = ", ".join(f"{v:.6e}" for v in value) if isinstance(value, list) else f"{value:.6e}"
        lines.append(f"  {key:>4} = {text}")
    return "\n".join(lines)
