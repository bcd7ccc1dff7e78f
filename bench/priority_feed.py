"""Jobs handed to a worker pool a few at a time, the most urgent first.

A :class:`concurrent.futures.ProcessPoolExecutor` runs jobs in the order they were
submitted, so a job that becomes ready late (``bench reproduce``: the comparison of two
runs, once both have flown) waits behind every job submitted before it, however short
those are.  A :class:`PriorityFeed` keeps the jobs itself and submits them to the pool
only as workers free up, ``in_flight`` at a time (one more than the workers, so that a
worker that finishes starts its next job at once): lowest ``priority`` first, and in the
order they were given among equals.

Its futures are ordinary :class:`concurrent.futures.Future` objects: a job's result or
exception as the pool returned it; a job the pool could not take (shut down, or broken
by a dead worker) fails with the pool's error.
"""

from __future__ import annotations

import functools
import heapq
import itertools
import threading
from concurrent.futures import CancelledError, Future
from typing import Any, Callable


class PriorityFeed:
    """Feed jobs to ``submit`` (a pool's ``submit``), at most ``in_flight`` at once.

    Parameters
    ----------
    submit : ``submit(fn, *args) -> Future``, e.g. :meth:`ProcessPoolExecutor.submit`
    in_flight : jobs handed to the pool and not finished, at most (>= 1)
    """

    def __init__(self, submit: Callable[..., Future], in_flight: int):
        self._submit = submit
        self._in_flight = max(1, int(in_flight))
        self._lock = threading.Lock()
        self._waiting: list[tuple[int, int, Future, Callable, tuple]] = []   # a heap
        self._order = itertools.count()
        self._running = 0

    def submit(self, priority: int, fn: Callable, *args: Any) -> Future:
        """Queue ``fn(*args)``; jobs of lower ``priority`` go to the pool first."""
        future: Future = Future()
        with self._lock:
            heapq.heappush(self._waiting, (priority, next(self._order), future, fn, args))
        self._feed()
        return future

    def _feed(self) -> None:
        """Hand waiting jobs to the pool while fewer than ``in_flight`` are there."""
        while True:
            with self._lock:
                if self._running >= self._in_flight or not self._waiting:
                    return
                _, _, future, fn, args = heapq.heappop(self._waiting)
                self._running += 1
            if not future.set_running_or_notify_cancel():     # cancelled while it waited
                self._one_finished()
                continue
            try:
                job = self._submit(fn, *args)
            except Exception as exc:     # noqa: BLE001 - the pool is shut down or broken
                future.set_exception(exc)
                self._one_finished()
                continue
            job.add_done_callback(functools.partial(self._finished, future))

    def _one_finished(self) -> None:
        with self._lock:
            self._running -= 1

    def _finished(self, future: Future, job: Future) -> None:
        """``job`` is done: its outcome is ``future``'s, and the next job goes to the pool."""
        self._one_finished()
        if job.cancelled():
            future.set_exception(CancelledError())
        elif job.exception() is not None:
            future.set_exception(job.exception())
        else:
            future.set_result(job.result())
        self._feed()
