"""Figures fit their data and read as a paper's: the window follows the road and the events, the
y-limits are not flattened by one spike nor forced to zero, every axis says its quantity and unit,
legends sit outside the data without repeated entries, titles are words, counts get integer ticks.
Each figure of the package is built from a small, fast run and passed through
:func:`figure_checks.check_figure` (``WHEELHOP_FIGURES=/tmp/figs`` writes them as PNG)."""

from __future__ import annotations

import dataclasses

import matplotlib

matplotlib.use("Agg")  # the tests draw off screen; the library never chooses a backend itself

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from figure_checks import check_figure  # noqa: E402

from wheelhop.analysis.studies import plots  # noqa: E402
from wheelhop.analysis.studies.plots import LEAD, SETTLE, activity_window, convergence_figure, robust_ylim, simulation_figure  # noqa: E402
from wheelhop.model import Parameters, Pothole, Scenario, Sine, Structure, from_kmh, simulate  # noqa: E402


@pytest.fixture(scope="module")
def pothole_run():
    """A pothole 20 m down the road at 15 km/h: its edges at 4.8 s and after."""
    road = Pothole(depth=0.08, length=0.6, edge=0.05, start=20.0)
    return simulate(None, Scenario(V=from_kmh(15.0), tmax=7.0, road=road), structure=Structure(N=2))


@pytest.fixture(scope="module")
def pothole_bonded(pothole_run):
    return simulate(None, pothole_run.scenario, structure=Structure(N=2), contact="bonded")


def test_the_window_follows_the_road_and_the_switches(pothole_run) -> None:
    kinks = pothole_run.scenario.kink_times()
    assert kinks[0] == pytest.approx(20.0 / from_kmh(15.0))  # 4.8 s
    marks = kinks + [e.t for e in pothole_run.switches]
    lo, hi = activity_window([pothole_run])
    assert lo == pytest.approx(min(marks) - LEAD) and hi == pytest.approx(min(7.0, max(marks) + SETTLE))
    assert 4.5 < lo < 4.8 and hi > max(kinks)


def test_a_road_that_keeps_varying_is_shown_whole() -> None:
    run = simulate(None, Scenario(V=from_kmh(30.0), tmax=2.0, road=Sine(0.01, 5.0)), structure=Structure(N=0))
    assert activity_window([run]) == (0.0, pytest.approx(2.0))
    check_figure(simulation_figure(run), "simulate_rigid")


def test_a_spike_is_cut_off_and_noted_with_its_unit() -> None:
    fig, ax = plt.subplots()
    data = np.sin(np.linspace(0.0, 20.0, 2000))
    data[1000] = -800.0  # one sample, as a tyre force jumping at a kink
    ax.plot(data)
    robust_ylim(ax, [data], unit="kN")
    lo, hi = ax.get_ylim()
    assert -1.5 < lo < -1.0 and 1.0 < hi < 1.5
    assert any("spikes cut off: min -800 kN" in t.get_text() for t in ax.texts)
    fig2, ax2 = plt.subplots()
    robust_ylim(ax2, [np.sin(np.linspace(0.0, 20.0, 2000))])  # no spike: the data's own range
    assert ax2.get_ylim()[0] < -1.0 and not ax2.texts
    fig3, ax3 = plt.subplots()
    robust_ylim(ax3, [19.6 + 0.1 * np.sin(np.linspace(0.0, 20.0, 2000))])  # a 19.5-19.7 kN force: not from zero
    assert ax3.get_ylim()[0] > 19.4 and ax3.get_ylim()[1] < 19.8
    plt.close("all")


def test_the_simulation_figure_is_titled_by_what_ran(pothole_run, pothole_bonded) -> None:
    fig = simulation_figure(pothole_run, pothole_bonded)
    titles = " ".join(a.get_title() for a in fig.axes) + fig.get_suptitle()
    assert "pothole" in titles and "Fig. 7" not in titles
    lo, hi = activity_window([pothole_run])
    assert fig.axes[0].get_xlim() == pytest.approx((lo, hi))
    assert len(fig.legends) == 1 and not any(ax.get_legend() for ax in fig.axes)  # one legend, not one per panel
    check_figure(fig, "simulate")


