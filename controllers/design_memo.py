"""Reuse of design-time results across runs of one process (the cases of a sweep in a worker).

A sweep's cases share their designs: every draw of a Monte Carlo flies the same gains at the
same design point, so the zero-order-hold discretisations of the compensators and of the
response model (Eqs. 15-16) and the Lyapunov ``P`` come out the same case after case.  A
function decorated with :func:`memo_arrays` keeps its last :data:`MEMO_SIZE` results, keyed by
exactly its arguments (each array by dtype, shape and bytes; each scalar by type and value),
so the same inputs give the same result, to the bit, without computing it again.  Each call
gets its own copies of the arrays (a caller may change them in place).

:func:`reuse` turns the reuse off within a block (to check that it changes nothing).
"""

from __future__ import annotations

import functools
from collections import OrderedDict
from contextlib import contextmanager
from typing import Any, Callable, Iterator

import numpy as np

#: Results kept per decorated function (least recently used dropped first).
MEMO_SIZE = 64

_state = {"enabled": True}


def _key_part(value: Any) -> tuple:
    if isinstance(value, np.ndarray):
        return ("array", value.dtype.str, value.shape, value.tobytes())
    if isinstance(value, np.generic):
        return ("scalar", value.dtype.str, value.tobytes())
    if isinstance(value, (bool, int, float, str, type(None))):
        return (type(value).__name__, value)
    raise TypeError(f"memo_arrays: cannot key an argument of type {type(value).__name__}")


def _copied(result: Any) -> Any:
    if isinstance(result, np.ndarray):
        return result.copy()
    if isinstance(result, tuple):
        return tuple(_copied(r) for r in result)
    return result


def memo_arrays(fn: Callable) -> Callable:
    """Keep ``fn``'s results keyed by its positional arguments (arrays and scalars only)."""
    cache: OrderedDict[tuple, Any] = OrderedDict()

    @functools.wraps(fn)
    def memo(*args):
        if not enabled():
            return fn(*args)
        key = tuple(_key_part(np.asarray(a) if isinstance(a, (list, tuple)) else a) for a in args)
        if key in cache:
            cache.move_to_end(key)
            memo.hits += 1
            return _copied(cache[key])
        result = fn(*args)
        cache[key] = _copied(result)
        if len(cache) > MEMO_SIZE:
            cache.popitem(last=False)
        return result

    memo.hits = 0
    memo.cache_clear = cache.clear
    return memo


def enabled() -> bool:
    """Whether results are reused now (:func:`reuse`)."""
    return _state["enabled"]


@contextmanager
def reuse(enabled: bool) -> Iterator[None]:
    """Within the block, decorated functions reuse earlier results (``True``) or always
    compute (``False``)."""
    before = _state["enabled"]
    _state["enabled"] = bool(enabled)
    try:
        yield
    finally:
        _state["enabled"] = before
