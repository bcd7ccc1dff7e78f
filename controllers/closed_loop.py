"""The nominal closed loop of Eqs. (11)-(14), its response model (15)-(16), and
the contraction measure of Eq. (25).

With ``z = [xi, phi, x]`` (inner-compensator, outer-compensator, plant states)::

    z_dot = A_hat z + B_hat y_c + B_Delta Delta(x, u)      (13)
    y_phi = C z                                             (14)

    A_hat = [[A_xi,     0,        B_xi C2                      ],
             [0,        A_phi,   -B_phi C1                     ],
             [B C_xi,   B C_phi,  A + B (D_xi C2 - D_phi C1)   ]]
    B_hat = [0; B_phi; B D_phi],   B_Delta = [0; 0; B],   C = [0, 0, C1]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from controllers.design_memo import memo_arrays
from controllers.linear import StateSpaceCompensator, zoh_discretize


@dataclass(frozen=True)
class ClosedLoopModel:
    """Matrices of Eqs. (13)-(14); ``z = [xi (p), phi (q), x (n)]``."""

    A_hat: np.ndarray
    B_hat: np.ndarray
    B_delta: np.ndarray
    C: np.ndarray
    n_xi: int
    n_phi: int
    n_x: int

    @property
    def n_z(self) -> int:
        return self.A_hat.shape[0]

    @property
    def n_commands(self) -> int:
        """``k``: commands ``y_c`` and controlled outputs ``y_phi``."""
        return self.C.shape[0]

    def is_hurwitz(self) -> bool:
        """Assumption 2 of the theorem: every eigenvalue of ``A_hat`` in the open left half-plane."""
        return not self.unstable_eigenvalues().size

    def unstable_eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``A_hat`` (Eq. 11) with real part >= 0 (empty when Hurwitz)."""
        ev = np.linalg.eigvals(self.A_hat)
        return ev[ev.real >= 0.0]


def assemble_closed_loop(A, B, C1, C2, inner: StateSpaceCompensator,
                         outer: StateSpaceCompensator) -> ClosedLoopModel:
    """Build ``A_hat, B_hat, B_Delta, C`` of Eq. (11) for any dimensions.

    Parameters
    ----------
    A : (n, n), B : (n, m)   the linear design plant, Eq. (2)
    C1 : (k, n)              controlled output ``y_phi``
    C2 : (l, n)              inner-loop measurement ``y_xi``
    inner : ``G_xi`` with ``l`` inputs and ``m`` outputs (may have no states)
    outer : ``G_phi`` with ``k`` inputs and ``m`` outputs

    Raises
    ------
    ValueError
        If ``A_hat`` or ``B_hat`` has an entry that is no finite number: gains (or a plant)
        beyond double precision, which every analysis of the loop would then refuse with
        numpy's "Array must not contain infs or NaNs".
    """
    A, B = np.atleast_2d(A).astype(float), np.atleast_2d(B).astype(float)
    C1, C2 = np.atleast_2d(C1).astype(float), np.atleast_2d(C2).astype(float)
    n, m = B.shape
    p, q, k = inner.n_states, outer.n_states, C1.shape[0]
    N = p + q + n
    # an overflow is refused below, with the loop named, not warned of by numpy first
    with np.errstate(over="ignore", invalid="ignore"):
        A_hat = np.zeros((N, N))
        xi, ph, xx = slice(0, p), slice(p, p + q), slice(p + q, N)
        A_hat[xi, xi] = inner.A
        A_hat[xi, xx] = inner.B @ C2
        A_hat[ph, ph] = outer.A
        A_hat[ph, xx] = -outer.B @ C1
        A_hat[xx, xi] = B @ inner.C
        A_hat[xx, ph] = B @ outer.C
        A_hat[xx, xx] = A + B @ (inner.D @ C2 - outer.D @ C1)
        B_hat = np.zeros((N, k))
        B_hat[ph] = outer.B
        B_hat[xx] = B @ outer.D
        B_delta = np.zeros((N, m))
        B_delta[xx] = B
        C = np.zeros((k, N))
        C[:, xx] = C1
    if not (np.isfinite(A_hat).all() and np.isfinite(B_hat).all()):
        raise ValueError("the design closed loop A_hat, B_hat of Eq. (11) overflows (an entry is no "
                         "finite number): the controller's gains, on this plant, are beyond double "
                         f"precision ({_largest(inner, outer)})")
    return ClosedLoopModel(A_hat, B_hat, B_delta, C, p, q, n)


def _largest(*compensators: StateSpaceCompensator) -> str:
    """The largest magnitude of an entry of the compensators' matrices, in words."""
    with np.errstate(all="ignore"):
        largest = max(float(np.max(np.abs(M), initial=0.0)) for c in compensators for M in (c.A, c.B, c.C, c.D))
    return (f"largest gain entry {largest:.3g}" if np.isfinite(largest)
            else "a gain entry itself overflows, e.g. a product of two gains")


@memo_arrays
def lyapunov_p(A_hat: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Solve ``A_hat^T P + P A_hat + Q = 0`` for the positive-definite ``P`` (an earlier
    result for the same arguments is reused: :mod:`controllers.design_memo`).

    Raises
    ------
    ValueError
        If ``A_hat`` is not Hurwitz or ``Q`` is not positive definite (no such ``P``).
    """
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    if np.any(np.linalg.eigvalsh(0.5 * (Q + Q.T)) <= 0.0):
        raise ValueError("Q must be symmetric positive definite")
    if np.any(np.linalg.eigvals(A_hat).real >= 0.0):
        raise ValueError("A_hat is not Hurwitz: the Lyapunov equation has no positive-definite solution")
    # scipy solves A X + X A^H = Q', so pass A_hat^T and -Q.
    P = solve_continuous_lyapunov(A_hat.T, -Q)
    return 0.5 * (P + P.T)


def response_model_zoh(model: ClosedLoopModel, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """The desired closed-loop response, Eqs. (15)-(16), as ``z_m[k+1] = Ad z_m[k] + Bd y_c[k]``.

    The exact zero-order-hold discretisation of ``z_m_dot = A_hat z_m + B_hat y_c`` at
    ``dt_s`` (the command held over the step, as the controller sees it); ``y_m = C z_m``.
    """
    return zoh_discretize(model.A_hat, model.B_hat, dt_s)


def contraction_measure(B, f_u) -> float:
    """Eq. (25): ``|| (B^T B)^-1 B^T (f_u - B) ||`` (Euclidean / spectral norm).

    The fixed-point problem of Eq. (22) has a solution when this is below 1.
    For one control input this is ``|b^T f_u / ||b||^2 - 1|``, so it is below 1
    exactly when ``0 < b^T f_u / ||b||^2 < 2`` (Eq. 27).

    Parameters
    ----------
    B : (n, m)   the design model's control matrix
    f_u : (n, m) the true plant's control Jacobian ``df/du``
    """
    B = np.atleast_2d(np.asarray(B, dtype=float))
    f_u = np.atleast_2d(np.asarray(f_u, dtype=float))
    if B.shape[0] == 1 and B.shape[1] > 1:  # a row given for a column vector
        B, f_u = B.T, f_u.T
    M = np.linalg.solve(B.T @ B, B.T @ (f_u - B))
    return float(np.linalg.norm(M, 2))


def control_power_ratio(b, f_u) -> float:
    """Eq. (27): ``b^T f_u / ||b||^2`` for a single control input (must lie in (0, 2))."""
    b = np.ravel(np.asarray(b, dtype=float))
    f_u = np.ravel(np.asarray(f_u, dtype=float))
    return float(b @ f_u / (b @ b))
