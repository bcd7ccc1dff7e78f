"""Local worker processes for commands that fly several runs at once (sweeps, ``bench reproduce``).

A :class:`concurrent.futures.ProcessPoolExecutor` of ``spawn``-started workers: JSBSim and
numba are not fork-safe once in use, and a spawned worker is a fresh interpreter on this
process's ``sys.path``, a child of the command.  What the executor does not do, and this
module adds:

- a worker dies with the command even when that is SIGKILLed: the executor's workers
  would wait for their next job for ever, so each asks the kernel for a SIGTERM when its
  parent dies (Linux ``PR_SET_PDEATHSIG``; elsewhere only Ctrl-C and SIGTERM stop them);
- Ctrl-C is the command's: the terminal sends it to the whole process group, so the
  workers are started with SIGINT blocked (the mask is inherited through exec) and ignore
  it from their initializer on, and the command, on Ctrl-C, SIGTERM or a failure, kills
  them rather than waiting for their jobs;
- one BLAS thread per worker (threadpoolctl): the work is parallel across processes, and
  idle OpenBLAS threads busy-wait on the cores the other workers need.

A worker that dies (killed, out of memory) breaks the pool: every job not done fails
with :class:`concurrent.futures.process.BrokenProcessPool`.
"""

from __future__ import annotations

import importlib
import multiprocessing
import os
import signal
import threading
import weakref
from concurrent.futures import Future, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Iterator, Sequence


#: What a sweep's case imports (beyond numpy and scipy), imported by each local worker as it
#: starts (:func:`worker_pool`'s ``imports``), while the command goes on with its own imports
#: and computes the cases' design data (:mod:`bench.studies.sweep.executors`); a name that does not
#: import is skipped (the case that needs it says why).
SWEEP_CASE_IMPORTS = ("bench.studies.sweep.cases", "bench.flight.experiment", "bench.flight.build", "bench.analysis.flight_analysis",
                      "bench.sim.linearize", "bench.sim.failure_effects", "control")


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def _die_with_parent(command_pid: int) -> None:
    """Linux: have the kernel SIGTERM this worker when the command that started it exits
    (``prctl(PR_SET_PDEATHSIG)``: no library wraps it, and ctypes calls it in two lines)."""
    try:
        import ctypes
        pr_set_pdeathsig = 1
        ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, signal.SIGTERM)
    except (OSError, AttributeError):   # not Linux
        return
    if os.getppid() != command_pid:     # it exited before the request was made
        os.kill(os.getpid(), signal.SIGTERM)


def _worker_init(command_pid: int, imports: Sequence[str]) -> None:
    """Worker initialiser: Ctrl-C is the command's to handle, SIGTERM kills (no longer held
    as at its start, :func:`_signals_held`), the worker dies with the command, imports
    ``imports`` (what its jobs need), and its BLAS libraries (numpy's, scipy's) run one
    thread each."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_SETMASK, ())
    _die_with_parent(command_pid)
    for name in ("numpy", "scipy.linalg", *imports):   # numpy's and scipy's BLAS, for threadpoolctl
        try:
            importlib.import_module(name)
        except ModuleNotFoundError:     # a warm-up: an optional extra (bokeh) may be absent, and
            pass                        # the job that needs it says so when it imports it
    from threadpoolctl import threadpool_limits
    threadpool_limits(limits=1)


def _nothing() -> None:
    """The job that starts a worker (:func:`worker_pool`)."""


@contextmanager
def _signals_held() -> Iterator[None]:
    """Within the block, processes started inherit SIGINT and SIGTERM blocked, and a Ctrl-C
    or SIGTERM to this process is held until the block ends, then raised: a worker is never
    left half-started, waiting for what its parent was about to send it, and no signal is
    lost.  Signals are the main thread's: elsewhere, nothing is changed."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    # The mask holds a signal sent to this thread, and the workers started now inherit it
    # through exec (they ignore SIGINT and unblock it in their initializer, which drops a
    # Ctrl-C the terminal sent them meanwhile).  A signal another thread of this process
    # takes (a mask is per thread; native libraries start threads) reaches Python's handler
    # all the same: the handlers here only note it, and it is raised again once the workers
    # are whole.  (SIG_IGN here would have it discarded on that thread: a lost Ctrl-C.)
    held: list[int] = []

    def hold(signum, frame):
        held.append(signum)
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    handlers = {sig: signal.signal(sig, hold) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        if held:
            signal.raise_signal(held[0])


@contextmanager
def worker_pool(workers: int, imports: Sequence[str] = ()) -> Iterator[ProcessPoolExecutor]:
    """A pool of ``workers`` processes, all started at once, stopped at once if the block is
    left by an exception (Ctrl-C, SIGTERM, a failure), and joined normally otherwise.  Each
    worker imports ``imports`` as it starts (while this process goes on with its own work).
    Within the block, this process's BLAS libraries run one thread as well."""
    from threadpoolctl import threadpool_limits
    before = set(multiprocessing.active_children())
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_worker_init, initargs=(os.getpid(), tuple(imports)))
    _started[pool] = (before, workers)
    try:
        with _signals_held():             # each submit starts a worker until there are `workers`
            for _ in range(workers):
                pool.submit(_nothing)
        with threadpool_limits(limits=1):  # this process's BLAS too, while its workers run
            yield pool
    except BaseException:
        stop_now(pool)
        raise
    pool.shutdown(wait=True)


#: Per pool :func:`worker_pool` started: the child processes that were there before it (its
#: workers are the children that are not) and its size.
_started: "weakref.WeakKeyDictionary[ProcessPoolExecutor, tuple[set, int]]" = weakref.WeakKeyDictionary()


def pool_size(pool: ProcessPoolExecutor) -> int:
    """How many workers :func:`worker_pool` started ``pool`` with."""
    return _started[pool][1]


def stop_now(pool: ProcessPoolExecutor) -> None:
    """Stop the workers of a :func:`worker_pool` now, their jobs unfinished (left by Ctrl-C,
    SIGTERM or a failure; also for a caller inside a pool it did not start)."""
    before = _started[pool][0]
    procs = [p for p in multiprocessing.active_children() if p not in before]
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:                    # now, not once their jobs end
        proc.kill()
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
