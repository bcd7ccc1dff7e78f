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
The step is compiled with numba: it runs hundreds of thousands of times per sweep.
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

    def as_array(self) -> np.ndarray:
        """Packed for the compiled step, in the order of :data:`_G`."""
        return np.array([self.gamma1, self.gamma2, self.lambda1, self.lambda2, self.k_z, self.k_v,
                         self.z_bar, self.activation_potential, self.zeta_epsilon,
                         float(self.learning), float(self.robust)])


# Index of each gain in NNGains.as_array().
_G1, _G2, _L1, _L2, _KZ, _KV, _ZBAR, _A, _EPS, _LEARN, _ROBUST = range(11)


@numba.njit(cache=True)
def frobenius_norm(W1, W2):
    """``||Z||_F`` of Eq. (32)."""
    return np.sqrt(np.sum(W1 * W1) + np.sum(W2 * W2))


@numba.njit(cache=True)
def hidden_layer(W1, xbar, a, sigma):
    """Eq. (30): fill ``sigma[1:] = sigma0(W1' xbar)`` (``sigma[0]`` is the bias ``b_w``); return ``W1' xbar``."""
    w = xbar @ W1
    sigma[1:] = 1.0 / (1.0 + np.exp(-a * w))
    return w


@numba.njit(cache=True)
def update_law(W1, W2, xbar, w, sigma, zeta, zeta_norm, g):
    """Eq. (34): ``(W1_dot, W2_dot)`` given ``w = W1' xbar`` and ``sigma = [b_w, sigma0(w)]``."""
    s = sigma[1:]
    ds = g[_A] * s * (1.0 - s)               # diagonal of sigma' (its bias row is zero)
    r = (W2[1:] @ zeta) * ds                 # (zeta W2' sigma')', shape (N_h,)
    sig_lin = sigma.copy()
    sig_lin[1:] -= ds * w                    # sigma - sigma' W1' xbar
    W1_dot = -g[_G1] * (np.outer(xbar, r) + g[_L1] * zeta_norm * W1)
    W2_dot = -g[_G2] * (np.outer(sig_lin, zeta) + g[_L2] * zeta_norm * W2)
    return W1_dot, W2_dot


@numba.njit(cache=True)
def nn_step(W1, W2, PB, e, xbar, g, dt, sigma, u_ad, nu_r, zeta):
    """One controller step: ``u_ad``, ``nu_r``, ``zeta`` from ``W[k]`` (written in place),
    then ``W[k+1] = W[k] + dt W_dot[k]`` (in place)."""
    w = hidden_layer(W1, xbar, g[_A], sigma)
    u_ad[:] = sigma @ W2                                          # Eq. (29)
    zeta[:] = e @ PB                                              # Eq. (33)
    zeta_norm = np.sqrt(np.sum(zeta * zeta))
    if g[_ROBUST] != 0.0:                                         # Eq. (31)
        e_norm = np.sqrt(np.sum(e * e))
        if g[_EPS] > 0.0:
            unit = 1.0 / np.sqrt(zeta_norm * zeta_norm + g[_EPS] * g[_EPS])
        elif zeta_norm > 0.0:
            unit = 1.0 / zeta_norm
        else:
            unit = 0.0                                            # zeta = 0: no direction
        z_norm = frobenius_norm(W1, W2)                           # Eq. (32)
        nu_r[:] = (g[_KZ] * (z_norm + g[_ZBAR]) * e_norm * unit + g[_KV]) * zeta
    else:
        nu_r[:] = 0.0
    if g[_LEARN] != 0.0:                                          # Eq. (34), forward Euler
        W1_dot, W2_dot = update_law(W1, W2, xbar, w, sigma, zeta, zeta_norm, g)
        W1 += dt * W1_dot
        W2 += dt * W2_dot