def test_table1_has_one_legend(pothole_run, pothole_bonded) -> None:
    from wheelhop.analysis.studies.table1 import PAPER_TABLE1, Table1Row

    rows = [Table1Row(paper=p, no=pothole_bonded, yes=pothole_run, yes_paper_rule=pothole_run) for p in PAPER_TABLE1]
    fig = table1_figure = plots.table1_figure(rows)
    assert len(table1_figure.legends) == 1 and not any(ax.get_legend() for ax in fig.axes)
    check_figure(fig, "table1")


def test_convergence_has_integer_ticks_for_N() -> None:
    """N is an integer axis; the RMS panels show the relative change from the reference N, so
    that a 0.1 % drift with loss of contact and one without can both be seen."""
    rows = [{"N": n, "t_lc": 0.1 + 0.01 / n, "acc_rms": 4.8 + 0.1 / n, "acc_rms_no": 4.7 + 0.001 / n, "t_lc_sc": 0.1 + 0.002 / n,
             "acc_rms_sc": 4.8 + 0.01 / n, "Q_rms": 1.6e4, "Q_rms_no": 1.6e4 + 10.0 / n, "Q_rms_sc": 1.6e4 + 1.0 / n} for n in range(1, 4)]  # fmt: skip
    fig = convergence_figure(rows, reference=3, paper_N=2)
    check_figure(fig, "convergence")
    for ax in fig.axes:
        ticks = [t for t in ax.get_xticks() if ax.get_xlim()[0] <= t <= ax.get_xlim()[1]]
        assert ticks and np.allclose(ticks, np.round(ticks))
    acc = fig.axes[1].lines[1].get_ydata()  # bonded acc RMS: % change from N = 3
    assert acc[-1] == 0.0 and acc[0] == pytest.approx(100.0 * ((4.7 + 0.001) / (4.7 + 0.001 / 3) - 1.0))


@pytest.mark.parametrize("law", ["uniform", "parabola"])
def test_statics_shows_the_patch_edges(law: str) -> None:
    from wheelhop.model.physics.statics import static_state

    structure = Structure(N=2, pressure_law=law)
    state = static_state(Parameters(), structure)
    fig = plots.statics_figure(Parameters(), structure, state)
    check_figure(fig, f"statics_{law}")
    p = fig.axes[1].lines[0].get_ydata()
    assert p[0] == 0.0 and p[-1] == 0.0 and p.max() > 0.0  # the pressure falls to zero beyond the patch


def test_modes_one_legend_entry_per_pole_and_the_shapes() -> None:
    from wheelhop.analysis.studies.modes import modes
    from wheelhop.model.linearise import linearise
    from wheelhop.model.physics.contact import ContactState

    found = modes(linearise(Parameters(), Structure(N=2)), Parameters())
    fig = plots.modes_figure(found, ContactState.CONTACT)
    check_figure(fig, "modes")
    legend = fig.axes[0].get_legend()
    assert len(legend.get_texts()) == len(found) == len(fig.axes[0].lines)  # each marker its own entry
    shapes = fig.axes[1].images[0].get_array()
    assert np.allclose(np.asarray(shapes), [[m.shape[c] for c in m.shape] for m in found])  # the shapes, signs kept
    assert np.asarray(shapes).min() < 0.0


def test_modes_in_flight_with_the_rigid_body_poles() -> None:
    from wheelhop.analysis.studies.modes import modes
    from wheelhop.model.linearise import linearise
    from wheelhop.model.physics.contact import ContactState

    found = modes(linearise(Parameters(), Structure(N=1), ContactState.FLIGHT), Parameters())
    assert any(m.label == "rigid-body motion" for m in found)
    check_figure(plots.modes_figure(found, ContactState.FLIGHT), "modes_flight")


