"""Events at step k: Python actions every flight loop runs at the same point of a run.

Something that *happens* during a flight (a gust starts, a surface sticks, the centre of
gravity moves) is an :class:`Event`: a step index ``k`` and an action without arguments.
Every loop of :func:`bench.sim.runner.run_closed_loop` runs the actions due at step ``k`` at
the same point::

    the plant is at t_k (after reset for k = 0, after the step t_(k-1) -> t_k otherwise)
    run the events of step k                    # <- here
    row k: read the plant, controller step, write the row
    step t_k -> t_(k+1)

The general loop runs them at the top of its iteration ``k``; the compiled loops end a
compiled chunk at step ``k`` (:func:`chunk_bounds`), run them in Python and go on.  An
action may change what the plant *does* from t_k on (a JSBSim property, a float in a
buffer the compiled loop reads), never what row ``k`` reads of the plant's state: the
plant state at t_k was reached before the event.  What the measurement does from a step
on (a sensor bias step, a stuck sensor) is data read at every step instead
(:mod:`bench.sim.loop_uncertainty`), so it needs no event.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterator, Sequence

__all__ = ["Event", "EventQueue", "chunk_bounds"]


@dataclass(frozen=True)
class Event:
    """An action run when a flight reaches step ``step`` (see the module docstring).

    Attributes
    ----------
    step : int
        The step index k >= 0 (row k of the log, time k dt_s).
    action : callable
        Run with no argument, once, before row ``step`` is computed.
    name : str
        What happens (for summaries and error messages).
    """

    step: int
    action: Callable[[], None]
    name: str = ""


class EventQueue:
    """The events of one run in step order; :meth:`run_due` runs those of a step once."""

    def __init__(self, events: Sequence[Event]):
        if any(e.step < 0 for e in events):
            raise ValueError("an event step must be >= 0")
        self._events = sorted(events, key=lambda e: e.step)     # stable: equal steps keep order
        self._i = 0

    @property
    def next_step(self) -> int:
        """The step of the next event not yet run (-1 when none is left)."""
        return self._events[self._i].step if self._i < len(self._events) else -1

    def steps(self) -> list[int]:
        """The distinct steps of the events not yet run, ascending."""
        return sorted({e.step for e in self._events[self._i:]})

    def run_due(self, k: int) -> None:
        """Run, in order, every event of step ``k`` (and any earlier one not yet run)."""
        while self._i < len(self._events) and self._events[self._i].step <= k:
            event = self._events[self._i]
            self._i += 1
            event.action()


def chunk_bounds(n_rows: int, chunk_steps: int, queue: EventQueue) -> Iterator[tuple[int, int]]:
    """The ``(start, stop)`` row ranges of a compiled loop's chunks, at most ``chunk_steps``
    long and split at every event step; the events of step ``start`` are run just before a
    chunk is yielded.

    Parameters
    ----------
    n_rows : int
        Rows of the run (steps 0 .. n_rows - 1).
    chunk_steps : int
        Longest chunk.
    queue : EventQueue
    """
    start = 0
    while start < n_rows:
        queue.run_due(start)
        nxt = queue.next_step
        stop = min(start + chunk_steps, n_rows)
        if start < nxt < stop:
            stop = nxt
        yield start, stop
        start = stop
