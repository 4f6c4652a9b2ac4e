"""The sprung mass's contact: bonded to the deck under every contact law (docs/guide/bridges.rst).
Its spring and damper pull as well as push, so over a bump that throws it up its contact force
goes negative, and a unilateral law changes nothing for it; the points that can lose contact
(a moving mass beside it) still switch under that law."""

from __future__ import annotations

import numpy as np

from wheelhop.model.physics.crossing import CrossingStructure
from wheelhop.model.physics.roads import ParabolicBump
from wheelhop.model.physics.span import Span
from wheelhop.model.physics.vehicles import MovingMass, Passage, SprungMass
from wheelhop.model.solvers.crossing import simulate_crossing
from wheelhop.model.traffic import Traffic

BUMP = ParabolicBump(1.0, 0.05, 5.0)


def _run(passages: tuple[Passage, ...], contact: str):  # type: ignore[no-untyped-def]
    traffic = Traffic(passages=passages, road=BUMP, after=0.0)
    kinds = tuple("sprung-mass" if isinstance(p.vehicle, SprungMass) else "mass" for p in passages)
    return simulate_crossing(Span(), traffic, structure=CrossingStructure(N=4, kinds=kinds, contact=contact))


def test_the_sprung_mass_is_bonded_under_every_law() -> None:
    vehicle = SprungMass(m=1000.0, k=2e6, c=0.0)
    runs = {law: _run((Passage(vehicle, V=20.0),), law) for law in ("unilateral", "paper", "bonded")}
    R = runs["bonded"].signals["R"][:, 0]
    # The bump (5 cm over 1 m at 20 m/s) throws the light, stiff mass up: its foot pulls on the deck,
    # by far more than its weight.
    assert R.min() < -10 * vehicle.m * 9.81
    for law in ("unilateral", "paper"):
        np.testing.assert_array_equal(runs[law].signals["R"][:, 0], R)
    assert CrossingStructure(N=4, kinds=("sprung-mass",), contact="unilateral").switching == (False,)


def test_a_mass_beside_it_still_lifts_off() -> None:
    passages = (Passage(SprungMass(m=1000.0, k=2e6), V=20.0), Passage(MovingMass(3000.0), V=20.0, entry=0.3))
    assert CrossingStructure(N=4, kinds=("sprung-mass", "mass"), contact="unilateral").switching == (False, True)
    unilateral, bonded = _run(passages, "unilateral"), _run(passages, "bonded")
    assert bonded.signals["R"][:, 1].min() < 0.0  # the bonded mass is pulled back onto the deck
    weight = 3000.0 * 9.81
    # The unilateral one leaves it instead (to the rounding of the force where it vanishes, a few
    # ulps of the weight), and flies: its force is zero over part of the crossing.
    assert unilateral.signals["R"][:, 1].min() >= -64 * np.finfo(float).eps * weight
    assert np.any(unilateral.signals["R"][:, 1] == 0.0) and np.any(unilateral.signals["R"][:, 1] > 0.5 * weight)
