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

import numba
import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.arrayobj import populate_array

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


def _field_view_intrinsic(ndim: int):
    """An intrinsic ``(ws, lay, f) -> view`` of field ``f`` as a C-ordered ``ndim``-D array.

    The view is made over the field's address with no reference to ``ws``'s memory (as
    numba makes the fields of a record, and as ``numba.carray`` does): a step makes some
    sixty views, and counting references on each (an atomic add and a call apiece) was
    most of a step's cost.  It is safe because a view never outlives the compiled call that
    made it, while ``ws`` is that call's argument.  An intrinsic rather than an inlined
    function: numba types an inlined function anew at every call site (a
    compilation each), an intrinsic once.  The standard ways tried instead (slicing, named
    tuples of views, ``numba.carray``) and what they cost: docs/architecture.md.
    """
    @intrinsic
    def field_view(typingctx, ws, lay, f):
        if not (isinstance(ws, types.Array) and ws.ndim == 1 and ws.layout == "C"
                and isinstance(lay, types.Array) and lay.ndim == 2
                and isinstance(lay.dtype, types.Integer)
                and isinstance(f, (types.Integer, types.IntEnumMember))):
            return None
        view = types.Array(ws.dtype, ndim, "C")

        def codegen(context, builder, signature, args):
            ws_val, lay_val, f_val = args
            intp = context.get_value_type(types.intp)
            f_int = builder.sext(f_val, intp) if f_val.type.width < intp.width else f_val
            table = context.make_array(signature.args[1])(context, builder, value=lay_val)

            def entry(j):
                ptr = cgutils.get_item_pointer(context, builder, signature.args[1], table,
                                               [f_int, context.get_constant(types.intp, j)])
                value = builder.load(ptr)
                return builder.sext(value, intp) if value.type.width < intp.width else value
            offset, rows, cols = entry(0), entry(1), entry(2)
            buffer = context.make_array(signature.args[0])(context, builder, value=ws_val)
            itemsize = context.get_constant(types.intp, context.get_abi_sizeof(
                context.get_data_type(ws.dtype)))
            out = context.make_array(view)(context, builder)
            shape = [rows, cols] if ndim == 2 else [builder.mul(rows, cols)]
            strides = [builder.mul(cols, itemsize), itemsize] if ndim == 2 else [itemsize]
            populate_array(out, data=builder.gep(buffer.data, [offset]),
                           shape=shape, strides=strides, itemsize=itemsize, meminfo=None)
            return out._getvalue()
        return view(ws, lay, f), codegen
    return field_view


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
    matrix = _field_view_intrinsic(2)
    matrix.__doc__ = """Field ``f`` of ``ws`` as a (rows, cols) C-ordered view, for compiled code
    only (Python code uses :meth:`Layout.view`)."""
    vector = _field_view_intrinsic(1)
    vector.__doc__ = """Field ``f`` of ``ws`` as a 1-D view, for compiled code only."""
