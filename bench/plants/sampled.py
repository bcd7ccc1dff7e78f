"""A JSBSim plant as data: which properties it reads each step and what it makes of them.

Between two ``fdm.run()`` calls a JSBSim plant reads a handful of properties
(the *raw* vector ``r``, one getter each) and turns them, by scales and
offsets only, into everything the runner needs::

    x_i       = r[x_index[i]] * x_scale[i] + x_offset[i]        measurement (trim removed)
    y         = C x                                               controlled outputs
    channel_j = r[ch_index[j]] * ch_scale[j]                      logged channels
    departed  if r[finite_index[i]] is not finite, or
              not lo_b <= r[b_index[b]] * b_scale[b] + b_offset[b] <= hi_b

Because these are arrays, the compiled loop of :mod:`bench.sampled_loop` does
all of it, the controller step, and (through JSBSim's own C++ entry points,
:mod:`bench.plants.jsbsim_native`) the reads, the writes and ``fdm.run()``.  The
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

__all__ = ["SampledMap", "M", "measure", "outputs", "channels", "envelope_violation", "INSIDE"]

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
        ``x_index, x_scale, x_offset`` (n,); ``C`` (k, n); ``ch_index, ch_scale``
        (n_channels,); ``finite_index`` (n_f,); ``b_index, b_scale, b_offset, b_lo, b_hi`` (n_b,).

    Attributes
    ----------
    buffer, layout : the arrays packed into one float buffer, and its :class:`Layout`
        (``layout.table`` is what compiled code takes beside ``buffer``).
    raw : ndarray, shape (len(reads),)
        The values read this step.
    getters, setters : the nodes' bound ``get_double_value`` / ``set_double_value``.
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
    setters: tuple[Callable[[float], None], ...] = field(init=False, repr=False)

    def __post_init__(self):
        n_raw, a = len(self.reads), self.arrays
        for f in (M.x_index, M.ch_index, M.finite_index, M.b_index):
            index = np.asarray(a[f])
            if np.any((index < 0) | (index >= n_raw) | (index != np.round(index))):
                raise ValueError(f"{f.name} must hold indices into the {n_raw} getters")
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
        object.__setattr__(self, "setters", tuple(n.set_double_value for n in self.writes))

    def native(self):
        """The checked C++ addresses of the FDM and the nodes
        (:func:`bench.plants.jsbsim_native.native_handles`), or None."""
        from bench.plants.jsbsim_native import native_handles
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

    def channels(self, raw: np.ndarray, out: np.ndarray) -> None:
        channels(raw, self.buffer, self.layout.table, out)

    def violation(self, raw: np.ndarray) -> int:
        return envelope_violation(raw, self.buffer, self.layout.table)


@numba.njit(cache=True, inline="always")
def measure(raw, pm, play, x):
    """``x_i = raw[x_index[i]] * x_scale[i] + x_offset[i]`` (in place)."""
    index, scale, offset = vector(pm, play, M.x_index), vector(pm, play, M.x_scale), \
        vector(pm, play, M.x_offset)
    for i in range(x.size):
        x[i] = raw[int(index[i])] * scale[i] + offset[i]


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
def channels(raw, pm, play, out):
    """``out_j = raw[ch_index[j]] * ch_scale[j]`` (in place)."""
    index, scale = vector(pm, play, M.ch_index), vector(pm, play, M.ch_scale)
    for j in range(out.size):
        out[j] = raw[int(index[j])] * scale[j]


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
        v = raw[int(b_index[b])] * b_scale[b] + b_offset[b]
        if not (b_lo[b] <= v <= b_hi[b]):
            return finite_index.size + b
    return INSIDE
