"""Where a sweep's cases run: serially in-process, on local worker processes
(:mod:`bench.parallel.workers`), or on a dask.distributed cluster; one iterator of finished records."""

from __future__ import annotations

import itertools
import logging
import os
from concurrent.futures import FIRST_COMPLETED, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Iterable, Iterator


from bench.parallel.workers import SWEEP_CASE_IMPORTS, worker_pool
from bench.errors import SweepError
from bench.studies.sweep.schema import CASES_IN_FLIGHT_PER_WORKER, DASK_CONNECT_TIMEOUT_S
from bench.studies.sweep.cases import CaseSpec, lost_record, run_case


# -------------------------------------------------------------------- execution
def _run_serial(specs: Iterable[CaseSpec]) -> Iterator[tuple[CaseSpec, dict]]:
    for spec in specs:
        yield spec, run_case(spec)


def _design_data(specs: Iterable[CaseSpec]) -> dict:
    """The linearisations the ``specs`` need (:func:`bench.flight.build.known_derivatives`), computed
    here once for all workers, which would each compute them in their first case.  A spec
    that does not load is skipped: its case reports why."""
    from bench.flight.build import known_derivatives
    from bench.config.scenario import load_scenario
    known: dict = {}
    for spec in specs:
        try:
            scenario, _ = load_scenario(spec.scenario, spec.overrides)
            known.update(known_derivatives(scenario))
        except Exception:   # noqa: BLE001 - the case itself records its error
            continue
    return known


def _run_processes(specs: Iterable[CaseSpec], workers: int) -> Iterator[tuple[CaseSpec, dict]]:
    """Local worker processes (:mod:`bench.parallel.workers`), at most
    :data:`CASES_IN_FLIGHT_PER_WORKER` cases per worker submitted at a time.

    The workers start first; while they start (the fork server's imports, unless ``bench
    sweep`` started it before its own), this process computes the design data of the first
    cases' scenarios (:func:`_design_data`) and hands it to every case, so no worker
    linearises what this one did."""
    with worker_pool(workers, imports=SWEEP_CASE_IMPORTS) as pool:
        yield from _fly_on(pool, specs, workers)


def _fly_on(pool, specs: Iterable[CaseSpec], workers: int) -> Iterator[tuple[CaseSpec, dict]]:
    specs = iter(specs)
    window = workers * CASES_IN_FLIGHT_PER_WORKER
    first = list(itertools.islice(specs, window))
    design = _design_data(first)
    specs = itertools.chain(first, specs)
    in_flight: dict = {}
    broken: BaseException | None = None
    while True:
        while broken is None and len(in_flight) < window:
            spec = next(specs, None)
            if spec is None:
                break
            try:
                in_flight[pool.submit(run_case, spec, design)] = spec
            except BrokenProcessPool as exc:   # a worker died: no case can run any more
                broken = exc
                yield spec, lost_record(spec, exc)
        if not in_flight:
            break
        done, _ = wait(in_flight, return_when=FIRST_COMPLETED)
        for future in sorted(done, key=lambda f: in_flight[f].index):
            spec = in_flight.pop(future)
            try:
                yield spec, future.result()
            except Exception as exc:   # worker died (BrokenProcessPool) or the spec did not pickle
                broken = broken or (exc if isinstance(exc, BrokenProcessPool) else None)
                yield spec, lost_record(spec, exc)
    if broken is not None:             # what was never submitted is lost too
        for spec in specs:
            yield spec, lost_record(spec, broken)


def connect_dask(address: str):
    """A ``dask.distributed.Client`` for ``address``, or :class:`SweepError` at once saying why not.

    Refused: dask not installed (it is the optional ``dask`` extra), an address that is not
    ``[scheme://]host:port``, and a scheduler that does not answer within
    :data:`DASK_CONNECT_TIMEOUT_S`.
    """
    import re
    if not re.fullmatch(r"(?:(?:tcp|tls|ucx|ws|wss)://)?[A-Za-z0-9_.\-\[\]:]+:\d{1,5}", address):
        raise SweepError(f"--dask {address}: not a scheduler address; expected [tcp://]HOST:PORT, "
                         f"e.g. tcp://scheduler:8786")
    scheme, _, rest = address.rpartition("://")
    if scheme in ("", "tcp"):   # a refused port answers at once; dask itself retries until its timeout
        import socket
        host, _, port = rest.rpartition(":")
        try:
            socket.create_connection((host.strip("[]"), int(port)), timeout=DASK_CONNECT_TIMEOUT_S).close()
        except OSError as exc:
            raise SweepError(f"--dask {address}: cannot reach a scheduler there "
                             f"({exc.strerror or type(exc).__name__})") from None
    try:
        from dask.distributed import Client
    except ImportError:
        raise SweepError("--dask needs dask.distributed, an optional dependency: "
                         "pip install 'nn-augmentation-bench[dask]'") from None
    try:
        return Client(address, timeout=f"{DASK_CONNECT_TIMEOUT_S}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise SweepError(f"--dask {address}: no dask scheduler answered within "
                         f"{DASK_CONNECT_TIMEOUT_S} s ({type(exc).__name__}: {exc})") from None


