"""Local worker processes for commands that fly several runs at once (sweeps, ``bench reproduce``).

Workers are started by forkserver (spawn where there is none): JSBSim and numba are not
fork-safe once in use, and a command's own process has flown or compiled by the time it
starts workers.  The forkserver only imports the modules the jobs need, so each worker is
forked with them imported, and runs one BLAS thread (:mod:`bench.blas_threads`).  Each
worker ignores Ctrl-C (the parent handles it: it cancels what has not started and
terminates its workers), keeps the default SIGTERM, and dies with the command even when that
is SIGKILLed, and with the forkserver (Linux).
"""

from __future__ import annotations

import gc
import importlib
import multiprocessing
import os
import select
import signal
import sys
import threading
import time
from concurrent.futures import Future, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Iterator, Mapping, Sequence

from bench.blas_threads import ONE_THREAD_ENV


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def _server_path() -> dict[str, str]:
    """Environment for the forkserver to import what this process would: ``PYTHONPATH`` this
    process's ``sys.path``, and ``PYTHONSAFEPATH`` (Python >= 3.11) for no working directory
    ahead of it.  Python starts the server with ``-c``, which puts its working directory
    first, and the server does not take this process's path (Python 3.11): run from a
    directory holding another ``bench`` or ``controllers`` package, or with this one on a
    path only this process has, the workers would run other code than this process."""
    return {"PYTHONSAFEPATH": "1",
            "PYTHONPATH": os.pathsep.join(os.path.abspath(p) if p else os.getcwd() for p in sys.path)}


#: What a worker imports before its first job when its pool names nothing else: what a run
#: needs (the simulation, JSBSim, the design and its loop analysis through python-control,
#: the parquet log writer).
RUN_MODULES = ("bench.experiment", "bench.linearize", "bench.flight_analysis", "jsbsim",
               "pyarrow.parquet")
#: What the jobs of ``bench reproduce`` import: a run's modules, figures, views, ablations.
REPORT_MODULES = RUN_MODULES + ("bench.report.cases", "bench.ablation", "bench.plots",
                                "bench.compare_plots", "bench.html_view", "bokeh.resources")


