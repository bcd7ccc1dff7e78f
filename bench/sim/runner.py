"""The closed-loop runner: plant + controller + command -> plain-data time history.

The run returns a :class:`RunResult` (column names, a 2-D float array, the
departure if any); it never writes files or imports plotting code.  Each row
holds the values at ``time_s``: the command, the controller's signals for the
step starting then, and the plant channels at that time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from bench.sim.compiled_loop import (CHUNK_STEPS, DEPARTED, NON_FINITE_CONTROL, RUNNING,
                                 compiles_whole_loop, fly_polynomial)
from bench.sim.loop_events import EventQueue, chunk_bounds
from bench.sim.loop_uncertainty import LoopBlock
from bench.sim.plant import Plant
from bench.sim.sampled_loop import CHUNK_STEPS as SAMPLED_CHUNK_STEPS, fly_sampled
from controllers.augmented import AugmentedLinearController
from controllers.interface import Controller, vector_names


@dataclass
class RunResult:
    """A closed-loop time history and how the run ended.

    Attributes
    ----------
    columns : tuple of str
        ``time_s, y_cmd.., y.., y_model.., u_nominal.., u_adaptive.., u_robust.., u..``,
        the controller's own signals (the adaptive law's first), then the plant channels.
    data : ndarray, shape (n_rows, len(columns))
    departed : bool
    departure_time_s : float or None
    departure_reason : str or None
    interrupted : bool
        True when the run was stopped by the user (KeyboardInterrupt); ``data`` holds the
        rows flown and written whole before it (the row being written is dropped; no row
        when the stop came before the first was complete).
    wall_time_s : float
        Wall time of the flight loop (after reset), s.
    cpu_time_s : float
        This process's CPU time over the same loop, s (what a loaded machine inflates least).
    """

    columns: tuple[str, ...]
    data: np.ndarray
    departed: bool = False
    departure_time_s: float | None = None
    departure_reason: str | None = None
    interrupted: bool = False
    wall_time_s: float = 0.0
    cpu_time_s: float = 0.0
    info: dict = field(default_factory=dict)

    def column(self, name: str) -> np.ndarray:
        return self.data[:, self.columns.index(name)]


def log_columns(plant: Plant, controller: Controller) -> tuple[str, ...]:
    """Log column order shared by every plant and controller::

        time_s, y_cmd.., y.., <controller signals>, <plant channels>

    (``y_cmd`` and ``y`` one column per controlled output; the controller's
    signals start with :data:`controllers.interface.STANDARD_SIGNALS`)."""
    k = plant.n_outputs
    return (("time_s",) + vector_names("y_cmd", k) + vector_names("y", k)
            + tuple(controller.signal_names) + tuple(plant.channel_names))


def run_closed_loop(plant: Plant, controller: Controller, command, duration_s: float,
                    compiled: bool = True) -> RunResult:
    """Fly ``controller`` on ``plant`` for ``duration_s`` at the plant's step.

    ``command.sample(t)`` gives ``(y_c, y_c_dot)`` of shape (n_steps, k).  Stops early,
    keeping the history flown so far, when the plant reports a departure or a
    non-finite control appears, or on KeyboardInterrupt.  A polynomial plant
    (:mod:`bench.sim.compiled_loop`) or a sampled JSBSim plant (:mod:`bench.sim.sampled_loop`)
    with a linear controller is flown inside one compiled loop unless ``compiled`` is
    False; every loop writes the same log.

    Every loop ends a run the same way (tests/test_compiled_loop.py and
    tests/test_sampled_loop.py compare them, departures included):

    * a non-finite control ends it at the row that computed it (row ``k`` complete);
    * a departure is checked on the state each step reaches (never on the initial one)
      by the plant's check: :meth:`Plant.departure` in the general loop, the compiled
      function behind it in the compiled loops (``departure_code`` of a polynomial
      plant, ``envelope_violation`` of a sampled map, which the flying wing's
      ``departure`` calls and a mapped aircraft's mirrors), the code named by
      ``plant.departure_reason``; it ends the run at row ``k + 1``, which holds the
      outputs and channels but no controller signals (none were computed there);
    * the plant's events (:meth:`Plant.events`, :mod:`bench.sim.loop_events`) of step ``k``
      run before row ``k`` is computed;
    * an :class:`~bench.sim.uncertainty.UncertainPlant` around a plant a compiled loop flies is
      flown by that loop, its uncertainty as data (:mod:`bench.sim.loop_uncertainty`).

    The three loops stay three: the general one flies any plant and controller through
    Python, and each compiled one is a numba function specialised to one plant family's
    data (polynomial terms and RK4; a JSBSim property map read and written through C++
    entry points).  One compiled loop for both would need the plant handed to numba as
    one compiled interface (a structref or first-class functions) and both kernels
    rewritten around it, with benchmarks/step_cost.py showing no cost per step.
    """
    dt = plant.dt_s
    n = int(round(duration_s / dt)) + 1
    t = np.arange(n) * dt
    y_c, y_c_dot = command.sample(t)
    y_c, y_c_dot = np.ascontiguousarray(y_c), np.ascontiguousarray(y_c_dot)
    k_out = plant.n_outputs
    n_sig = len(controller.signal_names)
    n_ch = len(plant.channel_names)
    data = np.full((n, 1 + 2 * k_out + n_sig + n_ch), np.nan)
    data[:, 0] = t
    data[:, 1:1 + k_out] = y_c
    layout = _Layout(out=slice(1 + k_out, 1 + 2 * k_out),
                     sig=slice(1 + 2 * k_out, 1 + 2 * k_out + n_sig),
                     ch=slice(1 + 2 * k_out + n_sig, data.shape[1]))
    result = RunResult(log_columns(plant, controller), data)
    x = plant.reset()
    controller.reset(x, y_c[0])
    queue = EventQueue(plant.events(n))
    fly = _loop_for(plant, controller, n) if compiled else _fly_python
    wall0, cpu0 = time.perf_counter(), time.process_time()
    k = 0
    try:
        k = fly(plant, controller, x, y_c, y_c_dot, data, layout, result, queue)
    except _Interrupted as stop:
        k = stop.k                # the last row written whole, -1 for none
        result.interrupted = True
    result.wall_time_s = time.perf_counter() - wall0
    result.cpu_time_s = time.process_time() - cpu0
    result.data = data[:k + 1]
    return result


def _loop_for(plant: Plant, controller: Controller, n_rows: int):
    """The fastest loop that flies this pair: one compiled loop for a polynomial plant or a
    sampled JSBSim plant whose C++ entry points check out (either seen through an
    uncertainty wrapper whose data the compiled loops carry), with the bench's linear
    controllers; the general Python loop otherwise."""
    if compiles_whole_loop(plant, controller):
        block = _loop_block(plant, n_rows, native=False)
        if block is not None:
            return partial(_fly_compiled, block=block)
    smap = plant.sampled_map() if isinstance(controller, AugmentedLinearController) else None
    native = smap.native() if smap is not None else None
    block = _loop_block(plant, n_rows, native=True) if native is not None else None
    return partial(_fly_sampled, native=native, block=block) if block is not None else _fly_python


def _loop_block(plant: Plant, n_rows: int, native: bool) -> LoopBlock | None:
    """The uncertainty data of a compiled flight (neutral for a plant without any), or None
    when the compiled loops cannot carry it."""
    loop_block = getattr(plant, "loop_block", None)
    if loop_block is None:
        return LoopBlock(plant.n_states, plant.n_controls)
    return loop_block(n_rows, native)


@dataclass(frozen=True)
class _Layout:
    """Column slices of the working log: outputs y, controller signals, plant channels."""

    out: slice
    sig: slice
    ch: slice


class _Interrupted(Exception):
    """KeyboardInterrupt during a run, carrying the last row written whole (-1: none)."""

    def __init__(self, k: int):
        self.k = k


def _fly_python(plant, controller, x, y_c, y_c_dot, data, layout, result, queue) -> int:
    """The general loop: one controller call and one plant step per row."""
    n = data.shape[0]
    t = data[:, 0]
    out, sig, ch = layout.out, layout.sig, layout.ch
    update = controller.update_logged
    next_event = queue.next_step
    k = 0
    try:
        for k, (y_row, ch_row) in enumerate(_row_views(data, out, ch)):
            if k == next_event:
                queue.run_due(k)
                next_event = queue.next_step
            u, finite = update(x, y_c, y_c_dot, k, data, sig)
            y_row[:] = plant.output()
            plant.write_channels(ch_row, u)
            if not finite:
                _depart(result, t[k], "non-finite control")
                return k
            if k == n - 1:
                return k
            x = plant.step(u)
            reason = plant.departure()
            if reason is not None:
                _depart(result, t[k + 1], reason)
                data[k + 1, out] = plant.output()
                plant.write_channels(data[k + 1, ch], u)
                return k + 1
    except KeyboardInterrupt:
        raise _Interrupted(k - 1) from None      # row k may be half-written
    return k


#: Log rows whose views are made at a time by :func:`_row_views`.
ROW_VIEW_CHUNK = 4096


def _row_views(data, out: slice, ch: slice):
    """The (outputs, channels) views of each log row, made a block of rows at a time: no
    slicing on the per-step path, and no view object per row of a long run held at once."""
    for start in range(0, len(data), ROW_VIEW_CHUNK):
        yield from [(row[out], row[ch]) for row in data[start:start + ROW_VIEW_CHUNK]]


def _fly_compiled(plant, controller, x, y_c, y_c_dot, data, layout, result, queue, block) -> int:
    """The polynomial plant and the linear controller in one compiled loop, in chunks."""
    poly = getattr(plant, "inner", plant)
    st = controller.compiled_state()
    x0, E, F, H, C, bound, work, phi, meas = poly.compiled_arrays()
    x = x0.copy()
    n = data.shape[0]
    k = -1                 # the last row of the last chunk returned: written whole
    try:
        for start, stop in chunk_bounds(n, CHUNK_STEPS, queue):
            k, status, code = fly_polynomial(st.ws, st.lay, st.lws, st.llay, st.sig, st.slay,
                                             x, meas, y_c, y_c_dot, plant.dt_s, E, F, H, C, bound, work, phi, data,
                                             layout.out.start, layout.sig.start, layout.ch.start,
                                             block.buffer, block.table, block.noise, start, stop)
            if _chunk_ended(plant, result, data[k, 0], status, code):
                break
    except KeyboardInterrupt:
        raise _Interrupted(k) from None
    poly.x[:] = x                          # the plant ends where the loop left it
    return k


def _fly_sampled(plant, controller, x, y_c, y_c_dot, data, layout, result, queue, native, block) -> int:
    """A sampled JSBSim plant (:mod:`bench.sim.plants.sampled`) and a linear controller in one
    compiled loop (:mod:`bench.sim.sampled_loop`), in chunks."""
    smap = plant.sampled_map()
    st = controller.compiled_state()
    c_extra = layout.ch.stop - block.n_extra
    cols = np.array([1, layout.out.start, layout.sig.start, layout.ch.start, c_extra], dtype=np.int64)
    n = data.shape[0]
    k = -1                 # the last row of the last chunk returned: written whole
    try:
        for start, stop in chunk_bounds(n, SAMPLED_CHUNK_STEPS, queue):
            k, status, code = fly_sampled(st.ws, st.lay, st.lws, st.llay, st.slay, smap.buffer,
                                          smap.layout.table, smap.raw, smap.x, y_c_dot, data, cols, native.fdm,
                                          native.reads, native.writes, block.buffer, block.table,
                                          block.noise, block.extra_reads, start, stop)
            if _chunk_ended(plant, result, data[k, 0], status, code):
                break
    except KeyboardInterrupt:
        raise _Interrupted(k) from None
    return k


def _chunk_ended(plant, result: RunResult, t_s: float, status: int, code: int) -> bool:
    """Whether a compiled chunk ended the run; a departure or a non-finite control is
    recorded as the general loop records it."""
    if status == NON_FINITE_CONTROL:
        _depart(result, t_s, "non-finite control")
    elif status == DEPARTED:
        _depart(result, t_s, plant.departure_reason(code))
    return status != RUNNING


def _depart(result: RunResult, t_s: float, reason: str) -> None:
    result.departed = True
    result.departure_time_s = float(t_s)
    result.departure_reason = reason
