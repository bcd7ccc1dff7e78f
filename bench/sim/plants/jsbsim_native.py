"""JSBSim's own C++ entry points, for compiled code: a flight step with no Python in it.

Per step a closed loop needs three things from JSBSim: read a property
(``SGPropertyNode::getDoubleValue()``), write one
(``SGPropertyNode::setDoubleValue(double)``) and advance the model
(``FGFDMExec::Run()``).  jsbsim's Python module calls exactly these, one Python
call each (fifteen a step); its shared library also exports them,
so numba can call them directly (:data:`get_double`, :data:`set_double`,
:data:`run`) with the addresses of the C++ objects, and the whole loop of
:mod:`bench.sim.sampled_loop` runs compiled.

The addresses are read from jsbsim's Cython wrapper objects, whose layout jsbsim
does not document (the C++ pointer after the object header and, for a property
node, its method table).  So :func:`native_handles` hands them out only when

1. the library exports the symbols used here (Itanium C++ names: Linux, macOS);
2. the objects are of jsbsim's own wrapper types, with the sizes measured on jsbsim 1.3
   (``pyproject.toml`` pins ``jsbsim<1.4``);
3. read through C++, every node gives the value its Python API gives, two wrappers
   of one node give one address, and the FDM's address gives the FDM's step and
   time (``GetDeltaT``, ``GetSimTime``).

Otherwise it returns None and the runner flies the plant through the Python API
(the same log, about twice the cost per step), as it does with
``NUMBA_DISABLE_JIT=1`` (compiled code is then plain Python, which cannot call C++)
or ``BENCH_JSBSIM_NATIVE=0``.
"""

from __future__ import annotations

import ctypes
import os
import sys

import numba
import numpy as np
from numba import types

__all__ = ["get_double", "set_double", "run", "native_handles", "NativeHandles", "available"]

_GET = "_ZNK14SGPropertyNode14getDoubleValueEv"       # double SGPropertyNode::getDoubleValue() const
_SET = "_ZN14SGPropertyNode14setDoubleValueEd"        # bool SGPropertyNode::setDoubleValue(double)
_RUN = "_ZN6JSBSim9FGFDMExec3RunEv"                   # bool JSBSim::FGFDMExec::Run()
_DT = "_ZNK6JSBSim9FGFDMExec9GetDeltaTEv"             # double JSBSim::FGFDMExec::GetDeltaT() const
_TIME = "_ZNK6JSBSim9FGFDMExec10GetSimTimeEv"         # double JSBSim::FGFDMExec::GetSimTime() const

#: Wrapper layouts measured on jsbsim 1.3: (basic size, offset of the C++ pointer), bytes.
_NODE_LAYOUT = (32, 24)      # PyObject header, Cython method table, SGSharedPtr<node>
_FDM_LAYOUT = (40, 24)       # PyObject header, FGJSBBase*, FGFDMExec*, one more field

# C++ `this` is the first argument; an address is passed as a 64-bit integer, as a pointer is.
get_double = types.ExternalFunction(_GET, types.float64(types.intp))
set_double = types.ExternalFunction(_SET, types.uint8(types.intp, types.float64))
run = types.ExternalFunction(_RUN, types.uint8(types.intp))


def _library() -> ctypes.CDLL | None:
    """jsbsim's shared library with every symbol used here, loaded where numba resolves
    symbols (llvmlite); None if it lacks one."""
    module = sys.modules.get("_jsbsim") or sys.modules.get("jsbsim._jsbsim")
    path = getattr(module, "__file__", None)
    if path is None:
        return None
    try:
        lib = ctypes.CDLL(path)
    except OSError:
        return None
    if not all(hasattr(lib, name) for name in (_GET, _SET, _RUN, _DT, _TIME)):
        return None
    import llvmlite.binding
    llvmlite.binding.load_library_permanently(path)
    return lib


_LIB: ctypes.CDLL | None | bool = False      # False: not looked up yet


def available() -> bool:
    """Whether the native entry points can be used here (see the module docstring)."""
    global _LIB
    if os.environ.get("BENCH_JSBSIM_NATIVE", "1") == "0" or numba.config.DISABLE_JIT:
        return False
    if _LIB is False:
        import jsbsim  # noqa: F401  (loads the library)
        _LIB = _library()
    return _LIB is not None


def _address(obj, wrapper: type, layout: tuple[int, int]) -> int | None:
    """The C++ object behind ``obj``, an instance of exactly jsbsim's ``wrapper`` type of the
    measured size, or None."""
    size, offset = layout
    if type(obj) is not wrapper or wrapper.__basicsize__ != size:
        return None
    return ctypes.c_void_p.from_address(id(obj) + offset).value


class NativeHandles:
    """Addresses of an FDM and of the property nodes a plant reads and writes.

    Attributes
    ----------
    fdm : int
    reads : ndarray of int64, one address per getter of the plant's sampled map
    writes : ndarray of int64, one address per setter
    """

    def __init__(self, fdm: int, reads: np.ndarray, writes: np.ndarray):
        self.fdm, self.reads, self.writes = fdm, reads, writes


def _double_getter(symbol: str):
    """``double f(const T* this)`` from jsbsim's library, callable from Python (ctypes)."""
    return ctypes.CFUNCTYPE(ctypes.c_double, ctypes.c_void_p)((symbol, _LIB))


def native_handles(fdm, reads, writes) -> NativeHandles | None:
    """The checked addresses of ``fdm`` and of the property nodes ``reads`` and ``writes``
    (jsbsim ``FGPropertyNode`` objects), or None when the native entry points cannot be used
    (the module docstring says when)."""
    if not available():
        return None
    get, delta_t, sim_time = (_double_getter(name) for name in (_GET, _DT, _TIME))
    import jsbsim
    fdm_address = _address(fdm, jsbsim.FGFDMExec, _FDM_LAYOUT)
    if not fdm_address or delta_t(fdm_address) != fdm.get_delta_t() \
            or sim_time(fdm_address) != fdm.get_sim_time():
        return None
    pm = fdm.get_property_manager()
    addresses = []
    for node in tuple(reads) + tuple(writes):
        address = _address(node, jsbsim.FGPropertyNode, _NODE_LAYOUT)
        twin = pm.get_node(node.get_fully_qualified_name()) if address else None
        if not address or address != _address(twin, jsbsim.FGPropertyNode, _NODE_LAYOUT):
            return None
        value, native = node.get_double_value(), get(address)
        if native != value and not (np.isnan(value) and np.isnan(native)):
            return None
        addresses.append(address)
    n = len(tuple(reads))
    return NativeHandles(fdm_address, np.array(addresses[:n], dtype=np.int64),
                         np.array(addresses[n:], dtype=np.int64))
