"""
A random road, its RMS values and the IRI of a shipped profile
==============================================================

An ISO 8608 class C road at 60 km/h :cite:p:`iso8608`: the linear model's RMS values by a
Lyapunov solve and by the band integral beside two short Monte Carlo runs of the hybrid simulator;
then the International Roughness Index (ASTM E1926) of the profile shipped in ``examples/data/``.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from wheelhop.analysis.studies.iri import iri_of_file
from wheelhop.analysis.studies.plots import iri_figure, random_road_figure
from wheelhop.analysis.studies.random_road import RoadSpectrum, format_study, random_road_study
from wheelhop.model import ISO8608Profile, Parameters, Structure, from_kmh

# %%
# A realisation of class C
# ------------------------
road = ISO8608Profile("C", 200.0, seed=1)
fig, ax = plt.subplots(figsize=(8, 2.5))
ax.plot(road.distance, road.samples * 1e3, lw=0.6)
ax.set(xlabel="distance [m]", ylabel="height [mm]", title=f"ISO 8608 class C, seed 1: RMS {np.std(road.samples) * 1e3:.1f} mm")
fig.tight_layout()

# %%
# RMS values: Lyapunov, band integral and Monte Carlo
# ---------------------------------------------------
# Two runs of 10 s keep the example short; the CLI's ``wheelhop random-road`` defaults to 4 x 30 s.
params, structure = Parameters(), Structure(N=2)
spectrum = RoadSpectrum("C", from_kmh(60))
study = random_road_study(params, spectrum, structure, runs=2, duration=10.0, show_progress=False)
print(format_study(study))
fig = random_road_figure(params, structure, spectrum, study)

# %%
# The IRI of the shipped profile
# ------------------------------
# ``examples/data/iri_profile_iso8608_C_seed8608.csv`` is a synthetic class C profile written by
# ``examples/data/make_iri_profile.py`` (seed 8608, 400 m at 0.25 m), not a measured road.
here = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
result = iri_of_file(str(here / "data" / "iri_profile_iso8608_C_seed8608.csv"), segment=100.0)
print(f"IRI = {result.iri:.3f} m/km over {result.length:.1f} m")
fig = iri_figure(result)
