"""Calling CasADi Functions with numpy arrays through CasADi's buffer interface.

A Function's ordinary call returns ``DM`` objects whose conversion to numpy goes through Python
lists: for a 14 x 100 block of states it costs as much as integrating it (measured). The buffer
interface writes the results straight into numpy arrays.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked


class Buffered:
    """A compiled Function called through CasADi's buffer interface with numpy arrays.

    Called with positional arguments it returns a list of outputs; with keywords (the names of
    its inputs) a dict by output name, as integrators are called.
    """

    def __init__(self, fn: ca.Function) -> None:
        self.fn = fn
        self._buffer, self._trigger = fn.buffer()
        self._args = [np.zeros(fn.sparsity_in(i).numel()) for i in range(fn.n_in())]
        self._res = [np.zeros(fn.sparsity_out(i).numel()) for i in range(fn.n_out())]
        for i, a in enumerate(self._args):
            self._buffer.set_arg(i, memoryview(a))
        for i, r in enumerate(self._res):
            self._buffer.set_res(i, memoryview(r))
        self._shapes = [(fn.size1_out(i), fn.size2_out(i)) for i in range(fn.n_out())]
        self._names_in = fn.name_in()
        self._names_out = fn.name_out()

    def name(self) -> str:
        return self.fn.name()

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        if kwargs:  # unnamed inputs are zero, as CasADi's defaults
            args = tuple(kwargs.get(name, 0.0) for name in self._names_in)
        for slot, value in zip(self._args, args):
            slot[:] = np.asarray(value, dtype=float).ravel(order="F")
        self._trigger()
        outs = [r.reshape(shape, order="F").copy() for r, shape in zip(self._res, self._shapes)]
        return dict(zip(self._names_out, outs)) if kwargs else outs


#: Points per call of the mapped output signals.
SIGNAL_BLOCK = 1024


@checked()
def signal_blocks(signals: ca.Function) -> Blocks:
    """The output-signal Function (t, x, s, u, base) over any number of points, in mapped blocks."""
    return Blocks(Buffered(signals.map("signals_block", "serial", SIGNAL_BLOCK, [4], [])), None, SIGNAL_BLOCK, shared=(4,))


class Blocks:
    """A per-point Function over any number of points, through a compiled map of fixed width
    (the last block padded); inputs in ``shared`` are the same for every point."""

    def __init__(self, block: Buffered, single: Buffered | None, width: int, shared: tuple[int, ...]) -> None:
        self.block, self.single, self.width, self.shared = block, single, width, shared

    def __call__(self, *args: Any) -> Any:
        # Per-point inputs as (rows, points); a scalar or a vector is one point.
        columns = [np.asarray(a, dtype=float) for a in args]
        columns = [c if i in self.shared else (c.reshape(-1, 1) if c.ndim < 2 else c) for i, c in enumerate(columns)]
        n = max(c.shape[1] for i, c in enumerate(columns) if i not in self.shared)
        if n == 1 and self.single is not None:
            out = self.single(*args)
            return float(out[0].ravel()[0]) if len(out) == 1 else out
        pieces: list[list[np.ndarray]] = []
        for start in range(0, n, self.width):
            stop = min(start + self.width, n)
            block_args = []
            for i, c in enumerate(columns):
                if i in self.shared:
                    block_args.append(c)
                    continue
                part = c[:, start:stop] if c.shape[1] > 1 else np.repeat(c, stop - start, axis=1)
                if part.shape[1] < self.width:
                    part = np.concatenate([part, np.repeat(part[:, -1:], self.width - part.shape[1], axis=1)], axis=1)
                block_args.append(part)
            pieces.append([o[:, : stop - start] for o in self.block(*block_args)])
        return [np.concatenate([p[k] for p in pieces], axis=1) for k in range(len(pieces[0]))]
