"""Small compiled kernels on plain arrays, shared by the controller step and the laws:
explicit loops (any shape, zero sizes included), allocation-free, inlined where called."""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def copy_into(src, dst, start):
    """``dst[start:start + src.size] = src`` by a loop (numba's slice assignment checks for
    overlap and broadcasting first: several times the cost at these sizes)."""
    for i in range(src.size):
        dst[start + i] = src[i]


@numba.njit(cache=True, inline="always")
def matvec_add(A, v, out):
    """``out += A v`` by explicit loops (any shape, zero sizes included)."""
    for i in range(A.shape[0]):
        acc = 0.0
        for j in range(A.shape[1]):
            acc += A[i, j] * v[j]
        out[i] += acc


@numba.njit(cache=True, inline="always")
def matvec(A, v, out):
    """``out = A v`` by explicit loops."""
    for i in range(A.shape[0]):
        acc = 0.0
        for j in range(A.shape[1]):
            acc += A[i, j] * v[j]
        out[i] = acc


@numba.njit(cache=True, inline="always")
def error_projection(e, PB, zeta):
    """Eq. (33), in place: ``zeta = e' P B_Delta``; returns ``||zeta||`` (what every law's
    adaptation reads: the NN, MRAC, the integral bias)."""
    norm2 = 0.0
    for k in range(zeta.size):
        acc = 0.0
        for i in range(e.size):
            acc += e[i] * PB[i, k]
        zeta[k] = acc
        norm2 += acc * acc
    return np.sqrt(norm2)


def packed_exponents(exponents, absolute=None) -> np.ndarray:
    """``[E, A]`` side by side as one int array (``A`` zero when None): the layout in which
    the polynomial plant's ``monomials`` and MRAC's monomial regressor read the exponents
    of ``x`` (or ``z``) and ``|x|`` in each term."""
    E = np.asarray(exponents, dtype=np.int64)
    A = np.zeros_like(E) if absolute is None else np.asarray(absolute, dtype=np.int64)
    return np.ascontiguousarray(np.hstack([E, A]))
