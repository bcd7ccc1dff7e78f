"""The whole closed loop in one compiled function: a polynomial plant flown by a linear
(optionally adaptive-augmented) controller.

Per step, in the order of :func:`bench.runner.run_closed_loop` (which it must match row for
row, and does: a test compares the two)::

    u = controller_step(x[measured], y_c[k], y_c_dot[k])   # controllers.augmented
    row k = [y = C x, controller signals, x, H phi(x, u)]
    stop if u is not finite
    x <- RK4(x, u)                                     # bench.plants.polynomial
    stop (departed) if x is not finite or |x_i| > bound: row k+1 = [y, channels]

The loop runs in chunks of :data:`CHUNK_STEPS` so that Ctrl-C is honoured between them.
"""

from __future__ import annotations

import numba
import numpy as np

from bench.plants.polynomial import PolynomialPlant, combine, departure_code, monomials, rk4_step
from controllers.augmented import AugmentedLinearController, controller_step, plant_input
from controllers.kernels import copy_into

#: Steps flown per compiled call (Ctrl-C is seen between calls).
CHUNK_STEPS = 20_000

#: Status codes of :func:`fly_polynomial`.
RUNNING, DONE, NON_FINITE_CONTROL, DEPARTED = 0, 1, 2, 3


@numba.njit(cache=True, inline="always")
def _write_plant_columns(data, row, x, u, E, H, C, c_y, c_ch, phi):
    k_out = C.shape[0]
    for i in range(k_out):
        acc = 0.0
        for j in range(C.shape[1]):
            acc += C[i, j] * x[j]
        data[row, c_y + i] = acc
    n = x.size
    for j in range(n):
        data[row, c_ch + j] = x[j]
    if H.shape[0]:
        monomials(x, u, E, phi)
        combine(H, phi, data[row, c_ch + n:c_ch + n + H.shape[0]])


@numba.njit(cache=True)
def fly_polynomial(ws, lay, lws, llay, sig, slay, x, meas, y_c, y_c_dot, dt, E, F, H, C, bound,
                   work, phi, data, c_y, c_sig, c_ch, k_start, k_stop):
    """Fly steps ``k_start .. k_stop - 1`` (the last row of ``data`` ends the run).

    Returns ``(k, status, departure_code)``: the last row written and why the chunk ended
    (:data:`RUNNING` chunk done, :data:`DONE` last row, :data:`NON_FINITE_CONTROL`,
    :data:`DEPARTED` with the plant's :func:`bench.plants.polynomial.departure_code`).
    """
    n_rows = data.shape[0]
    u = np.empty(plant_input(ws, lay).size)                 # the plant input, held over a step
    xm = np.empty(meas.size)                                # the states the controller measures
    k = k_start
    for k in range(k_start, k_stop):
        for i in range(meas.size):
            xm[i] = x[meas[i]]
        controller_step(ws, lay, lws, llay, sig, slay, xm, y_c[k], y_c_dot[k])
        copy_into(plant_input(ws, lay), u, 0)
        for j in range(sig.size):
            data[k, c_sig + j] = sig[j]
        _write_plant_columns(data, k, x, u, E, H, C, c_y, c_ch, phi)
        for v in u:
            if not np.isfinite(v):
                return k, NON_FINITE_CONTROL, 0
        if k == n_rows - 1:
            return k, DONE, 0
        rk4_step(x, u, dt, E, F, work)
        code = departure_code(x, bound)
        if code:
            _write_plant_columns(data, k + 1, x, u, E, H, C, c_y, c_ch, phi)
            return k + 1, DEPARTED, code
    return k_stop - 1, RUNNING, 0


def compiles_whole_loop(plant, controller) -> bool:
    """Whether :func:`fly_polynomial` can fly this pair (else the Python loop does)."""
    return isinstance(plant, PolynomialPlant) and isinstance(controller, AugmentedLinearController)
