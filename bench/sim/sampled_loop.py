"""A JSBSim plant and a linear controller in one compiled loop (no Python per step).

For a plant described by a :class:`bench.sim.plants.sampled.SampledMap` whose C++
addresses check out (:mod:`bench.sim.plants.jsbsim_native`), each step of
:func:`fly_sampled` is, in the order of the general loop of
:func:`bench.sim.runner.run_closed_loop` (a test compares the two logs)::

    r = the properties at t_k                     # SGPropertyNode::getDoubleValue
    x = measure(r); x_seen = seen(x, k)           # bench.sim.loop_uncertainty
    k > 0 and r outside the envelope: row k = [y, channels]; DEPARTED
    u = controller_step(x_seen, y_c[k], y_c_dot[k]); u_held = held(u)
    row k = [y = C x, controller signals, channels(r, u_held), uncertainty channels]
    u not finite: NON_FINITE_CONTROL;  last row: DONE
    push(u); write the actuated u_held; FGFDMExec::Run()   # hold the input to t_k+1

With neutral uncertainty (a :class:`bench.sim.loop_uncertainty.LoopBlock` without keys)
``x_seen = x`` and ``u_held = u``.  It runs in chunks of at most :data:`CHUNK_STEPS`,
ended at every event step (:mod:`bench.sim.loop_events`): Ctrl-C is honoured and the
events are run between them.
"""

from __future__ import annotations

import numba
import numpy as np

from bench.sim.compiled_loop import DEPARTED, DONE, NON_FINITE_CONTROL, RUNNING
from bench.sim.loop_uncertainty import extra_channels, held, push, seen
from bench.sim.plants.jsbsim_native import get_double, run, set_double
from bench.sim.plants.sampled import (INSIDE, channels, envelope_violation, measure, outputs,
                                  plant_writes)
from controllers.augmented import all_finite, controller_step, plant_input

__all__ = ["fly_sampled", "CHUNK_STEPS"]

#: Steps flown per compiled call (Ctrl-C is seen between calls).
CHUNK_STEPS = 2000


@numba.njit(cache=True, inline="always")
def _plant_columns(raw, u_held, pm, play, x, xm, ub, ulay, wind, row, cols, k):
    """Row ``k``'s outputs, plant channels (for the input ``u_held``) and uncertainty channels."""
    c_cmd, c_y, c_ch, c_extra = cols[0], cols[1], cols[3], cols[4]
    outputs(pm, play, x, row[c_y:c_y + (c_y - c_cmd)])
    channels(raw, u_held, pm, play, row[c_ch:c_extra])
    extra_channels(ub, ulay, u_held, xm, wind, k, row[c_extra:])


@numba.njit(cache=True, inline="always")
def _row(ws, lay, lws, llay, slay, pm, play, raw, x, xm, u_held, ub, ulay, noise, wind, y_c_dot, data,
         cols, k):
    """Row ``k`` from the properties ``raw`` read at its time; returns ``(status, code)``."""
    c_cmd, c_y, c_sig, c_ch = cols[0], cols[1], cols[2], cols[3]
    row = data[k]
    measure(raw, pm, play, x)
    seen(ub, ulay, noise, x, k, xm)
    if k > 0:
        code = envelope_violation(raw, pm, play)
        if code != INSIDE:           # the command held over the last step is still in ws
            held(ub, ulay, plant_input(ws, lay), u_held)
            _plant_columns(raw, u_held, pm, play, x, xm, ub, ulay, wind, row, cols, k)
            return DEPARTED, code
    controller_step(ws, lay, lws, llay, row[c_sig:c_ch], slay, xm, row[c_cmd:c_y], y_c_dot[k])
    held(ub, ulay, plant_input(ws, lay), u_held)
    _plant_columns(raw, u_held, pm, play, x, xm, ub, ulay, wind, row, cols, k)
    if not all_finite(plant_input(ws, lay)):
        return NON_FINITE_CONTROL, 0
    if k == data.shape[0] - 1:
        return DONE, 0
    return RUNNING, 0


@numba.njit(cache=True)
def fly_sampled(ws, lay, lws, llay, slay, pm, play, raw, x, y_c_dot, data, cols, fdm, reads, writes,
                ub, ulay, noise, extra_reads, k_start, k_stop):
    """Fly rows ``k_start .. k_stop - 1``; returns ``(k, status, code)`` for the last row
    written (:data:`~bench.sim.compiled_loop.RUNNING` when the chunk is done).

    ``ws, lay, lws, llay, slay``: the controller's workspace, the law's buffer and their
    layouts, and the signal layout
    (:class:`controllers.augmented.CompiledState`; the signals go straight into the log
    row).  ``pm, play``: the plant's :class:`~bench.sim.plants.sampled.SampledMap` buffer and
    layout; ``raw`` and ``x`` its read and measurement arrays.  ``cols = (y_cmd, y,
    signals, channels, uncertainty channels)``: the first column of each group in
    ``data``, whose ``y_cmd`` columns hold the command.  ``fdm``, ``reads``, ``writes``:
    C++ addresses (:class:`bench.sim.plants.jsbsim_native.NativeHandles`).  ``ub, ulay,
    noise, extra_reads``: the uncertainty (:class:`bench.sim.loop_uncertainty.LoopBlock`;
    ``extra_reads[0]``, when there is one, is the logged wind).  ``code`` is the plant's
    departure code (:func:`bench.sim.plants.sampled.envelope_violation`).
    """
    values = np.empty(writes.size)
    xm = np.empty(x.size)
    u_held = np.empty(writes.size)
    wind = 0.0
    for k in range(k_start, k_stop):
        for i in range(reads.size):
            raw[i] = get_double(reads[i])
        if extra_reads.size:
            wind = get_double(extra_reads[0])
        status, code = _row(ws, lay, lws, llay, slay, pm, play, raw, x, xm, u_held, ub, ulay, noise, wind,
                            y_c_dot, data, cols, k)
        if status != RUNNING:
            return k, status, code
        push(ub, ulay, plant_input(ws, lay))
        plant_writes(pm, play, u_held, values)
        for i in range(writes.size):
            set_double(writes[i], values[i])
        run(fdm)
    return k_stop - 1, RUNNING, 0
