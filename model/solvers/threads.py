"""The BLAS threads of the solvers' numerical kernels.

The kernels of a run work on small dense matrices (the exponential integrator's operators and its
numpy path, the eigenvalues of the solver choice, the phi-functions, the static state): a few
microseconds of arithmetic each, far less than it takes a threaded BLAS (OpenBLAS) to wake its
worker threads, which then spin and compete with the main thread for the cores (measured in
``bench/bench_threads.py``: the default path at N = 20 3.8x slower with OpenBLAS's default
threads than with one, with the other core busy). A run therefore holds the BLAS libraries to
one thread, scoped to the run (the caller's setting is restored after it).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

from threadpoolctl import threadpool_limits

from wheelhop.model.arguments import checked

#: BLAS threads for the kernels on small matrices.
KERNEL_THREADS = 1


@contextlib.contextmanager
@checked()
def blas_threads_for_small_matrices() -> Iterator[None]:
    """Hold every loaded BLAS to :data:`KERNEL_THREADS` threads within the block (about 0.6 ms to
    enter and leave: once per run, not per kernel call)."""
    with threadpool_limits(limits=KERNEL_THREADS, user_api="blas"):
        yield
