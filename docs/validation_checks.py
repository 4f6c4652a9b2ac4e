"""Run the validation checks and write what they measure as reStructuredText.

Called by the documentation's build (``conf.py``, at ``builder-inited``): each check runs wheelhop
against a reference independent of it and the page shows the measured agreement, never a typed-in
number. The references are the test suite's own (``tests/reference_solve_ivp.py``,
``tests/reference_moving_loads.py``); the printed values are the paper's Table 1.
``python docs/validation_checks.py OUT.rst`` runs it alone.
"""

from __future__ import annotations

import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def machine() -> str:
    """CPU model, core count and Python version."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as fh:
            model = next((line.split(":", 1)[1].strip() for line in fh if line.startswith("model name")), model)
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}"


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = [".. list-table::", "   :header-rows: 1", ""]
    for row in [header, *rows]:
        lines.append("   * - " + row[0])
        lines.extend(f"     - {cell}" for cell in row[1:])
    return "\n".join(lines) + "\n"


def table1_check() -> str:
    from wheelhop.analysis.studies.table1 import table1

    rows = []
    worst_acc = worst_q = 0.0
    for r in table1():
        p, acc, q = r.paper, r.no.acc_rms, r.no.Q_rms
        e_acc, e_q = acc / p.acc_rms_no - 1, q / p.Q_rms_no - 1
        worst_acc, worst_q = max(worst_acc, abs(e_acc)), max(worst_q, abs(e_q))
        rows.append([f"{p.speed_kmh:g}", f"{acc:.4f} ({p.acc_rms_no:.4f})", f"{e_acc:+.2%}", f"{q:.0f} ({p.Q_rms_no:.0f})", f"{e_q:+.2%}"])
    head = (
        '**Table 1, bonded ("NO") columns** against the values printed in :cite:t:`vucong2020` '
        f"(N = 5, uniform law, the default solver). Largest gap: {worst_acc:.2%} in body acceleration RMS, "
        f'{worst_q:.2%} in tyre force RMS. The "YES" columns are not reproduced (see :doc:`guide/model`).\n\n'
    )
    return head + _table(["V [km/h]", "acc RMS NO [m/s²] (paper)", "gap", "Q RMS NO [N] (paper)", "gap"], rows)


def solve_ivp_check() -> str:
    from reference_solve_ivp import simulate_baseline

    from wheelhop.model import IDAS, Parameters, Scenario, Structure, from_kmh, simulate

    rows = []
    for N in (0, 5):
        for contact in ("unilateral", "paper", "bonded"):
            params, scenario = Parameters(), Scenario(V=from_kmh(20))
            ours = simulate(params, scenario, structure=Structure(N=N), contact=contact, solver=IDAS(rtol=1e-10, atol=1e-12))
            ref = simulate_baseline(params, scenario, N=N, contact=contact)
            t_ours = [e.t for e in ours.switches]
            t_ref = [t for t, _ in ref.switches]
            dt = max((abs(a - b) for a, b in zip(t_ours, t_ref)), default=0.0) if len(t_ours) == len(t_ref) else float("nan")
            rows.append([str(N), contact, f"{abs(ours.acc_rms / ref.acc_rms - 1):.1e}", f"{abs(ours.Q_rms / ref.Q_rms - 1):.1e}",
                         f"{len(t_ours)} / {len(t_ref)}", f"{dt:.1e}"])  # fmt: skip
    head = (
        "**An independent implementation with scipy's solve_ivp** (``tests/reference_solve_ivp.py``: numpy equations "
        "written from the paper, DOP853 at rtol 1e-10, its own event location) against wheelhop's IDAS at rtol 1e-10, "
        "the paper's case at 20 km/h.\n\n"
    )
    return head + _table(
        ["N", "contact law", "acc RMS, relative", "Q RMS, relative", "switches (wheelhop / reference)", "largest switch-time gap [s]"], rows
    )


def fryba_check() -> str:
    from reference_moving_loads import fryba_amplification, static_midspan

    from wheelhop.model import IDAS, MovingForce, Passage, Span, Traffic, simulate_crossing
    from wheelhop.model.physics.crossing import CrossingStructure

    span, P, N = Span(), 100e3, 20
    rows = []
    for alpha in (0.1, 0.25, 0.5, 1.0):
        V = alpha * span.critical_speed()
        traffic = Traffic(passages=(Passage(MovingForce(P), V=V),), after=2 * math.pi / span.frequencies(1)[0], dt=1e-4)
        r = simulate_crossing(span, traffic, structure=CrossingStructure(N=N, kinds=("force",)), solver=IDAS())
        measured = r.max_deflection / static_midspan(P, span.L, span.EI)
        reference = fryba_amplification(alpha, terms=N)
        rows.append([f"{alpha:g}", f"{measured:.6f}", f"{reference:.6f}", f"{measured / reference - 1:+.1e}"])
    head = (
        f"**Frýba's moving force** :cite:p:`fryba1999`: the amplification factor max w(L/2) / (P L³ / 48 EI) of a "
        f"constant force crossing the undamped 25 m span, {N} modes, IDAS, 0.1 ms output, against his series of the "
        "same terms (passage and free vibration).\n\n"
    )
    return head + _table(["alpha", "wheelhop", "Frýba's series", "relative difference"], rows)


def yang_lin_check() -> str:
    from reference_moving_loads import yly_vehicle_response

    from wheelhop.model import IDAS, Passage, Span, SprungMass, Traffic, simulate_crossing
    from wheelhop.model.physics.crossing import CrossingStructure

    base = Span()
    span = Span(L=25.0, EI=base.EI, mu=base.mu)
    V = 20.0
    rows = []
    for ratio in (0.01, 0.005):
        m = ratio * span.mu * span.L
        k = m * (2 * math.pi * 2.65) ** 2
        traffic = Traffic(passages=(Passage(SprungMass(m=m, k=k), V=V),), after=0.0)
        r = simulate_crossing(span, traffic, structure=CrossingStructure(N=1, kinds=("sprung-mass",)), solver=IDAS())
        on = r.t <= span.L / V
        _, a_ref = yly_vehicle_response(r.t[on], m, k, span.L, span.EI, span.mu, V)
        error = np.max(np.abs(r.signals["body_acc"][on, 0] - a_ref)) / np.max(np.abs(a_ref))
        rows.append([f"{ratio:g}", f"{error:.2%}"])
    head = (
        "**Yang, Lin & Yau's sprung mass** :cite:p:`yang2004`: the vehicle's acceleration over the crossing (one mode) "
        "against their closed form under the moving-force assumption, which neglects the vehicle's mass against the "
        "span's: the gap is of the order of the mass ratio and falls with it.\n\n"
    )
    return head + _table(["vehicle / span mass ratio", "largest acceleration gap, relative to its peak"], rows)


def iri_check() -> str:
    from reference_iri import five_sines, simulated_iri, sine_iri

    from wheelhop.analysis.studies.iri import GoldenCar, iri

    car = GoldenCar()
    rows = []
    A, dx = 0.005, 0.25
    x = np.arange(0.0, 4000.0 + dx / 2, dx)
    for wavelength in (1.37, 4.13, 12.3):
        expected = sine_iri(car, A, wavelength, dx)
        measured = iri(x, A * np.sin(2 * math.pi * x / wavelength)).iri
        rows.append([f"sine, wavelength {wavelength:g} m", f"{measured:.4f}", f"{expected:.4f} (closed form)", f"{measured / expected - 1:+.1e}"])
    x, z = five_sines()
    reference = iri(x, z).iri
    simulated = simulated_iri(x, z)
    rows.append(
        [
            "five sines, 300 m",
            f"{reference:.4f}",
            f"{simulated:.4f} (wheelhop's simulator driving the golden car)",
            f"{reference / simulated - 1:+.1e}",
        ]
    )
    head = (
        "**The IRI** (ASTM E1926 :cite:p:`astme1926`): the golden car's state-transition recursion against the "
        "closed-form steady state on sines, and against wheelhop's own hybrid simulator driving the golden car "
        "(rigid road, bonded, no tyre damping) over the same smoothed profile. No measured reference profile ships "
        "with wheelhop (the World Bank's test sections are not in the repository).\n\n"
    )
    return head + _table(["profile", "IRI [m/km]", "reference [m/km]", "relative difference"], rows)


CHECKS = (table1_check, solve_ivp_check, fryba_check, yang_lin_check, iri_check)


def write(out: Path) -> None:
    parts = []
    for check in CHECKS:
        start = time.process_time()
        try:
            text = check()
        except Exception as exc:  # a check that cannot run is reported on the page, and fails the -W build
            text = f".. error:: {check.__name__} did not run: {type(exc).__name__}: {exc}\n"
        parts.append(text + f"\n*({time.process_time() - start:.1f} s CPU)*\n")
    stamp = f"Measured while building these pages on: {machine()}.\n\n"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(stamp + "\n\n".join(parts), encoding="utf-8")


if __name__ == "__main__":
    write(Path(sys.argv[1] if len(sys.argv) > 1 else "validation_results.rst"))
