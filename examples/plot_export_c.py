"""
The model exported as C and loaded with ``casadi.external``
===========================================================

``wheelhop export --format c`` (:func:`~wheelhop.model.export.export_model`) writes the symbolic
model's Functions as C; gcc compiles them into a shared library that :func:`casadi.external` loads
in any CasADi program, without wheelhop. Here the right-hand side at the static state is checked
against the model's own Function, and the exported model is integrated over a short drop onto the
road. Needs a C compiler (gcc).
"""

import subprocess
import tempfile
from pathlib import Path

import casadi as ca
import matplotlib.pyplot as plt
import numpy as np

from wheelhop.model import Parameters, Structure, build_model, static_state
from wheelhop.model.export import export_model

params, structure = Parameters(), Structure(N=2)
folder = Path(tempfile.mkdtemp())
paths = export_model(params, "c", folder, structure)
print("written:", ", ".join(p.name for p in paths))
source = next(p for p in paths if p.suffix == ".c")
library = folder / "libwheelhop_model.so"
subprocess.run(["gcc", "-shared", "-fPIC", "-O2", "-o", str(library), str(source)], check=True)
rhs = ca.external("rhs", str(library))

model = build_model(structure)
p = model.parameter_vector(params)
state = static_state(params, model)
print("rhs at rest, exported:", np.abs(np.array(rhs(state.x0, 1.0, 0.0, 0.0, 0.0, p))).max())
x = np.array(state.x0).ravel() + 0.0
x[0] -= 0.02  # the body lifted by 2 cm, released at t = 0
difference = np.abs(np.array(rhs(x, 1.0, 0.0, 0.0, 0.0, p)) - np.array(model.rhs(x, 1.0, 0.0, 0.0, 0.0, p))).max()
print(f"exported and built-in right-hand sides differ by {difference:.1e}")

# %%
# Integrate the exported model (RK4, 1 ms) after the body is released 2 cm above its rest
h, steps = 1e-3, 2000
t = np.arange(steps + 1) * h
u1 = np.empty(steps + 1)
u1[0] = x[0]
for i in range(steps):
    k1 = np.array(rhs(x, 1, 0, 0, 0, p)).ravel()
    k2 = np.array(rhs(x + h / 2 * k1, 1, 0, 0, 0, p)).ravel()
    k3 = np.array(rhs(x + h / 2 * k2, 1, 0, 0, 0, p)).ravel()
    k4 = np.array(rhs(x + h * k3, 1, 0, 0, 0, p)).ravel()
    x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    u1[i + 1] = x[0]
fig, ax = plt.subplots(figsize=(7, 3.5))
ax.plot(t, (u1 - float(state.x0[0])) * 1e3)
ax.set(xlabel="t [s]", ylabel="u1 - u1,static [mm] (down +)", title="the exported C model, released 2 cm above rest")
ax.grid(alpha=0.3)
fig.tight_layout()
