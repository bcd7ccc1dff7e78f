"""The online NN augmentation, Eqs. (29)-(34), with e-modification.

Sign conventions (READING.md, checked against ``V = 1/2 e'Pe + 1/2 tr(W~' G^-1 W~)``)::

    e     = z_m - z                                   (17)
    u     = u0 - u_c,   u_c = u_ad - nu_r             (19)
    e_dot = A_hat e + B_Delta (u_c - Delta)           (21)

Network (single hidden layer, bias terms ``b_v`` on the input, ``b_w`` on the
hidden layer; ``N_in`` inputs including the bias, ``N_h`` hidden neurons, ``m``
outputs)::

    u_ad      = W2' sigma(W1' xbar)                  (29)  W1: (N_in, N_h), W2: (N_h+1, m)
    sigma0(w) = 1 / (1 + exp(-a w))                  (30)  sigma = [b_w, sigma0(W1' xbar)]
    nu_r      = K_z (||Z||_F + Zbar) zeta/||zeta|| ||e|| + K_v zeta     (31)
    Z         = blockdiag(W1, W2)                    (32)  ||Z||_F^2 = ||W1||_F^2 + ||W2||_F^2
    zeta      = e' P B_Delta                         (33)  (1, m)
    W1_dot = -G1 [ xbar zeta W2' sigma' + l1 ||zeta|| W1 ]             (34)
    W2_dot = -G2 [ (sigma - sigma' W1' xbar) zeta + l2 ||zeta|| W2 ]   (34, READING.md form)

``zeta/||zeta||`` is undefined at ``zeta = 0``; it is evaluated as
``zeta / sqrt(||zeta||^2 + eps^2)`` with ``eps = zeta_epsilon`` (>= 0): with
``eps = 0`` it is the exact unit vector and is taken as 0 at ``zeta = 0``;
``eps > 0`` smooths the switch (a boundary layer of width ~eps).

The weights are integrated by forward Euler at the controller step ``dt_s``:
the output at step k uses ``W[k]``, and ``W[k+1] = W[k] + dt W_dot[k]``.

Each equation is one small compiled function on plain arrays (written in place,
allocation-free): the controller step of :mod:`controllers.augmented` calls them
in the order of the paper.  The plain-numpy transcription that tests check them
against is :mod:`controllers.reference`.  To step through them in a debugger,
run with ``NUMBA_DISABLE_JIT=1`` (every function here is then ordinary Python).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np


@dataclass(frozen=True)
class NNGains:
    """Adaptation and robustifying gains (Tables 1 and 2 of the paper).

    gamma1, gamma2 : learning rates of W1 and W2 (scalar Gamma = gamma I)
    lambda1, lambda2 : e-modification gains
    k_z, k_v : robustifying-term gains of Eq. (31)
    z_bar : bound on the ideal weights, ``||Z*||_F <= Zbar``
    activation_potential : ``a`` of Eq. (30)
    zeta_epsilon : smoothing of ``zeta/||zeta||`` (0 = exact)
    learning : integrate Eq. (34) (False freezes the weights at their initial values)
    robust : add ``nu_r`` of Eq. (31) (False sets it to zero)
    """

    gamma1: float
    gamma2: float
    lambda1: float
    lambda2: float
    k_z: float
    k_v: float
    z_bar: float
    activation_potential: float
    zeta_epsilon: float = 0.0
    learning: bool = True
    robust: bool = True


@numba.njit(cache=True, inline="always")
def frobenius_norm(W1, W2):
    """``||Z||_F`` of Eq. (32)."""
    acc = 0.0
    for W in (W1, W2):
        for i in range(W.shape[0]):
            for j in range(W.shape[1]):
                acc += W[i, j] * W[i, j]
    return np.sqrt(acc)


@numba.njit(cache=True, inline="always")
def hidden_layer(W1, xbar, a, w, sigma):
    """Eq. (30), in place: ``w = W1' xbar`` and ``sigma = [b_w, sigma0(w)]`` (``sigma[0]`` kept)."""
    n_in, n_h = W1.shape
    for j in range(n_h):
        acc = 0.0
        for i in range(n_in):
            acc += W1[i, j] * xbar[i]
        w[j] = acc
        sigma[j + 1] = 1.0 / (1.0 + np.exp(-a * acc))


@numba.njit(cache=True, inline="always")
def network_output(W2, sigma, u_ad):
    """Eq. (29), in place: ``u_ad = W2' sigma``."""
    for k in range(u_ad.size):
        acc = 0.0
        for j in range(sigma.size):
            acc += sigma[j] * W2[j, k]
        u_ad[k] = acc


@numba.njit(cache=True, inline="always")
def error_projection(e, PB, zeta):
    """Eq. (33), in place: ``zeta = e' P B_Delta``; returns ``||zeta||``."""
    norm2 = 0.0
    for k in range(zeta.size):
        acc = 0.0
        for i in range(e.size):
            acc += e[i] * PB[i, k]
        zeta[k] = acc
        norm2 += acc * acc
    return np.sqrt(norm2)


@numba.njit(cache=True, inline="always")
def robustifying_term(e, zeta, zeta_norm, Z_norm, k_z, k_v, z_bar, eps, nu_r):
    """Eq. (31), in place: ``nu_r = K_z (||Z|| + Zbar) ||e|| zeta/||zeta|| + K_v zeta``.

    ``zeta/||zeta||`` is ``zeta / sqrt(||zeta||^2 + eps^2)``; with ``eps = 0`` it is
    the exact unit vector, taken as 0 at ``zeta = 0`` (no direction to push in).
    """
    e_norm = 0.0
    for v in e:
        e_norm += v * v
    e_norm = np.sqrt(e_norm)
    if eps > 0.0:
        unit = 1.0 / np.sqrt(zeta_norm * zeta_norm + eps * eps)
    elif zeta_norm > 0.0:
        unit = 1.0 / zeta_norm
    else:
        unit = 0.0
    gain = k_z * (Z_norm + z_bar) * e_norm * unit + k_v
    for k in range(zeta.size):
        nu_r[k] = gain * zeta[k]


