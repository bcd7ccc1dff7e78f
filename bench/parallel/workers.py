"""Local worker processes for commands that fly several runs at once (sweeps, ``bench reproduce``).

A :class:`concurrent.futures.ProcessPoolExecutor` on the standard library's ``forkserver``
start method: one fresh server process, started by the command, imports what the jobs need
once (its *preload*), and each worker is a fork of it, ready at once, that leaves without
finalising an interpreter.  JSBSim and numba are not fork-safe once in use; the server only
imports them, and the jobs use them in the forks.  A worker sets ``sys.path`` and the working
directory from the command (as a spawned one would), and the server imports on the command's path
(with Python's safe path: not the working directory first), so a ``bench`` package in the
working directory never stands in for the command's.  Before Python 3.11 (no safe path)
the workers are ``spawn``-started, each importing for itself.  What the executor does not do,
and this module adds:

- a worker dies with the command even when that is SIGKILLed: the executor's workers
  would wait for their next job for ever, so each asks the kernel for a SIGTERM when its
  parent dies (Linux ``PR_SET_PDEATHSIG``; the server leaves as soon as the command has
  gone, the standard library's own rule; elsewhere only Ctrl-C and SIGTERM stop them);
- Ctrl-C is the command's: the terminal sends it to the whole process group, so the
  server and the workers are started with SIGINT blocked (the mask is inherited through
  exec and fork) and ignore it from their initializer on, and the command, on Ctrl-C,
  SIGTERM or a failure, kills them rather than waiting for their jobs;
- one BLAS thread per worker (threadpoolctl): the work is parallel across processes, and
  idle OpenBLAS threads busy-wait on the cores the other workers need.

A worker that dies (killed, out of memory) breaks the pool: every job not done fails
with :class:`concurrent.futures.process.BrokenProcessPool`, and one that leaves the pool's
block is raised as :class:`bench.errors.WorkerLostError` (:data:`WORKER_DIED`): the CLI's one
line and exit 1, whichever command it was.
"""

from __future__ import annotations

import importlib
import json
import multiprocessing
import os
import signal
import sys
import threading
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from typing import Iterator, Sequence

from bench.errors import WorkerLostError


#: What a sweep's case imports (beyond numpy and scipy), imported by each local worker as it
#: starts (:func:`worker_pool`'s ``imports``), while the command goes on with its own imports
#: and computes the cases' design data (:mod:`bench.studies.sweep.executors`); a name that does not
#: import is skipped (the case that needs it says why).
SWEEP_CASE_IMPORTS = ("bench.studies.sweep.cases", "bench.flight.experiment", "bench.flight.build", "bench.analysis.flight_analysis",
                      "bench.sim.linearize", "bench.sim.failure_effects", "control")
#: What the jobs of ``bench reproduce`` import (its cases, ablations and comparisons), likewise.
REPORT_JOB_IMPORTS = ("bench.report.cases", "bench.flight.experiment", "bench.sim.linearize",
                      "bench.analysis.flight_analysis", "jsbsim", "pyarrow.parquet", "bench.studies.ablation",
                      "bench.figures.plots", "bench.figures.compare_plots", "bench.figures.html_view",
                      "bokeh.resources")


#: What a command says when a worker process dies under it (the pool is then broken).
WORKER_DIED = ("a worker process died before its jobs were done (killed, e.g. by the system "
               "when out of memory)")

#: The environment variable that tells the fork server the command's pid (its parent) and the
#: command's own ``PYTHONSAFEPATH`` and ``PYTHONPATH`` (JSON).
COMMAND_PID_ENV = "BENCH_FORK_SERVER_PARENT"


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def parent_death_signal(signum: int) -> bool:
    """Linux: have the kernel send ``signum`` to this process when its parent exits
    (``prctl(PR_SET_PDEATHSIG)``: no library wraps it, and ctypes calls it in two lines);
    False elsewhere."""
    try:
        import ctypes
        pr_set_pdeathsig = 1
        ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, signum)
    except (OSError, AttributeError):   # not Linux
        return False
    return True


def _die_with_parent(command_pid: int) -> None:
    """A worker is SIGTERMed when its parent exits: the command, or the fork server, which
    is SIGKILLed as the command exits (:mod:`bench.parallel.fork_server`)."""
    parent = os.getppid()
    if not parent_death_signal(signal.SIGTERM):
        return
    try:
        os.kill(command_pid, 0)
        gone = os.getppid() != parent
    except ProcessLookupError:
        gone = True
    if gone:                            # it exited before the request was made
        os.kill(os.getpid(), signal.SIGTERM)


