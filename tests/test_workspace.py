"""Named fields in one flat buffer: the layout names every field, compiled code and Python
see the same entries."""

from enum import auto

import numba
import numpy as np
import pytest

from controllers.workspace import FieldEnum, Layout, matrix, vector


class F(FieldEnum):
    A = auto()
    b = auto()
    s = auto()
    empty = auto()


SHAPES = {F.A: (2, 3), F.b: (4,), F.s: (), F.empty: (0, 5)}


def test_members_are_numbered_in_order_from_zero():
    assert [int(f) for f in F] == [0, 1, 2, 3]


def test_fields_follow_each_other_in_declaration_order():
    lay = Layout(F, SHAPES)
    assert lay.table.tolist() == [[0, 2, 3], [6, 4, 1], [10, 1, 1], [11, 0, 5]]
    assert lay.size == 11
    assert lay.slice("b") == slice(6, 10)


def test_a_layout_must_name_every_field():
    with pytest.raises(ValueError, match=r"missing \['s'\]"):
        Layout(F, {F.A: (1, 1), F.b: (1,), F.empty: (0,)})


def test_a_shape_must_be_scalar_vector_or_matrix():
    with pytest.raises(ValueError, match=r"F\.A: shape \(1, 2, 3\)"):
        Layout(F, {**SHAPES, F.A: (1, 2, 3)})


@numba.njit
def _write_fields(ws, lay):
    A = matrix(ws, lay, F.A)
    A[1, 2] = 7.0                    # row-major: entry 5
    vector(ws, lay, F.b)[3] = 9.0
    ws[lay[F.s, 0]] = 4.0
    return matrix(ws, lay, F.empty).shape[1]


def test_compiled_views_write_where_python_views_read():
    lay = Layout(F, SHAPES)
    ws = lay.new_buffer()
    assert _write_fields(ws, lay.table) == 5
    assert lay.view(ws, "A")[1, 2] == 7.0 and ws[5] == 7.0
    assert lay.view(ws, F.b)[3] == 9.0
    assert lay.view(ws, "s") == 4.0 and lay.view(ws, "s").shape == ()
    assert np.count_nonzero(ws) == 3           # nothing else was touched
