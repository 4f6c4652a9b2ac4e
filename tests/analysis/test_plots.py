"""Figures fit their data: the window follows the road and the events, the y-limits are not
flattened by one spike, titles say what was run, counts get integer ticks."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # the tests draw off screen; the library never chooses a backend itself

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from wheelhop.analysis.studies.plots import LEAD, SETTLE, activity_window, convergence_figure, robust_ylim, simulation_figure  # noqa: E402
from wheelhop.model import Pothole, Scenario, Sine, Structure, from_kmh, simulate  # noqa: E402


@pytest.fixture(scope="module")
def pothole_run():
    """A pothole 20 m down the road at 15 km/h: its edges at 4.8 s and after."""
    road = Pothole(depth=0.08, length=0.6, edge=0.05, start=20.0)
    return simulate(None, Scenario(V=from_kmh(15.0), tmax=7.0, road=road), structure=Structure(N=2))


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


def test_a_spike_is_cut_off_and_noted() -> None:
    fig, ax = plt.subplots()
    data = np.sin(np.linspace(0.0, 20.0, 2000))
    data[1000] = -800.0  # one sample, as a tyre force jumping at a kink
    ax.plot(data)
    robust_ylim(ax, [data])
    lo, hi = ax.get_ylim()
    assert -1.5 < lo < -1.0 and 1.0 < hi < 1.5
    assert any("spikes cut off: min -800" in t.get_text() for t in ax.texts)
    fig2, ax2 = plt.subplots()
    robust_ylim(ax2, [np.sin(np.linspace(0.0, 20.0, 2000))])  # no spike: the data's own range
    assert ax2.get_ylim()[0] < -1.0 and not ax2.texts
    plt.close("all")


def test_the_simulation_figure_is_titled_by_what_ran(pothole_run) -> None:
    fig = simulation_figure(pothole_run)
    titles = " ".join(a.get_title() for a in fig.axes) + (fig._suptitle.get_text() if fig._suptitle else "")
    assert "pothole" in titles and "Fig. 7" not in titles
    lo, hi = activity_window([pothole_run])
    assert fig.axes[0].get_xlim() == pytest.approx((lo, hi))
    plt.close(fig)


def test_convergence_has_integer_ticks_for_N() -> None:
    """N is an integer axis; the RMS panels show the relative change from the reference N, so
    that a 0.1 % drift with loss of contact and one without can both be seen."""
    rows = [{"N": n, "t_lc": 0.1 + 0.01 / n, "acc_rms": 4.8 + 0.1 / n, "acc_rms_no": 4.7 + 0.001 / n,
             "Q_rms": 1.6e4, "Q_rms_no": 1.6e4 + 10.0 / n} for n in range(1, 4)]  # fmt: skip
    fig = convergence_figure(rows, reference=3, paper_N=2)
    fig.canvas.draw()
    for ax in fig.axes:
        ticks = [t for t in ax.get_xticks() if ax.get_xlim()[0] <= t <= ax.get_xlim()[1]]
        assert ticks and np.allclose(ticks, np.round(ticks))
    acc = fig.axes[1].lines[1].get_ydata()  # bonded acc RMS: % change from N = 3
    assert acc[-1] == 0.0 and acc[0] == pytest.approx(100.0 * ((4.7 + 0.001) / (4.7 + 0.001 / 3) - 1.0))
