"""Plants whose dynamics are polynomials in the state and the input, integrated by RK4.

A polynomial plant is data, not code::

    x_dot = F phi(x, u),     channels = H phi(x, u),     y = C x

with ``phi`` the vector of monomials ``phi_t = prod_i x_i^E[t, i] * prod_j u_j^E[t, n + j]``
(non-negative integer exponents, one row of ``E`` per term, and optionally absolute-value
factors ``|x_i|^A``).  Linear plants are the
special case of degree-one terms; the paper's simple example (Eqs. 35, 38) is one
(:mod:`bench.sim.plants.simple`).  Because the model is arrays, the whole closed loop of
such a plant and the bench's linear controllers runs inside one compiled function
(:mod:`bench.sim.compiled_loop`); :meth:`PolynomialPlant.step` uses the same compiled RK4,
so both paths give the same log.

Integration: classical fourth-order Runge-Kutta at the fixed step ``dt_s`` with
``u`` held over the step (the controller's zero-order hold).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from bench.sim.plant import Plant
from controllers.kernels import matvec as combine   # out = M phi, summed term by term in order
from controllers.kernels import packed_exponents


@dataclass(frozen=True)
class PolynomialModel:
    """``x_dot = F phi(x, u)``, ``channels = H phi(x, u)``, ``y = C x``.

    Parameters
    ----------
    exponents : (n_terms, n + m) int
        ``E``: the exponent of each state, then each input, in each monomial.
    F : (n, n_terms)
        Coefficients of the state derivative.
    C : (k, n)
        Controlled outputs.
    H : (n_channels, n_terms), optional
        Coefficients of extra logged channels (e.g. a known model error).
    absolute : (n_terms, n + m) int, optional
        Exponents of absolute-value factors: a term is ``prod x_i^E |x_i|^A`` (wing rock's
        ``|phi| p`` has ``E = [0, 1], A = [1, 0]``); default none.
    """

    exponents: np.ndarray
    F: np.ndarray
    C: np.ndarray
    H: np.ndarray | None = None
    absolute: np.ndarray | None = None

    def __post_init__(self):
        E = np.asarray(self.exponents)
        n_terms = E.shape[0]
        n = np.shape(self.F)[0]
        if np.shape(self.F) != (n, n_terms):
            raise ValueError(f"F must be (n, n_terms) = ({n}, {n_terms}), got {np.shape(self.F)}")
        if np.shape(self.C)[1] != n:
            raise ValueError(f"C must have {n} columns (one per state), got {np.shape(self.C)}")
        if np.any(E < 0) or np.any(E != np.round(E)):
            raise ValueError("exponents must be non-negative integers")
        if E.shape[1] <= n:
            raise ValueError(f"exponents need {n} state columns and at least one input column")
        if self.absolute is not None and (np.shape(self.absolute) != E.shape
                                          or np.any(np.asarray(self.absolute) < 0)):
            raise ValueError(f"absolute must be non-negative integers in the shape of exponents "
                             f"{E.shape}, got {np.shape(self.absolute)}")
        if self.H is not None and np.shape(self.H)[1] != n_terms:
            raise ValueError(f"H must have {n_terms} columns (one per term), got {np.shape(self.H)}")

    @property
    def n_states(self) -> int:
        return np.shape(self.F)[0]

    @property
    def n_inputs(self) -> int:
        return np.shape(self.exponents)[1] - self.n_states

    def linearisation(self) -> tuple[np.ndarray, np.ndarray]:
        """``(A, B)`` of ``x_dot = F phi(x, u)`` at the origin, (n, n) and (n, m): its terms of
        degree one (one state or input to the first power, no absolute-value factor; ``|x_i|
        x_j`` is of degree two, and ``|x_i|`` alone has no derivative at 0, so neither is in)."""
        E = np.asarray(self.exponents)
        absolute = np.zeros_like(E) if self.absolute is None else np.asarray(self.absolute)
        n = self.n_states
        A, B = np.zeros((n, n)), np.zeros((n, self.n_inputs))
        for t in range(E.shape[0]):
            if E[t].sum() == 1 and absolute[t].sum() == 0:
                j = int(np.argmax(E[t]))
                (A if j < n else B)[:, j if j < n else j - n] += np.asarray(self.F)[:, t]
        return A, B

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(E, F, H, C)`` as contiguous float/int arrays for the compiled functions; ``E``
        is ``[exponents, absolute]`` side by side."""
        H = np.zeros((0, np.shape(self.F)[1])) if self.H is None else self.H
        return (packed_exponents(self.exponents, self.absolute),
                *(np.ascontiguousarray(a, dtype=float) for a in (self.F, H, self.C)))


@numba.njit(cache=True, inline="always")
def monomials(x, u, E, phi):
    """``phi_t = prod_i x_i^E[t,i] |x_i|^A[t,i] prod_j u_j^E[t,n+j] |u_j|^A[t,n+j]`` (in
    place), by repeated products; ``E`` holds the exponents and then the absolute-value
    exponents ``A`` side by side (:func:`controllers.kernels.packed_exponents`)."""
    n = x.size
    half = E.shape[1] // 2
    for t in range(E.shape[0]):
        prod = 1.0
        for i in range(n):
            for _ in range(E[t, i]):
                prod *= x[i]
            for _ in range(E[t, half + i]):
                prod *= abs(x[i])
        for j in range(u.size):
            for _ in range(E[t, n + j]):
                prod *= u[j]
            for _ in range(E[t, half + n + j]):
                prod *= abs(u[j])
        phi[t] = prod


