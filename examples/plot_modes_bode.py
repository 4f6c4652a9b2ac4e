"""
Modes and frequency responses
=============================

The linear model about the static state in contact (:func:`~wheelhop.model.linearise.linearise`),
its labelled modes (body bounce, wheel hop, beam modes) and the frequency responses from the road
height, rigid and deformable road overlaid.
"""

import numpy as np

from wheelhop.analysis.studies.frequency import bode_study
from wheelhop.analysis.studies.modes import modes
from wheelhop.analysis.studies.plots import bode_figure, modes_figure
from wheelhop.model import ContactState, Parameters, Structure, from_kmh
from wheelhop.model.linearise import linearise

# %%
# Modes in contact, N = 5
# -----------------------
params = Parameters()
sys = linearise(params, Structure(N=5))
found = modes(sys, params)
for mode in found:
    print(mode)
fig = modes_figure(found, ContactState.CONTACT)

# %%
# Frequency responses from the road height
# ----------------------------------------
f = np.geomspace(0.1, 100.0, 600)
V = from_kmh(60)
study = bode_study(params, Structure(N=5), f, V)
fig = bode_figure(f, study["responses"], V)