#: The allocator settings a Dask worker should start with, as a dask config's
#: ``distributed.nanny.pre-spawn-environ`` (docs/sweeps.md).  The nanny's own default sets
#: ``MALLOC_TRIM_THRESHOLD_`` alone, which turns off glibc's adaptive mmap threshold: every
#: NumPy temporary above 128 kB is then a fresh mmap, and a case's command, metrics and log
#: frame run several times slower than in a local worker.  With a 32 MB mmap threshold beside
#: a 128 MB trim threshold they run as locally.
DASK_WORKER_ENVIRON = {"MALLOC_TRIM_THRESHOLD_": 134217728, "MALLOC_MMAP_THRESHOLD_": 33554432}


def _allocator_environ() -> dict:
    return {name: os.environ.get(name) for name in DASK_WORKER_ENVIRON}


def allocation_note(client) -> str | None:
    """A warning when a worker of ``client``'s cluster runs with a trim threshold but no mmap
    threshold (the nanny's default, :data:`DASK_WORKER_ENVIRON`), else None."""
    try:
        environs = client.run(_allocator_environ)
    except Exception:   # noqa: BLE001 - a cluster that cannot be asked just is not checked
        return None
    slow = [w for w, env in environs.items()
            if env.get("MALLOC_TRIM_THRESHOLD_") is not None and env.get("MALLOC_MMAP_THRESHOLD_") is None]
    if not slow:
        return None
    return (f"note: {len(slow)} of {len(environs)} dask workers run with MALLOC_TRIM_THRESHOLD_ and no "
            f"MALLOC_MMAP_THRESHOLD_ (the nanny's default): their cases run slower than they would; "
            f"see 'Allocator settings' in docs/sweeps.md")


def warn_about_allocator(client) -> None:
    """Log :func:`allocation_note` (a warning, one line on stderr by default) if there is one."""
    note = allocation_note(client)
    if note:
        logging.getLogger(__name__).warning(note)


def _dask_slots(client) -> int:
    """Threads of the cluster's workers now (at least 1: workers may still be joining)."""
    return max(1, sum(client.nthreads().values()))


def _run_dask(specs: Iterable[CaseSpec], address: Any) -> Iterator[tuple[CaseSpec, dict]]:
    """A dask.distributed cluster: ``address`` is a scheduler address or a ``Client``.  At most
    :data:`CASES_IN_FLIGHT_PER_WORKER` tasks per worker thread are submitted at a time; a task
    whose worker dies is rerun by the scheduler on another."""
    from dask.distributed import Client
    from dask.distributed import as_completed as dask_as_completed
    own = not hasattr(address, "submit")
    client = Client(address) if own else address
    warn_about_allocator(client)
    specs = iter(specs)
    by_key: dict[str, tuple[Any, CaseSpec]] = {}     # submitted, not yet handed back
    finished = dask_as_completed()

    def submit_more() -> None:
        while len(by_key) < _dask_slots(client) * CASES_IN_FLIGHT_PER_WORKER:
            spec = next(specs, None)
            if spec is None:
                return
            future = client.submit(run_case, spec, key=f"bench-case-{spec.key}", pure=False)
            by_key[future.key] = (future, spec)
            finished.add(future)
    try:
        submit_more()
        for future in finished:
            spec = by_key.pop(future.key)[1]
            try:
                record = future.result()
            except Exception as exc:   # the worker died more often than the scheduler allows
                record = lost_record(spec, exc)
            yield spec, record
            submit_more()
    finally:
        client.cancel([f for f, _ in by_key.values() if not f.done()])
        if own:
            client.close()


def execute(specs: Iterable[CaseSpec], workers: int | None = None, dask: Any = None,
            count: int | None = None) -> Iterator[tuple[CaseSpec, dict]]:
    """Yield ``(spec, record)`` as cases finish; ``specs`` is read as workers are free.

    Parameters
    ----------
    specs : iterable of CaseSpec
    workers : int or None
        Local worker processes (None: all cores); 1 runs serially in this process.
    dask : str or dask.distributed.Client, optional
        A scheduler address (``tcp://host:8786``) or a client; overrides ``workers``.
    count : int, optional
        How many ``specs`` there are (``len(specs)`` if not given): no more workers are started.
    """
    count = len(specs) if count is None else count
    if not count:
        return iter(())
    if dask is not None:
        return _run_dask(specs, dask)
    workers = min(workers or os.cpu_count() or 1, count)
    return _run_serial(specs) if workers <= 1 else _run_processes(specs, workers)
