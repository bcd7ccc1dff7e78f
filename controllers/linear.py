"""Linear compensators in state-space form, Eqs. (6)-(10).

Inner loop (feedback path), Eqs. (6)-(7)::

    xi_dot = A_xi xi + B_xi y_xi          u_xi  = C_xi xi + D_xi y_xi

Outer loop (feedforward path, on the error y_c - y_phi), Eqs. (8)-(9)::

    phi_dot = A_phi phi + B_phi (y_c - y_phi)    u_phi = C_phi phi + D_phi (y_c - y_phi)

Nominal control, Eq. (10): ``u0 = u_xi + u_phi``.

The compensators are propagated by the exact zero-order-hold discretisation of
their state equations (input held over the step), computed once per run step size;
the compiled per-step arithmetic of Eq. (10) is in :mod:`controllers.augmented`.
This module is design-time mathematics only (numpy, scipy).
A compensator with no states (``p = 0``) is a static gain ``D``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from controllers.design_memo import memo_arrays


def _as_matrix(value, rows: int | None = None, cols: int | None = None) -> np.ndarray:
    a = np.atleast_2d(np.asarray(value, dtype=float))
    if a.size == 0:
        a = np.zeros((rows or 0, cols or 0))
    return a


@memo_arrays
def zoh_discretize(A: np.ndarray, B: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation of ``x_dot = A x + B u``.

    Returns ``(Ad, Bd)`` with ``x[k+1] = Ad x[k] + Bd u[k]``, from the matrix
    exponential of the augmented matrix ``[[A, B], [0, 0]] dt``; an earlier result for the
    same arguments is reused (:mod:`controllers.design_memo`).
    """
    n, m = A.shape[0], B.shape[1]
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A
    M[:n, n:] = B
    E = expm(M * dt_s)
    return E[:n, :n].copy(), E[:n, n:].copy()


@dataclass
class StateSpaceCompensator:
    """A linear time-invariant compensator ``(A, B, C, D)``, Eqs. (6)-(9).

    Parameters
    ----------
    A : array, shape (p, p)
    B : array, shape (p, r)   r = number of compensator inputs
    C : array, shape (m, p)   m = number of controls
    D : array, shape (m, r)
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray

    def __post_init__(self) -> None:
        self.D = _as_matrix(self.D)
        m, r = self.D.shape
        self.A = _as_matrix(self.A)
        p = self.A.shape[0]
        if self.A.shape != (p, p):
            raise ValueError(f"A must be square, got shape {self.A.shape}")
        self.B = np.asarray(self.B, dtype=float).reshape(p, r)
        self.C = np.asarray(self.C, dtype=float).reshape(m, p)

    @property
    def n_states(self) -> int:
        """Number of compensator states ``p`` (or ``q``)."""
        return self.A.shape[0]

    @property
    def n_inputs(self) -> int:
        return self.D.shape[1]

    @property
    def n_outputs(self) -> int:
        return self.D.shape[0]


def pi_compensator(k_p: float, k_i: float, integrator_gain: float = 1.0) -> StateSpaceCompensator:
    """Proportional-integral outer-loop compensator ``K_p (1 + K_i / s)`` on the error.

    Realised as ``phi_dot = g e``, ``u_phi = (K_p K_i / g) phi + K_p e`` with
    ``g = integrator_gain``.  ``g = 1`` is the realisation of Eq. (50);
    ``g = K_i`` is the one behind the simple example's printed ``A_hat``
    (``phi_dot = 2.2 e``, ``u_phi = 7.3 phi + 7.3 e``).  The transfer function is
    the same; the state scaling (and so the NN's view of it) differs.
    """
    if integrator_gain == 0.0:
        raise ValueError("integrator_gain must be non-zero")
    return StateSpaceCompensator(
        A=np.zeros((1, 1)), B=np.array([[integrator_gain]]),
        C=np.array([[k_p * k_i / integrator_gain]]), D=np.array([[k_p]]),
    )


def state_feedback_compensator(K) -> StateSpaceCompensator:
    """Static inner-loop state feedback ``u_xi = -K y_xi`` (no states, ``D_xi = -K``)."""
    K = _as_matrix(K)
    return StateSpaceCompensator(A=np.zeros((0, 0)), B=np.zeros((0, K.shape[1])),
                                 C=np.zeros((K.shape[0], 0)), D=-K)


def zero_compensator(n_inputs: int, n_outputs: int) -> StateSpaceCompensator:
    """The absent compensator (``G_xi = 0`` of the flight example)."""
    return StateSpaceCompensator(A=np.zeros((0, 0)), B=np.zeros((0, n_inputs)),
                                 C=np.zeros((n_outputs, 0)), D=np.zeros((n_outputs, n_inputs)))


class NominalController:
    """The existing linear controller: ``u0 = u_xi + u_phi`` (Eq. 10).

    Parameters
    ----------
    C1 : array, shape (k, n)
        Selects the controlled output ``y_phi = C1 x`` (Eq. 4).
    C2 : array, shape (l, n)
        Selects the inner-loop measurement ``y_xi = C2 x``.
    inner, outer : StateSpaceCompensator
        ``G_xi`` (inputs ``l``) and ``G_phi`` (inputs ``k``).

    The two compensators are stacked into one state ``c = [xi, phi]`` with
    input ``v = [y_xi, y_c - y_phi]``; the run-time state lives in the controller's
    workspace (:mod:`controllers.augmented`), this object is the design.
    """

    def __init__(self, C1, C2, inner: StateSpaceCompensator, outer: StateSpaceCompensator):
        self.C1 = _as_matrix(C1)
        self.C2 = _as_matrix(C2)
        self.inner = inner
        self.outer = outer
        if inner.n_outputs != outer.n_outputs:
            raise ValueError("inner and outer compensators must drive the same number of controls")
        if inner.n_inputs != self.C2.shape[0] or outer.n_inputs != self.C1.shape[0]:
            raise ValueError("compensator inputs must match the rows of C2 (inner) and C1 (outer)")
        self.n_controls = inner.n_outputs
        p, q = inner.n_states, outer.n_states
        l, k = inner.n_inputs, outer.n_inputs
        self.Cc = np.hstack([inner.C, outer.C])
        self.Dc = np.hstack([inner.D, outer.D])
        A = np.zeros((p + q, p + q))
        B = np.zeros((p + q, l + k))
        A[:p, :p], A[p:, p:] = inner.A, outer.A
        B[:p, :l], B[p:, l:] = inner.B, outer.B
        self.A_c, self.B_c = A, B

    @property
    def n_states(self) -> int:
        """``p + q``: compensator states."""
        return self.A_c.shape[0]

    def discretize(self, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """``(Ad, Bd)`` of ``c[k+1] = Ad c[k] + Bd v[k]``: exact zero-order hold of the stacked
        compensators (identity and zeros when they have no states)."""
        return zoh_discretize(self.A_c, self.B_c, dt_s)
