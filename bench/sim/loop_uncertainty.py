"""Uncertainty as data for the compiled loops: what the controller sees, what the plant receives.

:class:`bench.sim.uncertainty.UncertainPlant` is the reference (plain numpy, one call per
step, the general loop).  The compiled loops (:mod:`bench.sim.sampled_loop`,
:mod:`bench.sim.compiled_loop`) compute the same numbers from one float buffer (fields
:class:`U`) and one pre-drawn noise table, with these kernels, per row ``k``::

    x_seen = seen(x_true, k)        # ((x + bias) + noise[k] (+ bias step)), stuck entries held
    u_held = held(u)                # (the command n_delay steps before, or u) * gain
    row k  = [..., plant channels(u_held), extra channels]
    push(u)                          # into the delay ring
    the plant steps with u_held

Units: the controller's (measurement entries, plant inputs).  The sensor failures
(a bias step, a stuck entry from a step on) are data here, read at every row; a gain
change is a write into ``gain`` by an event (:mod:`bench.sim.loop_events`).

The noise table holds ``noise_std * z_k`` for row ``k``, where ``z_k`` is the ``k``-th
``standard_normal(n)`` draw of the generator the reference seeds at reset (it draws
once at reset and once a step: the same numbers in the same order).
"""

from __future__ import annotations

from enum import auto

import numba
import numpy as np

from controllers.workspace import FieldEnum, Layout, matrix, vector

__all__ = ["U", "LoopBlock", "seen", "held", "push", "extra_channels"]

#: A step index that is never reached (``bias_from``, ``stuck_from`` of an entry without one).
NEVER = np.inf


class U(FieldEnum):
    """Fields of the uncertainty buffer (shapes: n measurement entries, m plant inputs)."""

    n_delay = auto()      # () transport delay, whole steps
    measured = auto()     # () 1: the controller sees x through the sensor model, 0: x itself
    noisy = auto()        # () 1: add the noise table's row k
    log_applied = auto()  # () 1: log u_applied (m columns)
    log_wind = auto()     # () 1: log wind_down_fps (one column, read through extra reads)
    log_failures = auto()  # () 1: log failures_active (how many failures have started)
    head = auto()         # () oldest entry of the ring
    bias = auto()         # (n,) constant sensor bias
    bias_step = auto()    # (n,) sensor bias added from step bias_from on
    bias_from = auto()    # (n,) step index (inf: never)
    stuck_from = auto()   # (n,) the entry holds its value seen at this step from then on (inf: never)
    stuck_value = auto()  # (n,) that value (written at step stuck_from)
    gain = auto()         # (m,) gain at the plant input
    hold = auto()         # (m,) 1: the plant receives hold_value instead (a failed surface)
    hold_value = auto()   # (m,)
    failure_steps = auto()  # (n_failures,) start steps, for the failures_active channel
    ring = auto()         # (max(n_delay, 1), m) the last n_delay commands, oldest at head


class LoopBlock:
    """The buffer, its layout table and the noise table of one run.

    Parameters
    ----------
    n, m : int
        Measurement entries and plant inputs.
    n_delay : int
        Transport delay in steps.
    noise : ndarray, shape (n_rows, n), or None
        ``noise_std * z_k`` per row; None for no noise.
    measured, log_applied, log_wind : bool
        See :class:`U`.
    bias, gain : array-like, shapes (n,) and (m,)
    extra_reads : ndarray of int64
        C++ addresses of properties read for the extra channels (the wind), or empty.
    failure_steps : array-like, shape (n_failures,)
        Start steps of the failures (logged as ``failures_active`` when there are any).
    """

    def __init__(self, n: int, m: int, n_delay: int = 0, noise: np.ndarray | None = None,
                 measured: bool = False, log_applied: bool = False, log_wind: bool = False,
                 bias=None, gain=None, extra_reads: np.ndarray | None = None, failure_steps=()):
        shapes = {f: () for f in (U.n_delay, U.measured, U.noisy, U.log_applied, U.log_wind,
                                  U.log_failures, U.head)}
        shapes.update({f: (n,) for f in (U.bias, U.bias_step, U.bias_from, U.stuck_from, U.stuck_value)})
        shapes.update({f: (m,) for f in (U.gain, U.hold, U.hold_value)})
        shapes.update({U.failure_steps: (len(failure_steps),), U.ring: (max(n_delay, 1), m)})
        self.layout = Layout(U, shapes)
        self.buffer = self.layout.new_buffer()
        v = self.view
        v(U.n_delay)[...] = n_delay
        v(U.measured)[...] = float(measured)
        v(U.noisy)[...] = float(noise is not None)
        v(U.log_applied)[...] = float(log_applied)
        v(U.log_wind)[...] = float(log_wind)
        v(U.bias)[:] = 0.0 if bias is None else bias
        v(U.bias_from)[:] = NEVER
        v(U.stuck_from)[:] = NEVER
        v(U.gain)[:] = 1.0 if gain is None else gain
        v(U.failure_steps)[:] = failure_steps
        v(U.log_failures)[...] = float(len(failure_steps) > 0)
        self.noise = np.zeros((1, n)) if noise is None else np.ascontiguousarray(noise, dtype=float)
        self.extra_reads = (np.zeros(0, dtype=np.int64) if extra_reads is None
                            else np.asarray(extra_reads, dtype=np.int64))
        self.n_extra = ((m if log_applied else 0) + (n if measured else 0) + int(log_wind)
                        + int(len(failure_steps) > 0))

    @property
    def table(self) -> np.ndarray:
        return self.layout.table

    def view(self, f: U) -> np.ndarray:
        """Field ``f`` of the buffer (a view: writing it changes what the loop reads)."""
        return self.layout.view(self.buffer, f)