@numba.njit(cache=True, inline="always")
def weight_update(W1, W2, xbar, w, sigma, zeta, zeta_norm, gamma1, gamma2, lambda1, lambda2,
                  a, dt):
    """``W <- W + dt W_dot`` with Eq. (34), in place::

        W1_dot = -G1 [ xbar (zeta W2' sigma') + l1 ||zeta|| W1 ]
        W2_dot = -G2 [ (sigma - sigma' W1' xbar) zeta + l2 ||zeta|| W2 ]

    ``sigma' = d sigma / dw``: ``diag(a s (1 - s))`` below a zero row for the bias,
    ``w = W1' xbar`` and ``sigma`` from :func:`hidden_layer` at the current weights.
    W1 is updated first, from the current W2, so both use the weights of step k.
    """
    n_in, n_h = W1.shape
    m = W2.shape[1]
    k1, k2 = dt * gamma1, dt * gamma2
    e1, e2 = lambda1 * zeta_norm, lambda2 * zeta_norm
    for j in range(n_h):
        s = sigma[j + 1]
        r = 0.0
        for k in range(m):
            r += W2[j + 1, k] * zeta[k]
        r *= a * s * (1.0 - s)                       # (zeta W2' sigma')_j
        for i in range(n_in):
            W1[i, j] -= k1 * (xbar[i] * r + e1 * W1[i, j])
    for k in range(m):                               # bias row: sigma'[0, :] = 0
        W2[0, k] -= k2 * (sigma[0] * zeta[k] + e2 * W2[0, k])
    for j in range(n_h):
        s = sigma[j + 1]
        lin = s - a * s * (1.0 - s) * w[j]           # (sigma - sigma' W1' xbar)_{j+1}
        for k in range(m):
            W2[j + 1, k] -= k2 * (lin * zeta[k] + e2 * W2[j + 1, k])


@dataclass(frozen=True)
class NeuralNetAugmentation:
    """The adaptive element as designed: initial weights, ``P B_Delta`` and gains.

    It holds no run-time state: the weights a run moves live in the controller's
    workspace (:class:`controllers.augmented.AugmentedLinearController`), which
    starts from these.

    Parameters
    ----------
    W1 : (N_in, N_h) initial input-layer weights (row 0 multiplies the input bias)
    W2 : (N_h + 1, m) initial output-layer weights (row 0 multiplies the hidden bias)
    PB : (n_z, m) ``P B_Delta``, so that ``zeta = e' PB`` (Eq. 33)
    gains : NNGains
    hidden_bias : ``b_w``
    """

    W1: np.ndarray
    W2: np.ndarray
    PB: np.ndarray
    gains: NNGains
    hidden_bias: float = 1.0

    def __post_init__(self):
        n_in, n_h = np.shape(self.W1)
        if np.shape(self.W2)[0] != n_h + 1:
            raise ValueError(f"W2 needs {n_h + 1} rows (hidden neurons + bias), has {np.shape(self.W2)[0]}")
        if np.shape(self.PB)[1] != np.shape(self.W2)[1]:
            raise ValueError(f"PB has {np.shape(self.PB)[1]} columns, W2 {np.shape(self.W2)[1]}: "
                             "one per control")

    @property
    def n_inputs(self) -> int:
        return np.shape(self.W1)[0]

    @property
    def n_hidden(self) -> int:
        return np.shape(self.W1)[1]

    @property
    def n_outputs(self) -> int:
        return np.shape(self.W2)[1]


def weight_derivatives(W1, W2, xbar, zeta, gains: NNGains, hidden_bias: float = 1.0):
    """Right-hand sides of Eq. (34) for given weights, input and ``zeta`` (analysis, tests).

    Returns ``(W1_dot, W2_dot)``, from the same compiled update as the controller step
    (one Euler step of unit length applied to copies of the weights).
    """
    zeta = np.atleast_1d(np.asarray(zeta, dtype=float))
    W1, W2, xbar = (np.ascontiguousarray(a, dtype=float) for a in (W1, W2, xbar))
    w = np.empty(W1.shape[1])
    sigma = np.empty(W1.shape[1] + 1)
    sigma[0] = hidden_bias
    g = gains
    hidden_layer(W1, xbar, g.activation_potential, w, sigma)
    W1_next, W2_next = W1.copy(), W2.copy()
    weight_update(W1_next, W2_next, xbar, w, sigma, zeta, float(np.linalg.norm(zeta)),
                  g.gamma1, g.gamma2, g.lambda1, g.lambda2, g.activation_potential, 1.0)
    return W1_next - W1, W2_next - W2


def initial_weights(n_inputs: int, n_hidden: int, n_outputs: int, seed: int,
                    w1_scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Seeded initial weights: ``W1 ~ U(-w1_scale, w1_scale)`` (breaks the symmetry of
    the hidden neurons; identical neurons would stay identical under Eq. 34), ``W2 = 0``
    (so ``u_ad = 0`` at the start)."""
    rng = np.random.default_rng(seed)
    W1 = rng.uniform(-w1_scale, w1_scale, size=(n_inputs, n_hidden))
    W2 = np.zeros((n_hidden + 1, n_outputs))
    return W1, W2
