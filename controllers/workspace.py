"""Named fields in one flat float64 buffer: how the compiled controller holds its state.

A compiled step needs all of its state in as few arguments as possible (each
argument costs the numba dispatcher time on every call) and it should be
compiled once for every set of dimensions (each new type costs seconds of
compilation).  Both hold for a flat ``float64`` buffer ``ws`` with a small
``int64`` *layout* table ``lay`` beside it: row ``f`` of ``lay`` is
``(offset, rows, cols)`` of field ``f`` in ``ws``.  Compiled code then reads a
field by its name, never by a position kept by hand::

    C1 = matrix(ws, lay, W.C1)      # a (k, n) view of ws
    z_m = vector(ws, lay, W.z_m)    # a (n_z,) view
    dt = ws[lay[W.dt, 0]]           # a scalar

where ``W`` is an :class:`enum.IntEnum` whose members are the field names
(numba folds ``W.C1`` to a constant).  A :class:`Layout` is built from the enum
and one ``{field: shape}`` mapping that must name every member, so the enum,
the shapes and the offsets cannot drift apart.

Shapes: ``()`` a scalar, ``(r,)`` a vector, ``(r, c)`` a matrix (C order); any
size may be 0.
"""

from __future__ import annotations

from enum import IntEnum
from typing import Mapping

import cffi
import numba
import numpy as np

__all__ = ["FieldEnum", "Layout", "matrix", "vector"]


class FieldEnum(IntEnum):
    """Base of a field enum: members are numbered 0, 1, ... in the order they are written."""

    @staticmethod
    def _generate_next_value_(name, start, count, last_values):
        return count


class Layout:
    """Offsets and shapes of the fields of one buffer.

    Parameters
    ----------
    fields : a :class:`FieldEnum` subclass
        The field names.
    shapes : mapping of member -> shape tuple
        One entry per member of ``fields`` (``()``, ``(r,)`` or ``(r, c)``).

    Attributes
    ----------
    table : ndarray of int64, shape (len(fields), 3)
        ``(offset, rows, cols)`` per field, the ``lay`` argument of compiled code
        (a scalar is ``(offset, 1, 1)``, a vector ``(offset, r, 1)``).
    size : int
        Length of the buffer.
    """

    def __init__(self, fields: type[FieldEnum], shapes: Mapping[FieldEnum, tuple[int, ...]]):
        missing = [f.name for f in fields if f not in shapes]
        extra = [str(f) for f in shapes if not isinstance(f, fields)]
        if missing or extra:
            raise ValueError(f"{fields.__name__} layout: missing {missing}, unknown {extra}")
        self.fields = fields
        self.shapes = {f: tuple(int(d) for d in shapes[f]) for f in fields}
        self.table = np.zeros((len(fields), 3), dtype=np.int64)
        offset = 0
        for f in fields:
            shape = self.shapes[f]
            if len(shape) > 2 or any(d < 0 for d in shape):
                raise ValueError(f"{fields.__name__}.{f.name}: shape {shape} is not (), (r,) or (r, c)")
            rows, cols = (tuple(shape) + (1, 1))[:2]
            self.table[f] = (offset, rows, cols)
            offset += rows * cols
        self.size = offset

    def new_buffer(self) -> np.ndarray:
        """A zeroed buffer for this layout."""
        return np.zeros(self.size)

    def view(self, buffer: np.ndarray, name: str | FieldEnum) -> np.ndarray:
        """Field ``name`` of ``buffer`` with its shape (a view; a 0-d view for a scalar)."""
        f = self.fields[name] if isinstance(name, str) else name
        offset, rows, cols = (int(v) for v in self.table[f])
        return buffer[offset:offset + rows * cols].reshape(self.shapes[f])

    def slice(self, name: str | FieldEnum) -> slice:
        """Where field ``name`` lies in the buffer."""
        f = self.fields[name] if isinstance(name, str) else name
        offset, rows, cols = (int(v) for v in self.table[f])
        return slice(offset, offset + rows * cols)


#: The cffi instance whose ``from_buffer`` gives compiled code the address of a field.
_FFI = cffi.FFI()


if numba.config.DISABLE_JIT:
    # Plain Python (NUMBA_DISABLE_JIT=1, for stepping through in a debugger): numpy views.
    def matrix(ws, lay, f):
        """Field ``f`` of ``ws`` as a (rows, cols) C-ordered view."""
        o, rows, cols = lay[f]
        return ws[o:o + rows * cols].reshape(rows, cols)

    def vector(ws, lay, f):
        """Field ``f`` of ``ws`` as a 1-D view (a vector field's entries)."""
        o, rows, cols = lay[f]
        return ws[o:o + rows * cols]
else:
    # A view is made with numba.carray over the field's address (cffi's from_buffer, which
    # numba compiles to that address), so it carries no reference count: a step makes some
    # sixty views, and counting references on each (an atomic add and a call apiece) costs
    # more than the rest of a small step.  It is safe because a view never outlives the
    # compiled call that made it, while ``ws`` is that call's argument.  What the standard
    # ways cost instead (slicing, named tuples): docs/architecture.md.
    @numba.njit
    def matrix(ws, lay, f):
        """Field ``f`` of ``ws`` as a (rows, cols) C-ordered view (compiled code; Python
        code uses :meth:`Layout.view`)."""
        return numba.carray(_FFI.from_buffer(ws[lay[f, 0]:]), (lay[f, 1], lay[f, 2]))

    @numba.njit
    def vector(ws, lay, f):
        """Field ``f`` of ``ws`` as a 1-D view (compiled code)."""
        return numba.carray(_FFI.from_buffer(ws[lay[f, 0]:]), lay[f, 1] * lay[f, 2])