@numba.njit(cache=True, inline="always")
def seen(ub, ulay, noise, x, k, xm):
    """What the controller sees at row ``k`` of the true measurement ``x`` (into ``xm``)."""
    if vector(ub, ulay, U.measured)[0] == 0.0:
        for i in range(x.size):
            xm[i] = x[i]
        return
    bias, noisy = vector(ub, ulay, U.bias), vector(ub, ulay, U.noisy)[0] != 0.0
    step, step_from = vector(ub, ulay, U.bias_step), vector(ub, ulay, U.bias_from)
    stuck_from, stuck = vector(ub, ulay, U.stuck_from), vector(ub, ulay, U.stuck_value)
    for i in range(x.size):
        v = x[i] + bias[i]
        if noisy:
            v += noise[k, i]
        if k >= step_from[i]:
            v += step[i]
        if k >= stuck_from[i]:
            if k == stuck_from[i]:
                stuck[i] = v
            v = stuck[i]
        xm[i] = v


@numba.njit(cache=True, inline="always")
def held(ub, ulay, u, out):
    """What the plant receives over the coming step for the command ``u`` (into ``out``)."""
    n_delay = int(vector(ub, ulay, U.n_delay)[0])
    gain, ring = vector(ub, ulay, U.gain), matrix(ub, ulay, U.ring)
    hold, hold_value = vector(ub, ulay, U.hold), vector(ub, ulay, U.hold_value)
    head = int(vector(ub, ulay, U.head)[0])
    for j in range(out.size):
        out[j] = hold_value[j] if hold[j] != 0.0 else (ring[head, j] if n_delay else u[j]) * gain[j]


@numba.njit(cache=True, inline="always")
def push(ub, ulay, u):
    """Enter the command ``u`` into the delay ring (after :func:`held` read its oldest entry)."""
    n_delay = int(vector(ub, ulay, U.n_delay)[0])
    if n_delay:
        ring, head = matrix(ub, ulay, U.ring), vector(ub, ulay, U.head)
        h = int(head[0])
        for j in range(u.size):
            ring[h, j] = u[j]
        head[0] = (h + 1) % n_delay


@numba.njit(cache=True, inline="always")
def extra_channels(ub, ulay, u_held, xm, wind, k, out):
    """The channels the uncertainty adds at row ``k``, in
    :class:`~bench.sim.uncertainty.UncertainPlant`'s order: ``u_applied`` (m), ``x_meas_<i>``
    (n), ``wind_down_fps``, ``failures_active``; ``out`` starts at the first of them."""
    c = 0
    if vector(ub, ulay, U.log_applied)[0] != 0.0:
        for j in range(u_held.size):
            out[c] = u_held[j]
            c += 1
    if vector(ub, ulay, U.measured)[0] != 0.0:
        for i in range(xm.size):
            out[c] = xm[i]
            c += 1
    if vector(ub, ulay, U.log_wind)[0] != 0.0:
        out[c] = wind
        c += 1
    if vector(ub, ulay, U.log_failures)[0] != 0.0:
        steps = vector(ub, ulay, U.failure_steps)
        active = 0
        for i in range(steps.size):
            if steps[i] <= k:
                active += 1
        out[c] = active