def _context(imports: Sequence[str]):
    """The start method of :func:`worker_pool`'s workers: the fork server, its preload
    ``imports`` (taken when it starts: the first pool of the command), started now with the
    safe path; ``spawn`` before Python 3.11.  Called with the signals held
    (:func:`_signals_held`), so that the server inherits them blocked."""
    if sys.version_info < (3, 11) or threading.current_thread() is not threading.main_thread():
        return multiprocessing.get_context("spawn")   # (a server is its starting thread's child)
    from multiprocessing import forkserver
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["bench.parallel.fork_server", "numpy", "scipy.linalg", *imports])
    # The server imports on this process's path, in its order (a spawned worker is given it):
    # the working directory only where this process has it, never first by default.
    path = os.pathsep.join(os.path.abspath(entry) if entry else os.getcwd() for entry in sys.path)
    saved = {key: os.environ.get(key) for key in ("PYTHONSAFEPATH", "PYTHONPATH", COMMAND_PID_ENV)}
    # the server is told this process's pid, and puts the two path variables back as they are
    # here before it forks a worker (:mod:`bench.parallel.fork_server`)
    told = json.dumps([os.getpid(), saved["PYTHONSAFEPATH"], saved["PYTHONPATH"]])
    os.environ.update(PYTHONSAFEPATH="1", PYTHONPATH=path, **{COMMAND_PID_ENV: told})
    try:
        forkserver.ensure_running()
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
    return ctx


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


def start_server(imports: Sequence[str] = ()):
    """Start the fork server now, importing ``imports`` while this process goes on (a command
    calls it before its own imports and checks; :func:`worker_pool` forks its workers from it
    later, at once).  Nothing to stop: the server dies with the command.  Returns the start
    method's context (``spawn``, starting nothing, where there is no fork server)."""
    from multiprocessing import resource_tracker
    resource_tracker.ensure_running()   # first: starting it unblocks SIGINT and SIGTERM here
    with _signals_held():
        return _context(imports)


@contextmanager
def worker_pool(workers: int, imports: Sequence[str] = ()) -> Iterator[ProcessPoolExecutor]:
    """A pool of ``workers`` processes, all started at once, stopped at once if the block is
    left by an exception (Ctrl-C, SIGTERM, a failure; a dead worker's ``BrokenProcessPool``
    leaves as :class:`~bench.errors.WorkerLostError`), and joined normally otherwise.  Each
    worker imports ``imports`` as it starts (while this process goes on with its own work).
    Within the block, this process's BLAS libraries run one thread as well."""
    from threadpoolctl import threadpool_limits
    ctx = start_server(imports)
    before = set(multiprocessing.active_children())
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                               initializer=_worker_init, initargs=(os.getpid(), tuple(imports)))
    try:
        with _signals_held():             # each submit starts a worker until there are `workers`
            for _ in range(workers):
                pool.submit(_nothing)
        with threadpool_limits(limits=1):  # this process's BLAS too, while its workers run
            yield pool
    except BrokenProcessPool:
        _stop_now(pool, before)
        raise WorkerLostError(WORKER_DIED) from None
    except BaseException:
        _stop_now(pool, before)
        raise
    pool.shutdown(wait=True)


def _stop_now(pool: ProcessPoolExecutor, before: set) -> None:
    """Stop the workers of ``pool`` now, their jobs unfinished (left by Ctrl-C, SIGTERM or a
    failure); ``before``: the child processes there were before the pool.

    The workers are killed first, and then the pool is shut down waiting for its manager
    thread, which has nothing left to wait for: it closes the pool's queues, and their named
    semaphores are freed (unlinked, and unregistered from the resource tracker) before the
    block is left.  Without the wait the thread still held them when an interrupted command
    exited, without finalising the interpreter (:func:`bench.cli.app.console_main`), and
    the resource tracker reported them as leaked."""
    procs = [p for p in multiprocessing.active_children() if p not in before]
    for proc in procs:                    # now, not once their jobs end
        proc.kill()
    for proc in procs:
        proc.join(timeout=10)
    pool.shutdown(wait=True, cancel_futures=True)


def done_future(fn, *args) -> Future:
    """``fn(*args)`` run here and now, as a finished Future (the serial path of a pool's caller)."""
    future: Future = Future()
    try:
        future.set_result(fn(*args))
    except Exception as exc:  # noqa: BLE001 - handed to the caller through the future
        future.set_exception(exc)
    return future
