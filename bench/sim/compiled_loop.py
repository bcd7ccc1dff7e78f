"""The whole closed loop in one compiled function: a polynomial plant flown by a linear
(optionally adaptive-augmented) controller.

Per step, in the order of :func:`bench.sim.runner.run_closed_loop` (which it must match row for
row, and does: a test compares the two)::

    x_seen = seen(x[measured], k)                      # bench.sim.loop_uncertainty
    u = controller_step(x_seen, y_c[k], y_c_dot[k])    # controllers.augmented
    u_held = held(u)
    row k = [y = C x, controller signals, x, H phi(x, u_held), uncertainty channels]
    stop if u is not finite
    push(u); x <- RK4(x, u_held)                       # bench.sim.plants.polynomial
    stop (departed) if x is not finite or |x_i| > bound: row k+1 = [y, channels]

With neutral uncertainty ``x_seen = x[measured]`` and ``u_held = u``.  The loop runs in
chunks of at most :data:`CHUNK_STEPS`, ended at every event step
(:mod:`bench.sim.loop_events`), so that Ctrl-C is honoured and events run between them.
"""

from __future__ import annotations

import numba
import numpy as np

from bench.sim.loop_uncertainty import extra_channels, held, push, seen
from bench.sim.plants.polynomial import PolynomialPlant, combine, departure_code, monomials, rk4_step
from controllers.augmented import AugmentedLinearController, controller_step, plant_input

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
                   work, phi, data, c_y, c_sig, c_ch, ub, ulay, noise, k_start, k_stop):
    """Fly steps ``k_start .. k_stop - 1`` (the last row of ``data`` ends the run).

    ``ub, ulay, noise``: the uncertainty (:class:`bench.sim.loop_uncertainty.LoopBlock`), whose
    channels follow the plant's (states, then the rows of ``H``).  Returns ``(k, status,
    departure_code)``: the last row written and why the chunk ended (:data:`RUNNING` chunk
    done, :data:`DONE` last row, :data:`NON_FINITE_CONTROL`, :data:`DEPARTED` with the
    plant's :func:`bench.sim.plants.polynomial.departure_code`).
    """
    n_rows = data.shape[0]
    m = plant_input(ws, lay).size
    u = np.empty(m)                                         # the plant input, held over a step
    xt = np.empty(meas.size)                                # the measured states, true
    xm = np.empty(meas.size)                                # what the controller sees of them
    c_extra = c_ch + x.size + H.shape[0]
    k = k_start
    for k in range(k_start, k_stop):
        for i in range(meas.size):
            xt[i] = x[meas[i]]
        seen(ub, ulay, noise, xt, k, xm)
        controller_step(ws, lay, lws, llay, sig, slay, xm, y_c[k], y_c_dot[k])
        held(ub, ulay, plant_input(ws, lay), u)
        for j in range(sig.size):
            data[k, c_sig + j] = sig[j]
        _write_plant_columns(data, k, x, u, E, H, C, c_y, c_ch, phi)
        extra_channels(ub, ulay, u, xm, 0.0, k, data[k, c_extra:])
        for v in plant_input(ws, lay):
            if not np.isfinite(v):
                return k, NON_FINITE_CONTROL, 0
        if k == n_rows - 1:
            return k, DONE, 0
        push(ub, ulay, plant_input(ws, lay))
        rk4_step(x, u, dt, E, F, work)
        code = departure_code(x, bound)
        if code:
            for i in range(meas.size):
                xt[i] = x[meas[i]]
            seen(ub, ulay, noise, xt, k + 1, xm)
            held(ub, ulay, plant_input(ws, lay), u)
            _write_plant_columns(data, k + 1, x, u, E, H, C, c_y, c_ch, phi)
            extra_channels(ub, ulay, u, xm, 0.0, k + 1, data[k + 1, c_extra:])
            return k + 1, DEPARTED, code
    return k_stop - 1, RUNNING, 0


def compiles_whole_loop(plant, controller) -> bool:
    """Whether :func:`fly_polynomial` can fly this pair (else the Python loop does): a
    polynomial plant, seen through an :class:`~bench.sim.uncertainty.UncertainPlant` or not."""
    return (isinstance(getattr(plant, "inner", plant), PolynomialPlant)
            and isinstance(controller, AugmentedLinearController))
