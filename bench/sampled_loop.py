"""A JSBSim plant and a linear controller in one compiled loop (no Python per step).

For a plant described by a :class:`bench.plants.sampled.SampledMap` whose C++
addresses check out (:mod:`bench.plants.jsbsim_native`), each step of
:func:`fly_sampled` is, in the order of the general loop of
:func:`bench.runner.run_closed_loop` (a test compares the two logs)::

    r = the properties at t_k                     # SGPropertyNode::getDoubleValue
    k > 0 and r outside the envelope: row k = [y, channels]; DEPARTED
    x = measure(r); u = controller_step(x, y_c[k], y_c_dot[k])
    row k = [y = C x, controller signals, channels(r)]
    u not finite: NON_FINITE_CONTROL;  last row: DONE
    write the actuated u_p; FGFDMExec::Run()      # hold the plant input to t_k+1

It runs in chunks of :data:`CHUNK_STEPS`, so that Ctrl-C is honoured between them.
"""

from __future__ import annotations

import numba
import numpy as np

from bench.compiled_loop import DEPARTED, DONE, NON_FINITE_CONTROL, RUNNING
from bench.plants.jsbsim_native import get_double, run, set_double
from bench.plants.sampled import (INSIDE, channels, envelope_violation, measure, outputs,
                                  plant_writes)
from controllers.augmented import all_finite, controller_step, plant_input

__all__ = ["fly_sampled", "CHUNK_STEPS"]

#: Steps flown per compiled call (Ctrl-C is seen between calls).
CHUNK_STEPS = 2000


@numba.njit(cache=True, inline="always")
def _plant_columns(raw, u_p, pm, play, x, row, c_y, c_ch, n_y):
    outputs(pm, play, x, row[c_y:c_y + n_y])
    channels(raw, u_p, pm, play, row[c_ch:])


@numba.njit(cache=True, inline="always")
def _row(ws, lay, lws, llay, slay, pm, play, raw, x, y_c_dot, data, cols, k):
    """Row ``k`` from the properties ``raw`` read at its time; returns ``(status, code)``."""
    c_cmd, c_y, c_sig, c_ch = cols[0], cols[1], cols[2], cols[3]
    n_y = c_y - c_cmd
    row = data[k]
    measure(raw, pm, play, x)
    if k > 0:
        code = envelope_violation(raw, pm, play)
        if code != INSIDE:           # the input held over the last step is still in ws
            _plant_columns(raw, plant_input(ws, lay), pm, play, x, row, c_y, c_ch, n_y)
            return DEPARTED, code
    controller_step(ws, lay, lws, llay, row[c_sig:c_ch], slay, x, row[c_cmd:c_y], y_c_dot[k])
    _plant_columns(raw, plant_input(ws, lay), pm, play, x, row, c_y, c_ch, n_y)
    if not all_finite(plant_input(ws, lay)):
        return NON_FINITE_CONTROL, 0
    if k == data.shape[0] - 1:
        return DONE, 0
    return RUNNING, 0


@numba.njit(cache=True)
def fly_sampled(ws, lay, lws, llay, slay, pm, play, raw, x, y_c_dot, data, cols, fdm, reads, writes,
                k_start, k_stop):
    """Fly rows ``k_start .. k_stop - 1``; returns ``(k, status, code)`` for the last row
    written (:data:`~bench.compiled_loop.RUNNING` when the chunk is done).

    ``ws, lay, lws, llay, slay``: the controller's workspace, the law's buffer and their
    layouts, and the signal layout
    (:class:`controllers.augmented.CompiledState`; the signals go straight into the log
    row).  ``pm, play``: the plant's :class:`~bench.plants.sampled.SampledMap` buffer and
    layout; ``raw`` and ``x`` its read and measurement arrays.  ``cols = (y_cmd, y,
    signals, channels)``: the first column of each group in ``data``, whose ``y_cmd``
    columns hold the command.  ``fdm``, ``reads``, ``writes``: C++ addresses
    (:class:`bench.plants.jsbsim_native.NativeHandles`).  ``code`` is the plant's
    departure code (:func:`bench.plants.sampled.envelope_violation`).
    """
    values = np.empty(writes.size)
    for k in range(k_start, k_stop):
        for i in range(reads.size):
            raw[i] = get_double(reads[i])
        status, code = _row(ws, lay, lws, llay, slay, pm, play, raw, x, y_c_dot, data, cols, k)
        if status != RUNNING:
            return k, status, code
        plant_writes(pm, play, plant_input(ws, lay), values)
        for i in range(writes.size):
            set_double(writes[i], values[i])
        run(fdm)
    return k_stop - 1, RUNNING, 0
