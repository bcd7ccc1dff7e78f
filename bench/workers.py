"""Local worker processes for commands that fly several runs at once (sweeps, ``bench reproduce``).

Workers are started by forkserver (spawn where there is none): JSBSim and numba are not
fork-safe once imported.  Each worker ignores Ctrl-C (the parent handles it: it cancels
what has not started and terminates its workers), keeps the default SIGTERM, dies with
its parent even when that is SIGKILLed (Linux), and imports the simulation once.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from concurrent.futures import Future, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Iterator


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def _mp_context():
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")


def _die_with_parent() -> None:
    """Linux: SIGTERM this process when its parent (the forkserver, itself tied to the command) dies."""
    try:
        import ctypes
        pr_set_pdeathsig = 1
        ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, signal.SIGTERM)
    except (OSError, AttributeError):   # not Linux: the executor's own broken-pipe exit remains
        pass


def _worker_init() -> None:
    """Worker initialiser: Ctrl-C is the parent's to handle (it cancels and keeps finished work).

    SIGTERM keeps its default action (the parent terminates its workers with it), and a
    worker dies with its parent even when that is SIGKILLed.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent()
    import bench.experiment  # noqa: F401  (import and JIT-cache load once per worker, not per job)


@contextmanager
def worker_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """A process pool whose workers are stopped at once if the block is left by an exception
    (Ctrl-C, SIGTERM, a failure), and joined normally otherwise."""
    from bench.compile_notice import one_notice_among_workers
    with one_notice_among_workers():
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=_mp_context(),
                                   initializer=_worker_init)
        clean = False
        try:
            yield pool
            clean = True
        finally:
            procs = list((getattr(pool, "_processes", None) or {}).values())
            pool.shutdown(wait=clean, cancel_futures=True)
            if not clean:   # interrupted: stop our own workers now rather than after their job
                for proc in procs:
                    proc.terminate()
                for proc in procs:
                    proc.join(timeout=10)


def done_future(fn, *args) -> Future:
    """``fn(*args)`` run here and now, as a finished Future (the serial path of a pool's caller)."""
    future: Future = Future()
    try:
        future.set_result(fn(*args))
    except Exception as exc:  # noqa: BLE001 - handed to the caller through the future
        future.set_exception(exc)
    return future
