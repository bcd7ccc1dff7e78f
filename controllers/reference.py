"""A plain-numpy transcription of the augmented controller step: the reference the compiled
step (:mod:`controllers.augmented`) is tested against.

It shares no code with the compiled path: it assembles ``A_hat``/``B_hat`` of
Eq. (11) itself, discretises with :func:`scipy.signal.cont2discrete`, and writes
every equation as one numpy expression, slowly and obviously.  It is also the
path to read, or to step through in a debugger, when a compiled run surprises
you (or run the compiled one with ``NUMBA_DISABLE_JIT=1``).

Shapes: ``n`` plant states, ``k`` commands, ``l`` inner-loop measurements,
``p``/``q`` inner/outer compensator states, ``m`` controls, ``N_h`` hidden
neurons; ``z = [xi (p), phi (q), x (n)]``.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import cont2discrete


def _zoh(A, B, dt_s):
    if A.shape[0] == 0:
        return A.copy(), B.copy()
    Ad, Bd, *_ = cont2discrete((A, B, np.zeros((0, A.shape[0])), np.zeros((0, B.shape[1]))),
                               dt_s, method="zoh")
    return Ad, Bd


class ReferenceController:
    """The controller of Fig. 2 / Eq. (19), one numpy expression per equation.

    Parameters
    ----------
    A, B : design plant of Eq. (2), (n, n) and (n, m)
    C1, C2 : (k, n) controlled output, (l, n) inner-loop measurement
    inner, outer : ``(A, B, C, D)`` of ``G_xi`` (Eqs. 6-7) and ``G_phi`` (Eqs. 8-9)
    dt_s : step, s
    nn : dict or None
        ``W1`` (N_in, N_h), ``W2`` (N_h+1, m), ``PB`` (n_z, m), ``gains``
        (:class:`controllers.nn_augmentation.NNGains`), ``scale`` (N_in,) multipliers
        of the Assumption 4 inputs, ``hidden_bias``.
    G_x, G_u : optional static plant-input map ``u_p = G_x x + G_u u``
    """

    def __init__(self, A, B, C1, C2, inner, outer, dt_s, nn=None, G_x=None, G_u=None):
        A_xi, B_xi, C_xi, D_xi = (np.atleast_2d(np.asarray(a, dtype=float)) for a in inner)
        A_ph, B_ph, C_ph, D_ph = (np.atleast_2d(np.asarray(a, dtype=float)) for a in outer)
        n, m = np.shape(B)
        p, q, k = A_xi.shape[0] if A_xi.size else 0, A_ph.shape[0] if A_ph.size else 0, np.shape(C1)[0]
        l = np.shape(C2)[0]
        A_xi, B_xi, C_xi = A_xi.reshape(p, p), B_xi.reshape(p, l), C_xi.reshape(m, p)
        A_ph, B_ph, C_ph = A_ph.reshape(q, q), B_ph.reshape(q, k), C_ph.reshape(m, q)
        self.C1, self.C2 = np.asarray(C1, dtype=float), np.asarray(C2, dtype=float)
        self.D_xi, self.D_ph, self.C_xi, self.C_ph = D_xi, D_ph, C_xi, C_ph
        self.p, self.q, self.n = p, q, n
        # Eq. (11), written out in blocks.
        A_hat = np.block([
            [A_xi, np.zeros((p, q)), B_xi @ self.C2],
            [np.zeros((q, p)), A_ph, -B_ph @ self.C1],
            [B @ C_xi, B @ C_ph, A + B @ (D_xi @ self.C2 - D_ph @ self.C1)]])
        B_hat = np.vstack([np.zeros((p, k)), B_ph, B @ D_ph])
        self.C_m = np.hstack([np.zeros((k, p + q)), self.C1])
        self.Ad_m, self.Bd_m = _zoh(A_hat, B_hat, dt_s)
        self.Ad_xi, self.Bd_xi = _zoh(A_xi, B_xi, dt_s)
        self.Ad_ph, self.Bd_ph = _zoh(A_ph, B_ph, dt_s)
        self.dt_s = dt_s
        self.nn = nn
        self.G_x, self.G_u = G_x, G_u
        self.xi, self.phi = np.zeros(p), np.zeros(q)
        self.z_m = np.zeros(p + q + n)
        if nn is not None:
            self.W1, self.W2 = np.array(nn["W1"], dtype=float), np.array(nn["W2"], dtype=float)
        self.u_ad = np.zeros(m)

    def reset(self, x):
        self.xi[:], self.phi[:] = 0.0, 0.0
        self.z_m = np.concatenate([self.xi, self.phi, x])
        self.u_ad = np.zeros_like(self.u_ad)
        if self.nn is not None:
            self.W1, self.W2 = np.array(self.nn["W1"], dtype=float), np.array(self.nn["W2"], dtype=float)

    def step(self, x, y_c, y_c_dot):
        """Return ``(u_plant, signals)`` for this step and advance every state to k+1.

        ``signals`` is a dict: ``u0, u_ad, nu_r, u, y_m, e, z_m, zeta, Z_norm, W2``
        (the values the step used, before the weights move).
        """
        y_xi = self.C2 @ x
        e_phi = y_c - self.C1 @ x
        u0 = (self.C_xi @ self.xi + self.D_xi @ y_xi) + (self.C_ph @ self.phi + self.D_ph @ e_phi)  # (10)
        z = np.concatenate([self.xi, self.phi, x])
        e = self.z_m - z                                                       # (17)
        sig = {"u0": u0, "y_m": self.C_m @ self.z_m, "e": e, "z_m": self.z_m.copy(),
               "u_ad": np.zeros_like(u0), "nu_r": np.zeros_like(u0), "zeta": None,
               "Z_norm": 0.0, "W2": None}
        u = u0.copy()
        if self.nn is not None:
            g = self.nn["gains"]
            W1, W2 = self.W1, self.W2
            Z_norm = np.sqrt(np.sum(W1 ** 2) + np.sum(W2 ** 2))                # (32)
            xbar = np.concatenate([[1.0], z, y_c, y_c_dot, self.u_ad, [Z_norm]]) * self.nn["scale"]
            a = g.activation_potential
            s = 1.0 / (1.0 + np.exp(-a * (W1.T @ xbar)))                       # (30)
            sigma = np.concatenate([[self.nn["hidden_bias"]], s])
            u_ad = W2.T @ sigma                                                # (29)
            zeta = e @ self.nn["PB"]                                           # (33)
            zn = np.linalg.norm(zeta)
            if g.robust:
                unit = (zeta / np.sqrt(zn ** 2 + g.zeta_epsilon ** 2) if g.zeta_epsilon > 0
                        else (zeta / zn if zn > 0 else np.zeros_like(zeta)))
                nu_r = g.k_z * (Z_norm + g.z_bar) * np.linalg.norm(e) * unit + g.k_v * zeta  # (31)
            else:
                nu_r = np.zeros_like(zeta)
            u = u0 - (u_ad - nu_r)                                             # (19)
            sig.update(u_ad=u_ad, nu_r=nu_r, zeta=zeta, Z_norm=Z_norm, W2=W2.copy())
            if g.learning:                                                     # (34), forward Euler
                sigma_prime = np.vstack([np.zeros(len(s)), np.diag(a * s * (1.0 - s))])
                W1_dot = -g.gamma1 * (np.outer(xbar, zeta @ W2.T @ sigma_prime) + g.lambda1 * zn * W1)
                W2_dot = -g.gamma2 * (np.outer(sigma - sigma_prime @ W1.T @ xbar, zeta)
                                      + g.lambda2 * zn * W2)
                self.W1, self.W2 = W1 + self.dt_s * W1_dot, W2 + self.dt_s * W2_dot
            self.u_ad = u_ad
        sig["u"] = u
        u_plant = u if self.G_x is None else self.G_x @ x + self.G_u @ u
        # compensators (6)-(9) and response model (15), each by its own ZOH, to k+1
        self.xi = self.Ad_xi @ self.xi + self.Bd_xi @ y_xi
        self.phi = self.Ad_ph @ self.phi + self.Bd_ph @ e_phi
        self.z_m = self.Ad_m @ self.z_m + self.Bd_m @ y_c
        return u_plant, sig
