"""Loaded JSBSim models kept across the cases a process flies (a sweep's worker, or the serial
sweep), handed back in the state of a fresh load.

Loading the flying wing (``FGFDMExec`` + ``load_model``: XML parsing, tables, the FCS) costs
about as much as a trim.  A model kept from the previous case would carry that flight into the
next one: the FCS and actuator states, the atmosphere (turbulence on, the wind filters), a
failure's leftovers (the actuator bypassed, the fuel tanks moved aft), the trim's ``ic/*``.
So a kept model is *restored* before it is lent again:

1. right after its load, the value of every read-write property (JSBSim's property catalog,
   ``(RW)``) is recorded;
2. before it is lent again, every read-write property whose value is not the recorded one (to
   the bit) is written back, in catalog order;
3. then ``reset_to_initial_conditions(2)``: JSBSim re-initialises every model (the FCS
   components' past states, FGWinds' turbulence filters, propagation), without running the
   initial condition (the plant's trim runs it).

What the plant and the uncertainty wrapper write (actuator settings, aero scale, turbulence,
gust, the elevon command, the failures' properties) are among those properties.  The evidence
that this gives the fresh model's flight is ``tests/test_sweep_reuse.py``: per-step logs and the
sweep table equal to the bit, kept against fresh, on draws of the Monte Carlo's kind and with
failures, in both orders (a departing or failed case followed by a nominal one and back).

Not restorable: a model that was *linearised* (``bench.sim.linearize``: trims and perturbed
flights).  It keeps state JSBSim does not expose, and the next case's log on it differs in the
last bits (rms tracking error ~1e-10 relative, on the Monte Carlo's draws and at other flight
conditions alike); :func:`bench.sim.linearize.linearize_at` therefore loads its own models
(:func:`not_lending`), which are never kept.

Each thread lends its own (a Dask worker may run cases in several threads): a model is in one
case's hands at a time.  Models are lent only within :func:`lending` (which :func:`bench.studies.sweep.cases.run_case` opens for
each case) and while reuse is on (:func:`controllers.design_memo.reuse`; ``reuse(False)`` loads
every model afresh).  Everything lent in a case comes back when the case ends; elsewhere (a
``bench run``) every plant loads its own model as before.
"""

from __future__ import annotations

import threading
from contextlib import contextmanager
from typing import Any, Callable, Hashable, Iterator

from controllers import design_memo

#: Free models per key ((model, dt_s, root directory)), each with its read-write snapshot.
#: Shared by the threads of a process (a Dask worker with several threads); each thread lends
#: its own (:data:`_state`), and a model is in one thread's hands at a time.
_free: dict[Hashable, list[tuple[Any, dict[str, float]]]] = {}
_lock = threading.Lock()
_state = threading.local()                    # .lent: list of (key, fdm, snapshot) within lending()
stats = {"loaded": 0, "reused": 0}


def _lent():
    return getattr(_state, "lent", None)


def _read_write_names(fdm) -> list[str]:
    return [line[:-5] for line in fdm.query_property_catalog("").split("\n") if line.endswith(" (RW)")]


def snapshot(fdm) -> dict[str, float]:
    """The value of every read-write property of ``fdm``."""
    return {name: fdm[name] for name in _read_write_names(fdm)}


def restore(fdm, values: dict[str, float]) -> None:
    """Write back every read-write property not at its value in ``values`` (a NaN equals a
    NaN), then re-initialise JSBSim's models without running the initial condition."""
    for name, value in values.items():
        now = fdm[name]
        if not (now == value or (now != now and value != value)):
            fdm[name] = value
    fdm.reset_to_initial_conditions(2)


def load(key: Hashable, loader: Callable[[], Any]):
    """A model for ``key``: a kept one restored to its state after load, or ``loader()``.

    Outside :func:`lending`, or with reuse off, it is ``loader()`` and is not kept."""
    lent = _lent()
    if lent is None or not design_memo.enabled():
        return loader()
    with _lock:
        free = _free.get(key)
        taken = free.pop() if free else None
    if taken is not None:
        fdm, values = taken
        restore(fdm, values)
        stats["reused"] += 1
    else:
        fdm = loader()
        values = snapshot(fdm)
        stats["loaded"] += 1
    lent.append((key, fdm, values))
    return fdm


@contextmanager
def lending() -> Iterator[None]:
    """Within the block, :func:`load` lends kept models; they are kept again when it ends
    (however it ends: :func:`restore` puts a model back whatever its flight did)."""
    if _lent() is not None:             # nested: the outer block takes them back
        yield
        return
    _state.lent = []
    try:
        yield
    finally:
        lent, _state.lent = _state.lent, None
        with _lock:
            for key, fdm, values in lent:
                _free.setdefault(key, []).append((fdm, values))


def spoil(fdm) -> None:
    """Never keep ``fdm`` (lent to this thread's case): it is about to be linearised."""
    lent = _lent()
    if lent is not None:
        lent[:] = [entry for entry in lent if entry[1] is not fdm]


@contextmanager
def not_lending() -> Iterator[None]:
    """Within the block, :func:`load` loads afresh and keeps nothing (a linearisation: it
    leaves state in the model that JSBSim does not expose and a restore cannot reach)."""
    lent, _state.lent = _lent(), None
    try:
        yield
    finally:
        _state.lent = lent


def clear() -> None:
    """Drop every kept model."""
    with _lock:
        _free.clear()
