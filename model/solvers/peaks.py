"""Maxima between output points, by re-integration.

A crossing's accelerations are dominated by its fastest modes, which at the default output step
turn several radians between two output points (mode 20 of the classic span: 12 rad at 1 ms): a
cubic through the points would invent peaks, and the points alone miss them. Where the step does
not resolve the fastest mode, :func:`refined_abs_peak` takes the output points whose modes' envelopes
are the largest, re-integrates from the stored state at the point before each, with the run's own solver,
tolerances and contact states, on a step that turns the fastest mode at most :data:`FINE_TURN`,
and finds the maximum there (cubic Hermite through the fine points' values and slopes: relative
error about turn^4 / 384, 1.6e-4 at 0.5 rad).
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
FINE_TURN = 0.5
#: How many windows are re-integrated for one maximum: those of the largest output points, and those
#: of the largest envelopes.
WINDOWS = 3
#: How far [-] a signal may rise above its modes' envelope at an output point (the forced part of a
#: mode's response is not a free oscillation).
ENVELOPE_MARGIN = 0.1


class Reintegration:
    """A crossing run's solver bound to its problem, parameters and traffic: re-integrates from a
    stored output point with a fine step (its stepper is built, or taken from the default cache,
    on the first use)."""

    def __init__(self, problem: Any, solver: Any, params: Any, scenario: Any, base: np.ndarray, signals: Any) -> None:
        self.problem, self.solver, self.params, self.scenario = problem, solver, params, scenario
        self.base = np.asarray(base, dtype=float)
        self.signals = signals
        self._stepper: Any = None
        #: The fine solutions computed, by (t0, t1, steps): the mid-span's and the deck's maxima often
        #: share their windows.
        self._fine: dict[tuple[float, float, int], tuple[np.ndarray, dict[str, np.ndarray]]] = {}

    def __reduce__(self) -> tuple[Any, tuple[()]]:
        """A pickled result (to or from a worker process) carries no solver: it unpickles as None,
        and the result reads its accelerations at the output points, as its note then says."""
        return _nothing, ()

    def stepper(self) -> Any:
        if self._stepper is None:
            self._stepper = self.solver.stepper(Run(self.problem, self.params, self.scenario, resolve_cache(None)))
        return self._stepper

    def fine(self, t0: float, t1: float, x0: np.ndarray, s: np.ndarray, h: float) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Times over [t0, t1], ``h`` apart (short of t1 by less than h), and the signals there (each
        (times, ...)), from the state ``x0`` at t0 in the contact states ``s``. One step length
        for every window: a solver that prepares each step length (the exponential integrator's
        phi functions) prepares it once."""
        key = (t0, t1, h)
        if key not in self._fine:
            self._fine[key] = self._integrate(t0, t1, x0, s, h)
        return self._fine[key]

    def _integrate(self, t0: float, t1: float, x0: np.ndarray, s: np.ndarray, h: float) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        stepper = self.stepper()
        steps = max(1, math.floor((t1 - t0) / h + 1e-9))
        times = t0 + h * np.arange(steps + 1)
        X = np.empty((steps + 1, x0.size))
        X[0] = x = np.asarray(x0, dtype=float)
        nc = self.problem.model.nc
        for j in range(steps):
            P = np.concatenate([self.base, np.zeros(nc), np.asarray(s, dtype=float), [times[j], math.inf]])  # [base, u, s, t0, t1]
            x, _ = stepper.step(x, P, h)  # one length: no new operators for rounding
            X[j + 1] = x
        S = np.repeat(np.asarray(s, dtype=float)[:, None], steps + 1, axis=1)
        values = self.signals(times[None, :], X.T, S, np.zeros((nc, steps + 1)), self.base)
        return times, {name: np.asarray(v).T for name, v in zip(CROSSING_SIGNALS, values)}


@checked()
def refined_abs_peak(t: np.ndarray, s: np.ndarray, X: np.ndarray, weights: np.ndarray, modal: np.ndarray, rates: np.ndarray,
                     omegas: np.ndarray, reintegration: Reintegration, peak: Callable[..., tuple[np.ndarray, np.ndarray]],
                     signal: str = "Tdd", slope: str = "Tddd") -> tuple[int, float, float]:  # fmt: skip
    """The largest |row of weights @ signal| between output points: the row, the value and when [s].

    The windows of two output steps around the :data:`WINDOWS` largest output points and around
    the :data:`WINDOWS` points of the largest envelopes, sum_k |w_k| sqrt(a_k^2 + (a_k' / omega_k)^2)
    (a bound of a free oscillation), are re-integrated, but for those whose bound, with
    :data:`ENVELOPE_MARGIN`, is below the largest value found.

    Parameters
    ----------
    t : (n,) output times [s]; s : (n, nc) contact states; X : (n, nx) states.
    weights : (k, m)
        The combination of the signal's columns (mode shapes at k positions).
    modal, rates : (n, m)
        The signal and its time derivative at the output points (the modal accelerations).
    omegas : (m,)
        The modes' angular frequencies [rad/s] (the envelopes, and the fine step from the fastest).
    reintegration : Reintegration
        The run's solver, from which the fine solution comes.
    peak : callable
        ``peak(t, y, dy) -> (values, times)``: each row's maximum between points from its values
        and slopes (:func:`~wheelhop.model.solvers.crossing_result.hermite_peak`).
    signal, slope : str
        The names of the signal and its derivative among the run's signals.
    """
    y = weights @ modal.T
    size = np.max(np.abs(y), axis=0)
    i0 = int(np.argmax(size))
    best = (int(np.argmax(np.abs(y[:, i0]))), float(size[i0]), float(t[i0]))
    envelope = np.max(np.abs(weights) @ np.hypot(modal, rates / omegas).T, axis=0)
    bound = np.maximum(envelope, np.maximum(envelope[np.r_[0, : t.size - 1]], envelope[np.r_[1 : t.size, t.size - 1]]))
    peaks = [int(i) for i in np.argsort(size)[::-1] if _local_max(size, int(i))][:WINDOWS]
    bounded = [int(i) for i in np.argsort(bound)[::-1][:WINDOWS]]
    step = float(np.median(np.diff(t)))  # the output step
    h = step / math.ceil(step * float(np.max(omegas)) / FINE_TURN)
    done: set[tuple[int, int]] = set()
    for i in dict.fromkeys(peaks + bounded):
        if bound[i] * (1.0 + ENVELOPE_MARGIN) <= best[1]:
            continue
        a, b = _window(t, s, i)
        if a == b or (a, b) in done:
            continue
        done.add((a, b))
        times, out = reintegration.fine(float(t[a]), float(t[b]), X[a], s[a], h)
        yf, dyf = weights @ out[signal].T, weights @ out[slope].T
        for values, when in (peak(times, yf, dyf), peak(times, -yf, -dyf)):
            k = int(np.argmax(values))
            if values[k] > best[1]:
                best = (k, float(values[k]), float(when[k]))
    return best


def _nothing() -> None:
    return None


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
