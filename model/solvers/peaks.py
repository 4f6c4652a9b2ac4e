"""Maxima between output points, by re-integration.

A crossing's accelerations are dominated by its fastest modes, which at the default output step
turn several radians between two output points (mode 20 of the classic span: 12 rad at 1 ms): a
cubic through the points would invent peaks, and the points alone miss them. Where the step does
not resolve the fastest mode, :func:`refined_abs_peak` takes the output points around the largest
values, re-integrates from the stored state at the point before each, with the run's own solver,
tolerances and contact states, on a step that turns the fastest mode at most :data:`FINE_TURN`,
and finds the maximum there (cubic Hermite through the fine points' values and slopes: relative
error about turn^4 / 384, 1e-5 at 0.25 rad).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.cache import resolve_cache
from wheelhop.model.physics.crossing import CROSSING_SIGNALS
from wheelhop.model.solvers.base import Run

#: The most a fine step may turn the fastest mode [rad].
FINE_TURN = 0.25
#: How many of the largest output points are re-integrated around.
CANDIDATES = 4


class Reintegration:
    """A crossing run's solver bound to its problem, parameters and traffic: re-integrates from a
    stored output point with a fine step (its stepper is built, or taken from the default cache,
    on the first use)."""

    def __init__(self, problem: Any, solver: Any, params: Any, scenario: Any, base: np.ndarray, signals: Any) -> None:
        self.problem, self.solver, self.params, self.scenario = problem, solver, params, scenario
        self.base = np.asarray(base, dtype=float)
        self.signals = signals
        self._stepper: Any = None

    def stepper(self) -> Any:
        if self._stepper is None:
            self._stepper = self.solver.stepper(Run(self.problem, self.params, self.scenario, resolve_cache(None)))
        return self._stepper

    def fine(self, t0: float, t1: float, x0: np.ndarray, s: np.ndarray, steps: int) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Times (steps + 1,) over [t0, t1] and the signals there (each (steps + 1, ...)), from the
        state ``x0`` at t0 in the contact states ``s``."""
        stepper = self.stepper()
        times = np.linspace(t0, t1, steps + 1)
        X = np.empty((steps + 1, x0.size))
        X[0] = x = np.asarray(x0, dtype=float)
        for j in range(steps):
            P = np.concatenate([self.base, [0.0], np.asarray(s, dtype=float), [times[j], math.inf]])
            x, _ = stepper.step(x, P, float(times[j + 1] - times[j]))
            X[j + 1] = x
        S = np.repeat(np.asarray(s, dtype=float)[:, None], steps + 1, axis=1)
        values = self.signals(times[None, :], X.T, S, np.zeros((1, steps + 1)), self.base)
        return times, {name: np.asarray(v).T for name, v in zip(CROSSING_SIGNALS, values)}


@checked()
def refined_abs_peak(t: np.ndarray, s: np.ndarray, X: np.ndarray, y: np.ndarray, weights: np.ndarray, omega_max: float,
                     reintegration: Reintegration, peak: Callable[..., tuple[np.ndarray, np.ndarray]], signal: str = "Tdd",
                     slope: str = "Tddd") -> tuple[int, float, float]:  # fmt: skip
    """The largest |row of weights @ signal| between output points: the row, the value and when [s].

    Parameters
    ----------
    t : (n,) output times [s]; s : (n, nc) contact states; X : (n, nx) states.
    y : (k, n)
        ``weights @ signal`` at the output points.
    weights : (k, m)
        The combination of the signal's columns (mode shapes at k positions).
    omega_max : float
        The fastest mode's angular frequency [rad/s] (sets the fine step).
    reintegration : Reintegration
        The run's solver, from which the fine solution comes.
    peak : callable
        ``peak(t, y, dy) -> (values, times)``: each row's maximum between points from its values
        and slopes (:func:`~wheelhop.model.solvers.crossing_result.hermite_peak`).
    signal, slope : str
        The signal and its time derivative (``Tdd`` and ``Tddd``: the modal accelerations).
    """
    size = np.max(np.abs(y), axis=0)
    row0 = int(np.argmax(np.abs(y[:, int(np.argmax(size))])))
    best = (row0, float(size.max()), float(t[int(np.argmax(size))]))
    order = [i for i in np.argsort(size)[::-1] if _local_max(size, i)][:CANDIDATES]
    for i in order:
        a, b = _window(t, s, int(i))
        if a == b:
            continue
        steps = max(2, math.ceil((t[b] - t[a]) * omega_max / FINE_TURN))
        times, out = reintegration.fine(float(t[a]), float(t[b]), X[a], s[a], steps)
        yf, dyf = weights @ out[signal].T, weights @ out[slope].T
        up, down = peak(times, yf, dyf), peak(times, -yf, -dyf)
        for values, when in (up, down):
            k = int(np.argmax(values))
            if values[k] > best[1]:
                best = (k, float(values[k]), float(when[k]))
    return best


def _local_max(size: np.ndarray, i: int) -> bool:
    return bool((i == 0 or size[i] >= size[i - 1]) and (i == size.size - 1 or size[i] >= size[i + 1]))


def _window(t: np.ndarray, s: np.ndarray, i: int) -> tuple[int, int]:
    """The output points around point i over which the solution is smooth: one step each side,
    short of a stop or a switch (a step of zero length, or a change of contact state)."""
    a, b = max(i - 1, 0), min(i + 1, t.size - 1)
    if a < i and (t[a] == t[i] or not np.array_equal(s[a], s[i])):
        a = i
    if b > i and (t[b] == t[i] or not np.array_equal(s[b], s[i])):
        b = i
    return a, b
