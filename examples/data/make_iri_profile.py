"""Write ``iri_profile_iso8608_C_seed8608.csv``, the profile that ``wheelhop iri`` and the gallery use.

A realisation of an ISO 8608 class C road (:class:`wheelhop.model.physics.iso8608.ISO8608Profile`:
random-phase harmonics on the FFT grid of a 400 m profile, the standard's band 0.011-2.83
cycles/m, seed 8608, the default 5 cm spacing and 5 m raised-cosine lead-in), resampled every
0.25 m, heights in metres. It is synthetic, not a measured profile: its IRI is whatever the golden
car gives on it (the gallery's IRI example prints it). Run ``python examples/data/make_iri_profile.py``
from the repository's root to rewrite it; the output is the same on every machine up to the last
printed digit.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wheelhop.model.physics.iso8608 import ISO8608Profile

LENGTH, SPACING, SEED, CLASS = 400.0, 0.25, 8608, "C"
OUT = Path(__file__).resolve().parent / f"iri_profile_iso8608_{CLASS}_seed{SEED}.csv"


def main() -> None:
    road = ISO8608Profile(CLASS, LENGTH, seed=SEED)
    stride = round(SPACING / road.spec.dx)
    distance, height = road.distance[::stride], road.samples[::stride]
    lines = ["distance_m,height_m", *(f"{d:.2f},{z + 0.0:.6e}" for d, z in zip(distance, height))]
    OUT.write_text("\n".join(lines) + "\n", encoding="ascii")
    print(f"{OUT.name}: {distance.size} points over {distance[-1]:.1f} m, height RMS {np.std(height) * 1e3:.2f} mm")


if __name__ == "__main__":
    main()