@contextmanager
def _environment_for_children(defaults: Mapping[str, str],
                              forced: Mapping[str, str] | None = None) -> Iterator[None]:
    """Within the block, processes started get ``defaults`` where this process's environment
    does not set them, and ``forced`` in any case; afterwards the environment is as it was
    (a library caller keeps its own)."""
    forced = dict(forced or {})
    saved = {name: os.environ.get(name) for name in {*defaults, *forced}}
    os.environ.update({k: v for k, v in defaults.items() if k not in os.environ})
    os.environ.update(forced)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _mp_context(preload: Sequence[str]):
    """The forkserver context, its server to import ``preload`` when it starts; spawn where
    there is no forkserver.  The server is started once per process, by the first pool."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(list(preload))
    return ctx


def start_forkserver(modules: Sequence[str]) -> None:
    """Start the forkserver now, importing ``modules``, while this process goes on with its
    own imports; the workers of a later :func:`worker_pool` are forked from it with them
    imported.  Nothing to do where there is no forkserver, or once it runs.

    The server starts with Ctrl-C ignored: it is in the terminal's process group, and
    Python's forkserver only ignores SIGINT once its imports are done, so a Ctrl-C during
    them would print its traceback beside this process's "interrupted".  It inherits the
    ignored SIGINT through exec; meanwhile SIGINT is also blocked here, so that a Ctrl-C in
    that moment is held (Linux keeps a blocked signal pending even while it is ignored)
    and reaches this process's own handler once it is restored.  The resource tracker,
    which the forkserver starts first, is started before that moment: starting it unblocks
    SIGINT (Python's ``resource_tracker.ensure_running``), and a Ctrl-C that came while
    SIGINT was ignored and no longer blocked would be lost.
    """
    if _mp_context(modules).get_start_method() != "forkserver":
        return
    from multiprocessing import forkserver, resource_tracker
    with _environment_for_children(ONE_THREAD_ENV, _server_path()):
        if threading.current_thread() is not threading.main_thread():   # signals are the main thread's
            forkserver.ensure_running()
            return
        resource_tracker.ensure_running()     # before SIGINT is ignored (see above)
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        handler = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            forkserver.ensure_running()
        finally:
            signal.signal(signal.SIGINT, handler)
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)


def _wait_for_forkserver() -> None:
    """Return once the forkserver serves (its imports done), by starting a process that
    does nothing.  A Ctrl-C or SIGTERM while a pool's worker waits for the server would
    leave the server to fork it after this process has gone, and that worker would fail
    loudly unpacking the pool's queues; a process that does nothing has nothing to fail on."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        probe = multiprocessing.get_context("forkserver").Process(target=_nothing, daemon=True)
        probe.start()
        probe.join()


def _nothing() -> None:
    """The probe's job (:func:`_wait_for_forkserver`)."""


def _prctl(option: int, arg) -> None:
    """Linux's ``prctl(option, arg)``; nothing elsewhere."""
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(option, arg)
    except (OSError, AttributeError):   # not Linux
        pass


def _die_with_parent() -> None:
    """Linux: SIGTERM this process when its parent (the forkserver) dies."""
    pr_set_pdeathsig = 1
    _prctl(pr_set_pdeathsig, signal.SIGTERM)


#: the name (Linux ``comm``) of a worker's thread that waits for the command to exit
WATCH_THREAD_NAME = "bench-watch"


def _die_with_command(command_pid: int) -> None:
    """SIGTERM this worker once the command that started its pool has exited, however it
    exited.  Its parent is the forkserver, which lives on while a worker does (each worker
    holds the server's "alive" pipe), and a worker waiting for its next job from a command
    that was SIGKILLed would wait for ever: without this, a SIGKILLed ``bench reproduce``
    left its server and workers running.  Waits on a pidfd (Linux >= 5.3), which is ready
    once the command has exited even while it is an unreaped zombie; elsewhere polls the
    command's pid every second, which sees a zombie as alive (a parent that reaps the
    command only after reading the workers' inherited stdout would then wait on them).
    The watch runs in a thread named :data:`WATCH_THREAD_NAME`."""
    try:
        pidfd = os.pidfd_open(command_pid)
    except ProcessLookupError:           # gone already
        os.kill(os.getpid(), signal.SIGTERM)
        return
    except (AttributeError, OSError):   # no pidfd here: poll
        pidfd = None

    def watch() -> None:
        pr_set_name = 15
        _prctl(pr_set_name, WATCH_THREAD_NAME.encode())
        if pidfd is not None:
            select.select([pidfd], [], [])   # readable once the process has exited
        else:
            while True:
                time.sleep(1.0)
                try:
                    os.kill(command_pid, 0)
                except ProcessLookupError:
                    break
                except PermissionError:     # alive (another user's, after a pid reuse)
                    pass
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=watch, name=WATCH_THREAD_NAME, daemon=True).start()


def _worker_init(modules: Sequence[str], command_pid: int) -> None:
    """Worker initialiser: Ctrl-C is the parent's to handle (it cancels and keeps finished work).

    SIGTERM keeps its default action (the parent terminates its workers with it), and a
    worker dies with the command (``command_pid``) even when that is SIGKILLed, and with
    the forkserver.  It imports ``modules`` once, not per job (at no cost where the
    forkserver has imported them); one that cannot be imported (an optional dependency) is
    left to the job that needs it.  What is then in memory (some 200,000 objects of the
    imported libraries, there until the worker exits) is frozen out of the garbage
    collector's full passes, which would otherwise walk it again on every pass.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent()
    _die_with_command(command_pid)
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError:
            pass
    gc.freeze()


@contextmanager
def worker_pool(workers: int, modules: Sequence[str] = RUN_MODULES) -> Iterator[ProcessPoolExecutor]:
    """A process pool whose workers are stopped at once if the block is left by an exception
    (Ctrl-C, SIGTERM, a failure), and joined normally otherwise.

    ``modules`` are what the jobs import: the forkserver imports them once (in this
    process's first pool) and every worker is forked with them imported, instead of each
    worker importing them for itself (~2 s for the simulation, python-control and
    matplotlib).  Each worker runs one BLAS thread (:mod:`bench.blas_threads`).
    """
    start_forkserver(modules)
    _wait_for_forkserver()
    with _environment_for_children(ONE_THREAD_ENV):
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=_mp_context(modules),
                                   initializer=_worker_init,
                                   initargs=(tuple(modules), os.getpid()))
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
