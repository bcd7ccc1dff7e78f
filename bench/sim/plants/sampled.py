"""A JSBSim plant as data: which properties it reads each step and what it makes of them.

Between two ``fdm.run()`` calls a JSBSim plant reads a handful of properties
(the *raw* vector ``r``, one getter each) and turns them, by scales and
offsets only, into everything the runner needs::

    x_i       = (r[x_index[i]] + x_offset[i]) * x_scale[i]      measurement (trim removed)
    y         = C x                                               controlled outputs
    channel_j = r[ch_index[j]] * ch_scale[j]                      logged channels (kind 0)
    departed  if r[finite_index[i]] is not finite, or
              not lo_b <= (r[b_index[b]] + b_offset[b]) * b_scale[b] <= hi_b

and what it writes: plant input ``i`` goes through an optional bench actuator
(:func:`actuator_step`, parameters named by :class:`A`, its state ``(e, rate)``
in ``act_state``) and is written as ``w_p0[i] + w_scale[i] * e``.  A channel may
also log the actuator (kind 1: ``ch_offset + u`` clipped to the travel, the
command; kind 2: ``ch_offset + e``; kind 3: the rate; ``ch_index`` is then the
plant input's index).

Because these are arrays, the compiled loop of :mod:`bench.sim.sampled_loop` does
all of it, the controller step, and (through JSBSim's own C++ entry points,
:mod:`bench.sim.plants.jsbsim_native`) the reads, the writes and ``fdm.run()``.  The
plant's own Python methods (``step``, ``output``, ``write_channels``,
``departure``, used by the general loop) call the same compiled functions, so
both loops compute the same numbers.

Departure codes: -1 inside the envelope; ``i`` for ``finite_index[i]`` not finite;
``len(finite_index) + b`` for bound ``b``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import auto
from typing import Callable

import numba
import numpy as np

from controllers.workspace import FieldEnum, Layout, matrix, vector

__all__ = ["SampledMap", "M", "A", "measure", "outputs", "channels", "envelope_violation",
           "actuator_step", "plant_writes", "no_actuator_row", "INSIDE"]

#: :func:`envelope_violation` inside the envelope.
INSIDE = -1


class M(FieldEnum):
    """Fields of a sampled map's buffer (names as in the module docstring).

    The ``*_index`` fields hold indices into the raw vector as floats (exact for any
    realistic count), so that the whole map is one float buffer: one argument to numba.
    """

    x_index = auto()
    x_scale = auto()
    x_offset = auto()
    C = auto()
    ch_index = auto()
    ch_scale = auto()
    finite_index = auto()
    b_index = auto()
    b_scale = auto()
    b_offset = auto()
    b_lo = auto()
    b_hi = auto()
    ch_kind = auto()
    ch_offset = auto()
    act = auto()
    act_state = auto()
    w_p0 = auto()
    w_scale = auto()


class A(FieldEnum):
    """Parameters of one bench actuator (a row of the map's ``act``): see :func:`actuator_step`."""

    kind = auto()            # NO_ACTUATOR, SECOND_ORDER or FIRST_ORDER
    lo = auto()              # travel in deviation coordinates
    hi = auto()
    rate_limit = auto()      # per second
    dt = auto()              # step, s
    decay = auto()           # first order: exp(-dt / tau)
    p0 = auto()              # second order: exact ZOH of [e, rate] with the command held:
    p1 = auto()              #   e' = p0 e + p1 rate + p2 u,  rate' = p3 e + p4 rate + p5 u
    p2 = auto()
    p3 = auto()
    p4 = auto()
    p5 = auto()


#: :attr:`A.kind` values.
NO_ACTUATOR, SECOND_ORDER, FIRST_ORDER = 0.0, 1.0, 2.0


def no_actuator_row() -> np.ndarray:
    """The ``act`` row of a plant input written as it is (no dynamics, unlimited travel)."""
    row = np.zeros(len(A))
    row[A.kind], row[A.lo], row[A.hi], row[A.rate_limit] = NO_ACTUATOR, -np.inf, np.inf, np.inf
    return row


@dataclass(frozen=True)
class SampledMap:
    """What a JSBSim plant reads, and how it maps it (see the module docstring).

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        The model the nodes belong to.
    reads : tuple of jsbsim property nodes
        One per entry of the raw vector, in its order.
    writes : tuple of jsbsim property nodes
        One per plant input; each step writes the controller's plant input to it.
    x : ndarray, shape (n,)
        The plant's measurement array (written in place).
    arrays : mapping of :class:`M` -> array
        ``x_index, x_scale, x_offset`` (n,); ``C`` (k, n); ``ch_index, ch_scale, ch_kind,
        ch_offset`` (n_channels,); ``finite_index`` (n_f,); ``b_index, b_scale, b_offset,
        b_lo, b_hi`` (n_b,); ``act`` (m_p, len(A)), ``act_state`` (m_p, 2), ``w_p0, w_scale``
        (m_p,).

    Attributes
    ----------
    buffer, layout : the arrays packed into one float buffer, and its :class:`Layout`
        (``layout.table`` is what compiled code takes beside ``buffer``).
    raw : ndarray, shape (len(reads),)
        The values read this step.
    getters : the read nodes' bound ``get_double_value`` (the general loop's reads).
    """

    fdm: object
    reads: tuple
    writes: tuple
    x: np.ndarray
    arrays: dict = field(repr=False)
    buffer: np.ndarray = field(init=False, repr=False)
    layout: Layout = field(init=False, repr=False)
    raw: np.ndarray = field(init=False, repr=False)
    getters: tuple[Callable[[], float], ...] = field(init=False, repr=False)

    def __post_init__(self):
        n_raw, a = len(self.reads), self.arrays
        raw_channels = np.asarray(a[M.ch_kind]) == 0
        for f, index in ((M.x_index, a[M.x_index]), (M.ch_index, np.asarray(a[M.ch_index])[raw_channels]),
                         (M.finite_index, a[M.finite_index]), (M.b_index, a[M.b_index])):
            index = np.asarray(index)
            if np.any((index < 0) | (index >= n_raw) | (index != np.round(index))):
                raise ValueError(f"{f.name} must hold indices into the {n_raw} getters")
        if np.shape(a[M.act]) != (len(self.writes), len(A)):
            raise ValueError(f"act must have one row of {len(A)} per written input")
        n = self.x.size
        if np.shape(a[M.C])[1:] != (n,) or np.size(a[M.x_index]) != n:
            raise ValueError("x_index and C must have one entry per measurement")
        layout = Layout(M, {f: np.shape(a[f]) for f in M})
        buffer = layout.new_buffer()
        for f in M:
            layout.view(buffer, f)[...] = a[f]
        object.__setattr__(self, "layout", layout)
        object.__setattr__(self, "buffer", buffer)
        object.__setattr__(self, "raw", np.zeros(n_raw))
        object.__setattr__(self, "getters", tuple(n.get_double_value for n in self.reads))

    def native(self):
        """The checked C++ addresses of the FDM and the nodes
        (:func:`bench.sim.plants.jsbsim_native.native_handles`), or None."""
        from bench.sim.plants.jsbsim_native import native_handles
        return native_handles(self.fdm, self.reads, self.writes)

    def size(self, f: M) -> int:
        """Entries of field ``f`` (e.g. ``size(M.finite_index)``: the finiteness checks)."""
        return int(np.prod(self.layout.shapes[f]))

    # The general loop's view of the same mapping (one compiled call each).
    def read(self) -> np.ndarray:
        """Read every property into the raw vector (reused array) and return it."""
        self.raw[:] = [get() for get in self.getters]
        return self.raw

    def measure(self, raw: np.ndarray) -> np.ndarray:
        measure(raw, self.buffer, self.layout.table, self.x)
        return self.x

    def outputs(self, y: np.ndarray) -> np.ndarray:
        outputs(self.buffer, self.layout.table, self.x, y)
        return y

    def channels(self, raw: np.ndarray, u_p: np.ndarray, out: np.ndarray) -> None:
        channels(raw, u_p, self.buffer, self.layout.table, out)

    def violation(self, raw: np.ndarray) -> int:
        return envelope_violation(raw, self.buffer, self.layout.table)


@numba.njit(cache=True, inline="always")
def measure(raw, pm, play, x):
    """``x_i = (raw[x_index[i]] + x_offset[i]) * x_scale[i]`` (in place)."""
    index, scale, offset = vector(pm, play, M.x_index), vector(pm, play, M.x_scale), \
        vector(pm, play, M.x_offset)
    for i in range(x.size):
        x[i] = (raw[int(index[i])] + offset[i]) * scale[i]


@numba.njit(cache=True, inline="always")
def outputs(pm, play, x, y):
    """``y = C x`` over the non-zero entries of ``C`` (so an unused non-finite state stays out)."""
    C = matrix(pm, play, M.C)
    for i in range(C.shape[0]):
        acc = 0.0
        for j in range(C.shape[1]):
            if C[i, j] != 0.0:
                acc += C[i, j] * x[j]
        y[i] = acc


@numba.njit(cache=True, inline="always")
def channels(raw, u_p, pm, play, out):
    """The logged channels (in place): ``raw[ch_index[j]] * ch_scale[j]``, or the actuator
    of plant input ``ch_index[j]`` (kinds 1-3, see the module docstring) before this step."""
    index, scale = vector(pm, play, M.ch_index), vector(pm, play, M.ch_scale)
    kind, offset = vector(pm, play, M.ch_kind), vector(pm, play, M.ch_offset)
    act, state = matrix(pm, play, M.act), matrix(pm, play, M.act_state)
    for j in range(out.size):
        i = int(index[j])
        if kind[j] == 0.0:
            out[j] = raw[i] * scale[j]
        elif kind[j] == 1.0:
            lo, hi, u = act[i, A.lo], act[i, A.hi], u_p[i]
            out[j] = offset[j] + (lo if u < lo else hi if u > hi else u)
        elif kind[j] == 2.0:
            out[j] = offset[j] + state[i, 0]
        else:
            out[j] = state[i, 1]


@numba.njit(cache=True)
def actuator_step(p, state, u):
    """Advance one bench actuator by a step with the command ``u`` held; returns its output ``e``.

    ``p``: its parameters (fields of :class:`A`); ``state = [e, rate]``, updated in place.
    ``u`` is clipped to the travel; the linear part (second order, or first order) is
    advanced by its exact zero-order hold; then the step of ``e`` is clipped to
    ``rate_limit dt``, ``e`` to the travel, the rate state to the rate limit and zeroed
    where it pushes into a stop (no wind-up).  Without dynamics ``e`` is the clipped ``u``.
    """
    lo, hi = p[A.lo], p[A.hi]
    u = lo if u < lo else hi if u > hi else u
    e0, rate0 = state[0], state[1]
    if p[A.kind] == NO_ACTUATOR:
        state[0], state[1] = u, 0.0
        return u
    rl = p[A.rate_limit]
    dmax = rl * p[A.dt]
    second = p[A.kind] == SECOND_ORDER
    r = 0.0
    if second:
        e = p[A.p0] * e0 + p[A.p1] * rate0 + p[A.p2] * u
        r = p[A.p3] * e0 + p[A.p4] * rate0 + p[A.p5] * u
        r = -rl if r < -rl else rl if r > rl else r
    else:
        e = u + (e0 - u) * p[A.decay]
    de = e - e0
    if de > dmax:
        e = e0 + dmax
    elif de < -dmax:
        e = e0 - dmax
    if e >= hi:
        e = hi
        if second and r > 0.0:
            r = 0.0
    elif e <= lo:
        e = lo
        if second and r < 0.0:
            r = 0.0
    state[0], state[1] = e, (r if second else (e - e0) / p[A.dt])
    return e


@numba.njit(cache=True, inline="always")
def plant_writes(pm, play, u_p, values):
    """Step each plant input's actuator with ``u_p`` and leave the property values to write in
    ``values``: ``w_p0 + w_scale * e``."""
    act, state = matrix(pm, play, M.act), matrix(pm, play, M.act_state)
    p0, k = vector(pm, play, M.w_p0), vector(pm, play, M.w_scale)
    for i in range(u_p.size):
        values[i] = p0[i] + k[i] * actuator_step(act[i], state[i], u_p[i])


@numba.njit(cache=True, inline="always")
def envelope_violation(raw, pm, play):
    """The first check ``raw`` fails (a departure code, see the module docstring), or :data:`INSIDE`."""
    finite_index = vector(pm, play, M.finite_index)
    for i in range(finite_index.size):
        if not np.isfinite(raw[int(finite_index[i])]):
            return i
    b_index, b_scale, b_offset = vector(pm, play, M.b_index), vector(pm, play, M.b_scale), \
        vector(pm, play, M.b_offset)
    b_lo, b_hi = vector(pm, play, M.b_lo), vector(pm, play, M.b_hi)
    for b in range(b_index.size):
        v = (raw[int(b_index[b])] + b_offset[b]) * b_scale[b]
        if not (b_lo[b] <= v <= b_hi[b]):
            return finite_index.size + b
    return INSIDE