def test_bode() -> None:
    from wheelhop.analysis.studies.frequency import bode_study

    f = np.geomspace(0.1, 100.0, 60)
    study = bode_study(Parameters(), Structure(N=2), f, from_kmh(15.0), load_width=True)
    check_figure(plots.bode_figure(f, study["responses"], from_kmh(15.0)), "bode")


def test_random_road() -> None:
    from wheelhop.analysis.studies.random_road import RoadSpectrum, random_road_study

    road = RoadSpectrum("C", from_kmh(15.0))
    from wheelhop.model.errors import WheelhopWarning

    with pytest.warns(WheelhopWarning, match="Monte Carlo window"):  # 2 s: short on purpose, for the figure only
        study = random_road_study(Parameters(), road, Structure(N=1), 1, 2.0, 0)
    check_figure(plots.random_road_figure(Parameters(), Structure(N=1), road, study), "random_road")


def test_preview(pothole_run) -> None:
    acting = np.where(pothole_run.t > 4.6, 800.0 * np.sin(3.0 * pothole_run.t), 0.0)
    runs = {"passive": pothole_run, "LQR": dataclasses.replace(pothole_run, u=acting), "MPC": dataclasses.replace(pothole_run, u=0.5 * acting)}
    fig = plots.preview_figure(runs)
    assert len(fig.legends) == 1 and not any(ax.get_legend() for ax in fig.axes)
    check_figure(fig, "preview")


def test_liftoff_map_legend_outside_the_cells() -> None:
    speeds, values = [5.0, 10.0, 15.0], [0.02, 0.04, 0.06, 0.08]
    t_lc = [[0.0 if v < 0.03 + 0.01 * j else 0.01 * (v - 0.02) * s for j, s in enumerate(speeds)] for v in values]
    lifts = [[int(x > 0) + int(x > 0.005) for x in row] for row in t_lc]
    onset = [{"speed_kmh": s, "onset": 0.03 + 0.01 * j, "evaluations": 5, "note": ""} for j, s in enumerate(speeds)]
    found = {"speeds_kmh": speeds, "name": "hE", "values": values, "t_lc": t_lc, "lift_offs": lifts, "onset": onset, "tolerance": 1e-3,
             "unit": "m", "failures": []}  # fmt: skip
    fig = plots.liftoff_map_figure(found)
    check_figure(fig, "liftoff_map")
    assert any("0.001 m" in t.get_text() for legend in fig.legends for t in legend.get_texts())


def test_liftoff_map_over_an_integer_field() -> None:
    """The number of beam modes as the map's axis: integer ticks, "the first integer" as the onset's rule."""
    onset = [
        {"speed_kmh": 5.0, "onset": None, "evaluations": 1, "note": "lift-off across the range"},
        {"speed_kmh": 10.0, "onset": 2, "evaluations": 2, "note": ""},
    ]
    found = {"speeds_kmh": [5.0, 10.0], "name": "N", "values": [1, 2, 3], "t_lc": [[0.1, 0.2]] * 3, "lift_offs": [[1, 2]] * 3, "onset": onset,
             "tolerance": 1, "unit": "-", "failures": []}  # fmt: skip
    fig = plots.liftoff_map_figure(found)
    check_figure(fig, "liftoff_map_N")
    ticks = [t for t in fig.axes[0].get_yticks() if fig.axes[0].get_ylim()[0] <= t <= fig.axes[0].get_ylim()[1]]
    assert np.allclose(ticks, np.round(ticks)) and "the first integer" in fig.legends[0].get_texts()[0].get_text()