class NeuralNetAugmentation:
    """The adaptive element: ``u_ad`` (Eq. 29), ``nu_r`` (Eq. 31) and the update law (Eq. 34).

    Parameters
    ----------
    W1 : (N_in, N_h) initial input-layer weights (row 0 multiplies the input bias)
    W2 : (N_h + 1, m) initial output-layer weights (row 0 multiplies the hidden bias)
    PB : (n_z, m) ``P B_Delta``, so that ``zeta = e' PB`` (Eq. 33)
    gains : NNGains
    dt_s : step of the Euler integration of Eq. (34)
    hidden_bias : ``b_w``
    """

    def __init__(self, W1: np.ndarray, W2: np.ndarray, PB: np.ndarray, gains: NNGains,
                 dt_s: float, hidden_bias: float = 1.0):
        self.W1 = np.array(W1, dtype=float)
        self.W2 = np.array(W2, dtype=float)
        self.PB = np.ascontiguousarray(PB, dtype=float)
        self.gains = gains
        self._g = gains.as_array()
        self.dt_s = float(dt_s)
        n_in, n_h = self.W1.shape
        if self.W2.shape[0] != n_h + 1:
            raise ValueError(f"W2 needs {n_h + 1} rows (hidden neurons + bias), has {self.W2.shape[0]}")
        self._W1_0, self._W2_0 = self.W1.copy(), self.W2.copy()
        m = self.W2.shape[1]
        self.sigma = np.empty(n_h + 1)
        self.sigma[0] = hidden_bias
        self.u_ad = np.zeros(m)
        self.nu_r = np.zeros(m)
        self.zeta = np.zeros(m)

    @property
    def n_inputs(self) -> int:
        return self.W1.shape[0]

    def reset(self) -> None:
        self.W1[:] = self._W1_0
        self.W2[:] = self._W2_0
        self.u_ad[:] = 0.0
        self.nu_r[:] = 0.0
        self.zeta[:] = 0.0

    def weight_norm(self) -> float:
        """``||Z||_F`` of Eq. (32)."""
        return float(frobenius_norm(self.W1, self.W2))

    def step(self, e: np.ndarray, xbar: np.ndarray) -> None:
        """Set :attr:`u_ad`, :attr:`nu_r`, :attr:`zeta` from ``W[k]``, then advance ``W``.

        Parameters
        ----------
        e : (n_z,) tracking error ``z_m - z``  (Eq. 17)
        xbar : (N_in,) NN input, bias first (Assumption 4)
        """
        nn_step(self.W1, self.W2, self.PB, e, xbar, self._g, self.dt_s,
                self.sigma, self.u_ad, self.nu_r, self.zeta)


def weight_derivatives(W1, W2, xbar, zeta, gains: NNGains, hidden_bias: float = 1.0):
    """Right-hand sides of Eq. (34) for given weights, input and ``zeta`` (analysis, tests).

    Returns ``(W1_dot, W2_dot)``, computed by the same compiled code as the controller step.
    """
    zeta = np.atleast_1d(np.asarray(zeta, dtype=float))
    W1, W2, xbar = (np.ascontiguousarray(a, dtype=float) for a in (W1, W2, xbar))
    sigma = np.empty(W1.shape[1] + 1)
    sigma[0] = hidden_bias
    g = gains.as_array()
    w = hidden_layer(W1, xbar, g[_A], sigma)
    return update_law(W1, W2, xbar, w, sigma, zeta, float(np.linalg.norm(zeta)), g)


def initial_weights(n_inputs: int, n_hidden: int, n_outputs: int, seed: int,
                    w1_scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Seeded initial weights: ``W1 ~ U(-w1_scale, w1_scale)`` (breaks the symmetry of
    the hidden neurons; identical neurons would stay identical under Eq. 34), ``W2 = 0``
    (so ``u_ad = 0`` at the start)."""
    rng = np.random.default_rng(seed)
    W1 = rng.uniform(-w1_scale, w1_scale, size=(n_inputs, n_hidden))
    W2 = np.zeros((n_hidden + 1, n_outputs))
    return W1, W2
