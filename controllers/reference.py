"""A plain-numpy transcription of the augmented controller step and of every adaptive law:
the reference the compiled step (:mod:`controllers.augmented`, :mod:`controllers.adaptive`)
is tested against, and the place to start reading.

It shares no code with the compiled path: it assembles ``A_hat``/``B_hat`` of
Eq. (11) itself, discretises with :func:`scipy.signal.cont2discrete`, and writes
every equation as one numpy expression, slowly and obviously.  It is also the
path to read, or to step through in a debugger, when a compiled run surprises
you (or run the compiled one with ``NUMBA_DISABLE_JIT=1``).

Shapes: ``n`` plant states, ``k`` commands, ``l`` inner-loop measurements,
``p``/``q`` inner/outer compensator states, ``m`` controls, ``N_h`` hidden
neurons; ``z = [xi (p), phi (q), x (n)]``.  Signs as in the paper: ``e = z_m - z`` and
``u = u0 - (u_ad - u_r)``.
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


class ReferenceNN:
    """The paper's law, Eqs. (29)-(34), one numpy expression per equation.

    Parameters
    ----------
    W1 (N_in, N_h), W2 (N_h+1, m) : initial weights
    PB : (n_z, m) ``P B_Delta``
    gains : :class:`controllers.adaptive.sharma_calise.NNGains`
    scale : (N_in,) multipliers of the Assumption 4 inputs
    hidden_bias : ``b_w``
    dt_s : step, s
    """

    def __init__(self, W1, W2, PB, gains, scale, hidden_bias, dt_s):
        self.W1_0, self.W2_0 = np.array(W1, dtype=float), np.array(W2, dtype=float)
        self.PB, self.g, self.scale, self.b_w, self.dt_s = PB, gains, scale, hidden_bias, dt_s
        self.reset()

    def reset(self):
        self.W1, self.W2 = self.W1_0.copy(), self.W2_0.copy()
        self.u_ad = np.zeros(self.W2.shape[1])
        self.v_seen = []                      # |a W1' xbar| of every step (the slopes' range)

    def step(self, e, z, y_c, y_c_dot, u0):
        """``(u_ad, u_r, signals)``: signals ``[||Z||, zeta, W2 leading]`` (log order)."""
        g, W1, W2 = self.g, self.W1, self.W2
        Z_norm = np.sqrt(np.sum(W1 ** 2) + np.sum(W2 ** 2))                    # (32)
        xbar = np.concatenate([[1.0], z, y_c, y_c_dot, self.u_ad, [Z_norm]]) * self.scale
        a = g.activation_potential
        s = 1.0 / (1.0 + np.exp(-a * (W1.T @ xbar)))                           # (30)
        self.v_seen.append(np.abs(a * (W1.T @ xbar)))
        sigma = np.concatenate([[self.b_w], s])
        u_ad = W2.T @ sigma                                                    # (29)
        zeta = e @ self.PB                                                     # (33)
        zn = np.linalg.norm(zeta)
        if g.robust:
            unit = (zeta / np.sqrt(zn ** 2 + g.zeta_epsilon ** 2) if g.zeta_epsilon > 0
                    else (zeta / zn if zn > 0 else np.zeros_like(zeta)))
            nu_r = g.k_z * (Z_norm + g.z_bar) * np.linalg.norm(e) * unit + g.k_v * zeta  # (31)
        else:
            nu_r = np.zeros_like(zeta)
        n_w2 = min(4, W2.size)
        signals = np.concatenate([[Z_norm], zeta, W2.ravel()[:n_w2]])
        if g.learning:                                                         # (34), forward Euler
            sigma_prime = np.vstack([np.zeros(len(s)), np.diag(a * s * (1.0 - s))])
            W1_dot = -g.gamma1 * (np.outer(xbar, zeta @ W2.T @ sigma_prime) + g.lambda1 * zn * W1)
            W2_dot = -g.gamma2 * (np.outer(sigma - sigma_prime @ W1.T @ xbar, zeta)
                                  + g.lambda2 * zn * W2)
            self.W1, self.W2 = W1 + self.dt_s * W1_dot, W2 + self.dt_s * W2_dot
        self.u_ad = u_ad
        return u_ad, nu_r, signals


class ReferenceMRAC:
    """MRAC with projection, (M1)-(M6) of :mod:`controllers.adaptive.mrac`.

    Parameters
    ----------
    PB : (n_z, m) ``P B_Delta``
    gains : :class:`controllers.adaptive.mrac.MRACGains`
    phi : callable ``(z, y_c) -> Phi`` (N_phi,), the regressor
    Theta0 : (N_phi, m) initial estimate
    dt_s : step, s
    """

    def __init__(self, PB, gains, phi, Theta0, dt_s):
        self.PB, self.g, self.phi, self.Theta0, self.dt_s = PB, gains, phi, np.array(Theta0), dt_s
        p = gains.projection                                                   # None: no projection
        self.bound, self.tolerance = (0.0, 0.1) if p is None else (p.bound, p.tolerance)
        self.reset()

    def reset(self):
        self.Theta = self.Theta0.copy()

    def step(self, e, z, y_c, y_c_dot, u0):
        g, Theta, bound, eps = self.g, self.Theta, self.bound, self.tolerance
        Phi = self.phi(z, y_c)
        u_ad = Theta.T @ Phi                                                   # (M1)
        zeta = e @ self.PB                                                     # (M2)
        signals = np.concatenate([[np.linalg.norm(Theta)], zeta, Theta.ravel()[:min(4, Theta.size)]])
        if np.linalg.norm(e) > g.dead_zone:
            Y = -np.outer(Phi, zeta) - (g.sigma + g.e_modification * np.linalg.norm(zeta)) * Theta  # (M3)
            if bound > 0:
                for j in range(Y.shape[1]):                                   # (M5)-(M6)
                    th, y = Theta[:, j], Y[:, j]
                    f = ((1 + eps) * th @ th - bound ** 2) / (eps * bound ** 2)
                    grad = 2 * (1 + eps) * th / (eps * bound ** 2)
                    if f > 0 and y @ grad > 0:
                        Y[:, j] = y - np.outer(grad, grad) @ y * f / (grad @ grad)
            Theta = Theta + self.dt_s * g.gamma * Y                            # (M4)
            if bound > 0:                                                      # (M7)
                Theta = Theta * np.minimum(1.0, bound / np.linalg.norm(Theta, axis=0))
            self.Theta = Theta
        return u_ad, np.zeros_like(u_ad), signals


class ReferenceL1:
    """L1 adaptive augmentation, (L1)-(L5) of :mod:`controllers.adaptive.l1`.

    Parameters
    ----------
    A_hat, B_hat, B_delta : the Eq. (11) loop (the reference assembles its own)
    P : (n_z, n_z) the gradient form's Lyapunov matrix
    gains : :class:`controllers.adaptive.l1.L1Gains`
    dt_s : step, s
    """

    def __init__(self, A_hat, B_hat, B_delta, P, gains, dt_s):
        n = A_hat.shape[0]
        self.Ad, self.Phi = _zoh(A_hat, np.eye(n), dt_s)           # e^{AT}, int e^{At} dt
        self.B_hat, self.B_delta, self.P, self.dt_s = B_hat, B_delta, P, dt_s
        self.g, self.order = gains.adaptation, gains.filter.order
        w, N = gains.filter.bandwidth_rad_s, gains.filter.order
        A_f = -w * np.eye(N) + w * np.eye(N, k=-1)                 # C(s) = (w / (s + w))^N
        B_f = np.zeros((N, 1))
        B_f[0] = w
        self.Afd, self.Bfd = _zoh(A_f, B_f, dt_s)
        self.reset()

    def reset(self):
        m, N = self.B_delta.shape[1], self.order
        self.z_hat, self.sigma = None, np.zeros(self.Ad.shape[0])
        self.x_f = np.zeros((N, m))

    def step(self, e, z, y_c, y_c_dot, u0):
        g = self.g
        if self.z_hat is None:
            self.z_hat = z.copy()
        u_ad = self.x_f[-1]                                                    # (L5)
        z_t = self.z_hat - z                                                   # (L2)
        if g.type == "piecewise_constant":
            self.sigma = -np.linalg.solve(self.Phi, self.Ad @ z_t)             # (L3)
        else:
            y = -self.P @ z_t                                                  # (L3')
            s = self.sigma
            if g.bound:
                f = ((1 + g.tolerance) * s @ s - g.bound ** 2) / (g.tolerance * g.bound ** 2)
                if f > 0 and s @ y > 0:
                    y = y - s * (s @ y) * f / (s @ s)
            s = s + self.dt_s * g.gamma * y
            if g.bound and np.linalg.norm(s) > g.bound:
                s = s * g.bound / np.linalg.norm(s)
            self.sigma = s
        sigma_m = np.linalg.lstsq(self.B_delta, self.sigma, rcond=None)[0]    # (L4)
        signals = np.concatenate([[np.linalg.norm(self.sigma)], sigma_m, [np.linalg.norm(z_t)]])
        self.x_f = self.Afd @ self.x_f + self.Bfd @ sigma_m[None, :]
        self.z_hat = (self.Ad @ self.z_hat                                     # (L1), ZOH
                      + self.Phi @ (self.B_hat @ y_c - self.B_delta @ u_ad + self.sigma))
        return u_ad.copy(), np.zeros_like(u_ad), signals


class ReferenceController:
    """The controller of Fig. 2 / Eq. (19), one numpy expression per equation.

    Parameters
    ----------
    A, B : design plant of Eq. (2), (n, n) and (n, m)
    C1, C2 : (k, n) controlled output, (l, n) inner-loop measurement
    inner, outer : ``(A, B, C, D)`` of ``G_xi`` (Eqs. 6-7) and ``G_phi`` (Eqs. 8-9)
    dt_s : step, s
    law : :class:`ReferenceNN`, :class:`ReferenceMRAC`, :class:`ReferenceL1` or None (the baseline)
    G_x, G_u : optional static plant-input map ``u_p = G_x x + G_u u``
    """

    def __init__(self, A, B, C1, C2, inner, outer, dt_s, law=None, G_x=None, G_u=None):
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
        self.A_hat = np.block([
            [A_xi, np.zeros((p, q)), B_xi @ self.C2],
            [np.zeros((q, p)), A_ph, -B_ph @ self.C1],
            [B @ C_xi, B @ C_ph, A + B @ (D_xi @ self.C2 - D_ph @ self.C1)]])
        self.B_hat = np.vstack([np.zeros((p, k)), B_ph, B @ D_ph])
        self.B_delta = np.vstack([np.zeros((p + q, m)), B])
        self.C_m = np.hstack([np.zeros((k, p + q)), self.C1])
        self.Ad_m, self.Bd_m = _zoh(self.A_hat, self.B_hat, dt_s)
        self.Ad_xi, self.Bd_xi = _zoh(A_xi, B_xi, dt_s)
        self.Ad_ph, self.Bd_ph = _zoh(A_ph, B_ph, dt_s)
        self.dt_s = dt_s
        self.law = law
        self.G_x, self.G_u = G_x, G_u
        self.xi, self.phi = np.zeros(p), np.zeros(q)
        self.z_m = np.zeros(p + q + n)

    def reset(self, x):
        self.xi[:], self.phi[:] = 0.0, 0.0
        self.z_m = np.concatenate([self.xi, self.phi, x])
        if self.law is not None:
            self.law.reset()

    def step(self, x, y_c, y_c_dot):
        """Return ``(u_plant, signals)`` for this step and advance every state to k+1.

        ``signals`` is a dict: ``u0, u_ad, u_r, u, y_m, e, z_m, law`` (the values the step
        used, before the law's state moves; ``law`` the law's own logged signals).
        """
        y_xi = self.C2 @ x
        e_phi = y_c - self.C1 @ x
        u0 = (self.C_xi @ self.xi + self.D_xi @ y_xi) + (self.C_ph @ self.phi + self.D_ph @ e_phi)  # (10)
        z = np.concatenate([self.xi, self.phi, x])
        e = self.z_m - z                                                       # (17)
        if self.law is not None:
            u_ad, u_r, law_signals = self.law.step(e, z, y_c, y_c_dot, u0)
        else:
            u_ad, u_r, law_signals = np.zeros_like(u0), np.zeros_like(u0), np.zeros(0)
        u = u0 - (u_ad - u_r)                                                  # (19)
        sig = {"u0": u0, "y_m": self.C_m @ self.z_m, "e": e, "z_m": self.z_m.copy(),
               "u_ad": u_ad, "u_r": u_r, "u": u, "law": law_signals}
        u_plant = u if self.G_x is None else self.G_x @ x + self.G_u @ u
        # compensators (6)-(9) and response model (15), each by its own ZOH, to k+1
        self.xi = self.Ad_xi @ self.xi + self.Bd_xi @ y_xi
        self.phi = self.Ad_ph @ self.phi + self.Bd_ph @ e_phi
        self.z_m = self.Ad_m @ self.z_m + self.Bd_m @ y_c
        return u_plant, sig