def test_iri_shows_the_profile() -> None:
    from wheelhop.analysis.studies.iri import iri

    d = np.arange(0.0, 120.0, 0.25)
    z = 0.004 * np.sin(2 * np.pi * d / 7.0) + 0.001 * np.random.default_rng(0).standard_normal(d.size)
    fig = plots.iri_figure(iri(d, z, segment=40.0), profile=(d, z))
    check_figure(fig, "iri")
    assert np.allclose(fig.axes[0].lines[0].get_ydata(), 1e3 * z)


def test_sweep_a_line_per_value_or_one_colour_bar() -> None:
    """Two values of the second quantity: a line each, named in the one legend; twelve: colours, one colour bar."""
    rows = [
        {"status": "ok", "speed": s, "c2": c, "acc_rms": 1.0 + 0.1 * s + c / 1e3, "Q_rms": 1e3 * s, "t_lc": 0.01 * s}
        for s in (5, 10, 15)
        for c in (100, 200)
    ]
    rows.append({"status": "failed", "speed": 20, "c2": 100})
    fig = plots.sweep_figure(rows, ["speed", "c2"])
    check_figure(fig, "sweep")
    entries = [t.get_text() for t in fig.legends[0].get_texts()]
    assert entries == ["tyre damping $c_{2}$ = 100 N s/m", "tyre damping $c_{2}$ = 200 N s/m", "failed run"]
    assert not any(getattr(ax, "_colorbar", None) for ax in fig.axes)
    rng = np.random.default_rng(0)
    rows = [{"status": "ok", "speed": s, "c2": c, "acc_rms": s + c, "Q_rms": s, "t_lc": 0.0} for s, c in rng.uniform(1.0, 2.0, (12, 2))]
    fig = plots.sweep_figure(rows, ["speed", "c2"])
    check_figure(fig, "sweep_random")
    assert sum(1 for ax in fig.axes if getattr(ax, "_colorbar", None)) == 1


def test_export_matrices_keep_their_signs() -> None:
    fig = plots.matrices_figure(Parameters(), Structure(N=2))
    check_figure(fig, "export")
    K = np.asarray(fig.axes[2].images[0].get_array())
    assert np.nanmin(K) < 0.0 < np.nanmax(K)  # the coupling terms are negative


def test_export_matrices_of_a_vehicle_with_axles() -> None:
    """The half car's M, C, K drawn as the quarter car's, labelled by coordinate, front axle first;
    the drawn K is the vehicle's (the pitch row couples the axles with opposite signs)."""
    from wheelhop.model.physics.vehicle_library import built_in

    car = built_in("half-car")
    fig = plots.axle_matrices_figure(car)
    check_figure(fig, "export")
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == ["bounce z", "pitch", "axle 1 u", "axle 2 u"]
    K = np.nan_to_num(np.asarray(fig.axes[2].images[0].get_array()))
    a = [axle.position for axle in car.axles]
    assert K[1, 2] * K[1, 3] < 0.0 and np.sign(K[1, 2]) == -np.sign(a[0])  # -k_s,i a_i: front and rear opposite


@pytest.fixture(scope="module")
def crossing():
    from wheelhop.analysis.studies.bridge_case import BridgeCase
    from wheelhop.model.physics.crossing import CrossingStructure

    return BridgeCase(structure=CrossingStructure(N=3), dt=2e-3).run()


def test_crossing_force_limits_from_the_data(crossing) -> None:
    """The quarter car's contact force stays within 19.5-19.7 kN: the axis shows that range, not 0-20 kN,
    and names no switches where there are none."""
    from wheelhop.analysis.studies.bridge_plots import crossing_figure

    R = crossing.signals["R"][:, 0] / 1e3
    assert not crossing.switches() and 19.0 < R.min() < R.max() < 20.0
    fig = crossing_figure(crossing)
    check_figure(fig, "crossing")
    ax_R = fig.axes[1]
    lo, hi = ax_R.get_ylim()
    assert lo > 19.0 and hi - lo < 2.0 * (R.max() - R.min()) and "switches" not in ax_R.get_title()


