"""Where a sweep's cases run: serially in-process, on local worker processes
(:mod:`bench.workers`), or on a dask.distributed cluster; one iterator of finished records."""

from __future__ import annotations

import os
from concurrent.futures import as_completed
from typing import Any, Iterator


from bench.workers import worker_pool
from bench.errors import SweepError
from bench.sweep.schema import DASK_CONNECT_TIMEOUT_S
from bench.sweep.cases import CaseSpec, lost_record, run_case


# -------------------------------------------------------------------- execution
def _run_serial(specs: list[CaseSpec]) -> Iterator[tuple[CaseSpec, dict]]:
    for spec in specs:
        yield spec, run_case(spec)


def _run_processes(specs: list[CaseSpec], workers: int) -> Iterator[tuple[CaseSpec, dict]]:
    """Local worker processes (:mod:`bench.workers`)."""
    with worker_pool(workers) as pool:
        futures = {pool.submit(run_case, spec): spec for spec in specs}
        for future in as_completed(futures):
            spec = futures[future]
            try:
                yield spec, future.result()
            except Exception as exc:   # worker died (BrokenProcessPool) or the spec did not pickle
                yield spec, lost_record(spec, exc)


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


def _run_dask(specs: list[CaseSpec], address: Any) -> Iterator[tuple[CaseSpec, dict]]:
    """A dask.distributed cluster: ``address`` is a scheduler address or a ``Client``."""
    from dask.distributed import Client
    from dask.distributed import as_completed as dask_as_completed
    own = not hasattr(address, "submit")
    client = Client(address) if own else address
    futures = {}
    try:
        for spec in specs:
            future = client.submit(run_case, spec, key=f"bench-case-{spec.key}", pure=False)
            futures[future.key] = (future, spec)
        for future in dask_as_completed([f for f, _ in futures.values()]):
            spec = futures[future.key][1]
            try:
                yield spec, future.result()
            except Exception as exc:   # the worker died more often than the scheduler allows
                yield spec, lost_record(spec, exc)
    finally:
        client.cancel([f for f, _ in futures.values() if not f.done()])
        if own:
            client.close()


def execute(specs: list[CaseSpec], workers: int | None = None,
            dask: Any = None) -> Iterator[tuple[CaseSpec, dict]]:
    """Yield ``(spec, record)`` as cases finish.

    Parameters
    ----------
    workers : int or None
        Local worker processes (None: all cores); 1 runs serially in this process.
    dask : str or dask.distributed.Client, optional
        A scheduler address (``tcp://host:8786``) or a client; overrides ``workers``.
    """
    if not specs:
        return iter(())
    if dask is not None:
        return _run_dask(specs, dask)
    workers = min(workers or os.cpu_count() or 1, len(specs))
    return _run_serial(specs) if workers <= 1 else _run_processes(specs, workers)