@numba.njit(cache=True)
def rk4_step(x, u, dt, E, F, work):
    """One classical Runge-Kutta step of ``x_dot = F phi(x, u)`` with ``u`` held, in place.

    ``work`` is scratch of shape (6, max(n, n_terms)).
    """
    n = x.size
    n_t = E.shape[0]
    phi, xs = work[0, :n_t], work[1, :n]
    k1, k2, k3, k4 = work[2, :n], work[3, :n], work[4, :n], work[5, :n]
    monomials(x, u, E, phi)
    combine(F, phi, k1)
    for i in range(n):
        xs[i] = x[i] + 0.5 * dt * k1[i]
    monomials(xs, u, E, phi)
    combine(F, phi, k2)
    for i in range(n):
        xs[i] = x[i] + 0.5 * dt * k2[i]
    monomials(xs, u, E, phi)
    combine(F, phi, k3)
    for i in range(n):
        xs[i] = x[i] + dt * k3[i]
    monomials(xs, u, E, phi)
    combine(F, phi, k4)
    for i in range(n):
        x[i] = x[i] + (dt / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@numba.njit(cache=True, inline="always")
def departure_code(x, bound):
    """0 inside, 1 a non-finite state, 2 some ``|x_i| > bound``."""
    out = 0
    for v in x:
        if not np.isfinite(v):
            return 1
        if abs(v) > bound:
            out = 2
    return out


DEPARTURE_REASONS = {1: "non-finite state", 2: "|x| exceeded {bound:g}"}


class PolynomialPlant(Plant):
    """A :class:`PolynomialModel` flown at a fixed step from ``x0``.

    Parameters
    ----------
    model : PolynomialModel
    dt_s : float
        Step, s.
    x0 : (n,) initial state
    state_bound : float
        The run departs when some ``|x_i|`` exceeds this (or a state is not finite).
    state_names, channel_names : names (with units) of the states and the extra channels;
        the log carries the states, then the channels.
    output_labels : name and unit of each controlled output
    measured : indices of the states the controller measures (default: all of them); the
        others are dynamics the controller's design does not know (unmodelled dynamics)
    """

    def __init__(self, model: PolynomialModel, dt_s: float, x0, state_bound: float,
                 state_names, channel_names=(), output_labels=None, info: dict | None = None,
                 measured=None):
        self.model = model
        self.dt_s = float(dt_s)
        n_full = model.n_states
        self.measured = np.arange(n_full) if measured is None else np.asarray(measured, np.int64)
        self.n_states, self.n_controls = self.measured.size, model.n_inputs
        self.n_outputs = np.shape(model.C)[0]
        self._E, self._F, self._H, self._C = model.arrays()
        self._x0 = np.array(x0, dtype=float).reshape(n_full)
        self.state_bound = float(state_bound)
        self.channel_names = tuple(state_names) + tuple(channel_names)
        if len(self.channel_names) != n_full + self._H.shape[0]:
            raise ValueError("one name per state and per channel row of H is needed")
        self.output_labels = tuple(output_labels or [f"y{i}" for i in range(self.n_outputs)])
        self.output_display = tuple((label, 1.0) for label in self.output_labels)
        self._info = dict(info or {})
        self.x = self._x0.copy()                  # the whole state
        self._xm = self.x[self.measured]           # what the controller measures
        self._y = np.zeros(self.n_outputs)
        self._phi = np.zeros(self._E.shape[0])
        self._work = np.zeros((6, max(n_full, self._E.shape[0])))

    def _measurement(self) -> np.ndarray:
        self._xm[:] = self.x[self.measured]
        return self._xm

    def reset(self) -> np.ndarray:
        self.x[:] = self._x0
        return self._measurement()

    def step(self, u: np.ndarray) -> np.ndarray:
        rk4_step(self.x, u, self.dt_s, self._E, self._F, self._work)
        return self._measurement()

    def output(self) -> np.ndarray:
        combine(self._C, self.x, self._y)
        return self._y

    @property
    def output_matrix(self) -> np.ndarray | None:
        """``C`` over the measured states; None when ``y`` also reads an unmeasured one."""
        unmeasured = np.setdiff1d(np.arange(self.x.size), self.measured)
        if np.any(self._C[:, unmeasured] != 0.0):
            return None
        return self._C[:, self.measured]

    def write_channels(self, out: np.ndarray, u: np.ndarray) -> None:
        n = self.x.size
        out[:n] = self.x
        if self._H.shape[0]:
            monomials(self.x, u, self._E, self._phi)
            combine(self._H, self._phi, out[n:])

    def departure(self) -> str | None:
        code = departure_code(self.x, self.state_bound)
        return self.departure_reason(code) if code else None

    def departure_reason(self, code: int) -> str:
        """The message of :func:`departure_code` ``code`` (the compiled loop reports codes)."""
        return DEPARTURE_REASONS[code].format(bound=self.state_bound)

    def compiled_arrays(self):
        """What the compiled closed loop needs: ``(x0, E, F, H, C, bound, work, phi, measured)``."""
        return (self._x0, self._E, self._F, self._H, self._C, self.state_bound, self._work,
                self._phi, self.measured)

    def info(self) -> dict:
        return {**self._info, "x0": self._x0.tolist(), "state_bound": self.state_bound,
                "measured_states": [self.channel_names[i] for i in self.measured]}