def test_speeds_figure() -> None:
    from wheelhop.analysis.studies.bridge_plots import speeds_figure
    from wheelhop.model.physics.span import Span

    rows = [{"status": "ok", "speed": v, "amplification": 1.0 + 0.001 * v} for v in (40.0, 80.0, 120.0)] + [{"status": "failed", "speed": 160.0}]
    check_figure(speeds_figure(rows, Span()), "bridge_speeds")


def test_sweep_over_a_count_has_integer_ticks() -> None:
    rows = [{"status": "ok", "N": n, "acc_rms": 4.8 + 0.1 / n, "Q_rms": 1.6e4, "t_lc": 0.1} for n in (1, 2, 3)]
    fig = plots.sweep_figure(rows, ["N"])
    check_figure(fig, "sweep_N")
    fig.canvas.draw()
    ticks = [t for t in fig.axes[0].get_xticks() if fig.axes[0].get_xlim()[0] <= t <= fig.axes[0].get_xlim()[1]]
    assert np.allclose(ticks, np.round(ticks))


def test_sweep_over_a_choice_names_it() -> None:
    """A choice (the pressure law): a line per law, named, the values read from the CSV's text."""
    rows = [{"status": "ok", "speed": str(s), "pressure_law": law, "acc_rms": str(1.0 + 0.1 * s + k), "Q_rms": str(1e3 * s), "t_lc": "0.0"}
            for s in (5, 10) for k, law in enumerate(("uniform", "parabola"))]  # fmt: skip
    fig = plots.sweep_figure(rows, ["speed", "pressure_law"])
    check_figure(fig, "sweep_choice")
    entries = [t.get_text() for t in fig.legends[0].get_texts()]
    assert entries == ["pressure law over the contact patch: parabola", "pressure law over the contact patch: uniform"]


def _figure_with(defect: str):
    """A one-panel figure, well made but for ``defect``."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6, 4), layout="constrained")
    ax = fig.subplots()
    t = np.linspace(0.0, 1.0, 200)
    y = 19.6 + 0.1 * np.sin(2 * np.pi * t)  # a force of 19.5-19.7 kN
    ax.plot(t, y, label="force")
    ax.plot(t, y + 0.01, label="force" if defect == "repeated entry" else "force, shifted")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("tyre force" if defect == "no unit" else "tyre force [kN]")
    ax.set_title("Q_dyn" if defect == "code name" else "tyre force")
    if defect == "forced to zero":
        ax.set_ylim(0.0, 20.0)
    if defect == "data cut":
        ax.set_ylim(19.55, 19.65)
    if defect == "outside":
        ax.text(1.3, 0.5, "a note beyond the edge", transform=ax.transAxes)
    if defect == "legend over data":
        ax.legend(loc="center")
    else:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


@pytest.mark.parametrize("defect", ["no unit", "code name", "forced to zero", "data cut", "outside", "legend over data", "repeated entry"])
def test_the_checks_catch_what_they_check(defect: str) -> None:
    """The checks pass a well-made figure and fail it for each defect they look for."""
    check_figure(_figure_with("none"), "checks_good")
    with pytest.raises(AssertionError):
        check_figure(_figure_with(defect), f"checks_{defect.replace(' ', '_')}")


def test_axle_preview() -> None:
    """The preview figure of a vehicle with axles: a column per axle, one legend."""
    from wheelhop.analysis.studies.axle_preview_plot import axle_preview_figure
    from wheelhop.analysis.studies.preview import preview_study
    from wheelhop.model.physics.vehicle_library import built_in
    from wheelhop.ocp.case import ControlCase

    case = ControlCase.build(Parameters(), Scenario(tmax=1.5), Structure(N=0), vehicle=built_in("half-car"))
    _, runs = preview_study(case, ["passive-axles", "wheelbase-lqr"], show_progress=False)
    fig = axle_preview_figure(runs, case)
    assert len(fig.legends) == 1 and len(fig.axes) == 6
    check_figure(fig, "axle_preview")
