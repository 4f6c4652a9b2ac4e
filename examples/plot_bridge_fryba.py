"""
A bridge crossing, and the amplification curve against Frýba's series
=====================================================================

The paper's quarter car crossing the classic 25 m span at 100 km/h (``examples/bridge/``), then the
dynamic amplification factor of a moving constant force on the undamped span against speed, beside
Frýba's closed-form modal series :cite:p:`fryba1999` of the same modes.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from wheelhop.analysis.studies.bridge import speed_sweep
from wheelhop.analysis.studies.bridge_case import BridgeCase
from wheelhop.analysis.studies.bridge_plots import crossing_figure
from wheelhop.model import MovingForce, Passage, Span
from wheelhop.model.physics.crossing import CrossingStructure

here = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()

# %%
# One crossing: the quarter car over the 25 m span
# ------------------------------------------------
case = BridgeCase.load(here / "bridge" / "classic-25m-quarter-car.toml")
result = case.run()
print(f"amplification factor {result.amplification:.4f}, max mid-span deflection {result.max_deflection * 1e3:.3f} mm")
fig = crossing_figure(result)

# %%
# The amplification factor of a moving force
# ------------------------------------------
# Frýba's series for a constant force P crossing an undamped simply supported span at speed c:
# mode k moves as T_k(t) = v0 / k^4 / (1 - (alpha/k)^2) (sin(k omega t) - (alpha/k) sin(k^2 omega_1 t))
# while the force is on the span, with omega = pi c / L, omega_1 the first natural frequency,
# alpha = omega / omega_1 and v0 = 2 P L^3 / (pi^4 EI); afterwards each mode vibrates freely.
span = Span(zeta=0.0)
modes = 8
P = 100e3
force = BridgeCase(span=span, passages=(Passage(MovingForce(P), V=20.0),), structure=CrossingStructure(N=modes, kinds=("force",)), after=1.5)
omega1 = np.pi**2 / span.L**2 * np.sqrt(span.EI / span.mu)
speeds_kmh = np.linspace(20.0, 700.0, 12)
rows = speed_sweep(force, speeds_kmh, workers=1, show_progress=False)


def fryba_amplification(c: float, N: int = modes) -> float:
    """max_t w(L/2, t) over the static deflection of the same N modes (as wheelhop's factor), from
    Frýba's series, during the passage and three periods of mode 1 after it."""
    v0 = 2 * P * span.L**3 / (np.pi**4 * span.EI)
    omega, alpha, t_exit = np.pi * c / span.L, np.pi * c / span.L / omega1, span.L / c
    t = np.linspace(0.0, t_exit + 3 * 2 * np.pi / omega1, 40001)
    w = np.zeros_like(t)
    for k in range(1, N + 1):
        wk, r = k**2 * omega1, alpha / k
        amp = v0 / k**4 / (1 - r**2)
        T = amp * (np.sin(k * omega * np.minimum(t, t_exit)) - r * np.sin(wk * np.minimum(t, t_exit)))
        Td = amp * k * omega * (np.cos(k * omega * np.minimum(t, t_exit)) - np.cos(wk * np.minimum(t, t_exit)))
        after = t > t_exit
        tau = t[after] - t_exit
        T[after] = T[after] * np.cos(wk * tau) + Td[after] / wk * np.sin(wk * tau)
        w += T * np.sin(k * np.pi / 2)
    static = sum(v0 / k**4 for k in range(1, N + 1, 2))  # the same N modes' static mid-span deflection
    return float(w.max() / static)


alpha = np.array([r["alpha"] for r in rows])
daf = np.array([r["amplification"] for r in rows])
reference = np.array([fryba_amplification(v / 3.6) for v in speeds_kmh])
for a, d, ref in zip(alpha, daf, reference):
    print(f"alpha {a:.3f}: wheelhop {d:.5f}, Frýba {ref:.5f}, difference {d - ref:+.1e}")
fig, ax = plt.subplots(figsize=(7, 4))
fine = np.linspace(speeds_kmh[0], speeds_kmh[-1], 200)
ax.plot(np.pi * fine / 3.6 / span.L / omega1, [fryba_amplification(v / 3.6) for v in fine], label="Frýba's series")
ax.plot(alpha, daf, "o", label="wheelhop (simulate_crossing)")
ax.set(xlabel="alpha = V L / (pi sqrt(EI/mu))", ylabel="amplification factor", title=f"moving force, undamped 25 m span, {modes} modes")
ax.legend()
ax.grid(alpha=0.3)
fig.tight_layout()
