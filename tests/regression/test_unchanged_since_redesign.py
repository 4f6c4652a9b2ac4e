"""Results recorded with the code before the redesign (issue "one clear architecture") and
recomputed with the code now: every figure must be unchanged, to solver tolerance. (Table 1's
are checked in tests/analysis/test_table1.py, on the rows computed there.)

The values in ``tests/data/regression_before_redesign.json`` were written once, by the
pre-redesign code at commit a662cb2, from the same cases as below.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from regression_values import BEFORE, REL, same, summary

from wheelhop.analysis.studies.frequency import frequency_response
from wheelhop.analysis.studies.iri import iri
from wheelhop.analysis.studies.modes import modes
from wheelhop.analysis.studies.random_road import RoadSpectrum, rms_band_integral, rms_lyapunov
from wheelhop.model import IDAS, ContactState, PaperRK4, Parameters, Scenario, Structure, from_kmh, simulate, static_state
from wheelhop.model.linearise import linearise, mechanical_part
from wheelhop.model.physics.iso8608 import ISO8608Profile
from wheelhop.model.physics.roads import CosineBump, Pothole, RampedStep, Sine
from wheelhop.ocp.case import ControlCase
from wheelhop.ocp.controllers.baselines import LQR, PreviewLQR, Skyhook
from wheelhop.ocp.settings import TIGHT_LIMITS


def test_roads_laws_and_solvers(paper: Parameters) -> None:
    S2, sc = Structure(N=2), Scenario(tmax=2.0)
    x0 = sc.V * 0.5
    runs = {
        "cosine_bump_N2": (dataclasses.replace(sc, road=CosineBump(0.8, 0.15, x0)), S2, "unilateral", None),
        "step_N2": (dataclasses.replace(sc, road=RampedStep(0.03, 0.8, x0)), S2, "unilateral", None),
        "pothole_N2": (dataclasses.replace(sc, road=Pothole(0.15, 0.8, 0.05, x0)), S2, "unilateral", None),
        "sine_N2": (dataclasses.replace(sc, road=Sine(0.01, 5.0, 0.0)), S2, "unilateral", None),
        "iso_C_seed3_N2": (Scenario(V=from_kmh(60), tmax=3.0, road=ISO8608Profile("C", from_kmh(60) * 3.0 + 1.0, seed=3)), S2, "unilateral", None),
        "paper_rk4_5e-4": (Scenario(dt=5e-4), None, "paper", PaperRK4()),
        "rigid_N0_25kmh": (Scenario(V=from_kmh(25)), Structure(N=0), "unilateral", None),
        "N12_unilateral": (Scenario(), Structure(N=12), "unilateral", None),
        **{
            f"law_{law}_N3_consistent": (Scenario(V=from_kmh(20)), Structure(3, law, "consistent"), "paper", None)
            for law in ("parabola", "cosine", "cosine2")
        },
    }
    for name, (scenario, structure, contact, solver) in runs.items():
        # IDAS, the solver the figures were recorded with (the default is now Auto, see model.solvers.choose)
        same(summary(simulate(paper, scenario, structure=structure, contact=contact, solver=solver or IDAS())), BEFORE["runs"][name], where=name)


def test_linear_studies(paper: Parameters) -> None:
    sys = linearise(paper)
    eig = np.linalg.eigvals(mechanical_part(sys))
    eig = eig[np.argsort(np.abs(eig) + 1e-9 * np.angle(eig))]
    same([[float(e.real), float(e.imag)] for e in eig], BEFORE["eigenvalues_N5"], 1e-10)
    flight = linearise(paper, Structure(N=3), ContactState.FLIGHT)
    same(sorted(float(abs(e)) for e in np.linalg.eigvals(mechanical_part(flight))), BEFORE["flight_eigs_N3"], 1e-10)
    H = frequency_response(sys, np.array([0.5, 1.85, 12.0, 31.0, 80.0]))
    same({k: [[float(v.real), float(v.imag)] for v in vals] for k, vals in H.items()}, BEFORE["frequency_N5"], 1e-10)
    road = RoadSpectrum("C", from_kmh(60))
    same(rms_lyapunov(sys, road), BEFORE["lyapunov_C60"], 1e-10)
    same(rms_band_integral(sys, road), BEFORE["band_C60"], 1e-10)
    same(static_state(paper).as_dict(), BEFORE["statics"], 1e-12)
    same([{"label": m.label, "f_hz": m.f_hz, "zeta": m.zeta, "tau": m.time_constant_s} for m in modes(sys, paper)], BEFORE["modes_N5"], 1e-10)
    x = np.arange(0.0, 300.0, 0.25)
    z = 0.004 * np.sin(2 * math.pi * x / 7.3) + 0.002 * np.sin(2 * math.pi * x / 2.9 + 1.0)
    same(iri(x, z, segment=100.0).as_dict(), BEFORE["iri"], 1e-12)


def test_baseline_controllers(paper: Parameters) -> None:
    rigid = Structure(N=0)
    scenario = Scenario(tmax=2.5).with_values(hE=0.03)
    # The limits in force when the values were recorded (the defaults then; derived ones now).
    case = ControlCase.build(paper, scenario, rigid, TIGHT_LIMITS)
    lqr = LQR(case)
    preview = PreviewLQR(case)
    same(lqr.K.tolist(), BEFORE["controllers"]["lqr_K"], 1e-9)
    same(preview.Kx.tolist(), BEFORE["controllers"]["preview_Kx"], 1e-9)
    same(preview.Kw.tolist(), BEFORE["controllers"]["preview_Kw"], 1e-9)
    for name, actuator in (("skyhook", Skyhook(case)), ("lqr", lqr), ("preview-lqr", preview)):
        result = simulate(paper, scenario, structure=rigid, actuator=actuator, solver=IDAS())
        assert result.acc_rms == pytest.approx(BEFORE["controllers"][name]["acc_rms"], rel=REL), name
        assert result.travel_max == pytest.approx(BEFORE["controllers"][name]["travel_max"], rel=REL), name
