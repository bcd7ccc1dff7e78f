"""One BLAS/OpenMP thread per process: the bench runs in parallel across processes, not threads.

The bench's matrices are tiny (a few states) and its long arrays are a run's samples, so a
second BLAS thread buys nothing.  It costs: after a call that OpenBLAS splits over its
threads (a dot product over a run's samples, say), the idle threads busy-wait for their
next job, on the core another worker of :mod:`bench.workers` runs on.  Measured with
``bench reproduce`` on 2 cores, three pairs alternated: 14.2-15.6 s with OpenBLAS's default
threads, 11.6-12.3 s with one (20.8-22.0 instead of 26.2-28.2 CPU-s).

The libraries read these variables once, when they are loaded: :func:`one_thread_per_process`
must run before numpy is imported to act on the process itself; it acts on every process
started after it either way (the worker pools of :mod:`bench.workers` set the same for
their processes).  A value the user has set is kept.
"""

from __future__ import annotations

import os

#: variable -> value: OpenBLAS (numpy's and scipy's wheels), MKL, and OpenMP (MKL's threads, pyarrow's CPU pool)
ONE_THREAD_ENV = {"OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}


def one_thread_per_process() -> None:
    """Set :data:`ONE_THREAD_ENV` in this process's environment where it is unset (the CLI,
    before its first numpy import)."""
    for name, value in ONE_THREAD_ENV.items():
        os.environ.setdefault(name, value)
