"""MRAC augmentation of the baseline linear controller, with the projection operator
(law name ``mrac``).

Source: E. Lavretsky and K. A. Wise, *Robust and Adaptive Control with Aerospace
Applications*, Springer 2013 (L&W): ch. 10 (MRAC augmentation of a baseline linear
controller, the baseline's closed loop as reference model), ch. 11 (robustness
modifications: dead zone, sigma- and e-modification, and the projection operator of
Definition 11.3, after Pomet & Praly 1992).  Equation tags below are ours, ``(M1)``..;
the paper's conventions (``e = z_m - z``, ``u = u0 - u_c``; :mod:`controllers.adaptive
.interface`) are kept, so the signs read against L&W's ``e = x - x_ref``::

    u_ad   = Theta' Phi(z)                                          (M1)
    zeta   = e' P B_Delta                           (1, m)           (M2)  as Eq. (33)
    y      = -Phi zeta - sigma Theta - mu ||zeta|| Theta             (M3)
             (y = 0 while ||e|| <= e_0: the dead zone)
    Theta_dot[:, j] = Gamma Proj(Theta[:, j], y[:, j])               (M4)

With ``e_dot = A_hat e + B_Delta (u_c - Delta)`` (Eq. 21) and ``Delta = Theta*' Phi``,
``V = e' P e + tr(Theta~' Gamma^-1 Theta~)`` gives ``V_dot = -e' Q e`` for (M3) without
modifications: (M4) is the paper's Lyapunov argument with a linear-in-parameters
uncertainty.  ``u_r = 0``: no switching term.

Projection (L&W Def. 11.3), per column ``theta`` of Theta, with bound ``theta_max`` and
tolerance ``eps``::

    f(theta)      = ((1 + eps) ||theta||^2 - theta_max^2) / (eps theta_max^2)     (M5)
    grad f        = 2 (1 + eps) theta / (eps theta_max^2)
    Proj(theta, y) = y - grad_f grad_f' y f / ||grad_f||^2   if f > 0 and y' grad_f > 0
                   = y                                        otherwise          (M6)

so ``||theta|| <= theta_max`` holds for the continuous law (``f <= 1``), and the
operator leaves ``y`` untouched inside ``||theta|| <= theta_max / sqrt(1 + eps)``.
A forward-Euler step can still leave the set (by ``dt Gamma ||y||`` at most), and from
``f > 1`` the operator's correction overshoots, so each step ends with the column put
back on the sphere if it left it (the discrete-time projection onto the ball)::

    theta <- theta min(1, theta_max / ||theta||)                                 (M7)

Regressors ``Phi(z)`` (``N_phi`` entries):

* ``states``: ``[z; 1]``;
* ``states_and_command``: ``[z; y_c; 1]``, the feedback and feedforward gains of direct
  MRAC (the regressor of Rohrs' counterexample);
* ``rbf``: ``[exp(-||z - c_i||^2 / (2 w^2)) ...; 1]`` for the given centres ``c_i`` (n_z)
  and width ``w``;
* ``monomials``: ``[prod_j z_j^E[t, j] |z_j|^A[t, j] ...; 1]``: the true regressor of a
  known uncertainty structure (wing rock's ``|phi| p``, ``|p| p``);
* ``nn_features``: the paper's single hidden layer with fixed, seeded input weights,
  ``[b_w; sigma0(W1' [1; z])]`` (Eq. 30), only the output layer adapted.

Theta is integrated by forward Euler at the controller step.  Logged signals:
``mrac_theta_norm`` (``||Theta||_F``), ``zeta`` (one per control) and ``mrac_theta_0..``
(the first entries of Theta, row-major); their units follow Phi's entries.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import auto

import numba
import numpy as np

from controllers.adaptive.interface import AdaptiveDesign, AdaptiveLaw
from controllers.interface import vector_names
from controllers.kernels import error_projection
from controllers.workspace import FieldEnum, Layout, matrix, vector

#: This law's case in :func:`controllers.adaptive.dispatch.adaptive_step`.
LAW_ID = 2
#: Regressor kinds (the ``regressor`` field).
STATES, RBF, NN_FEATURES, STATES_AND_COMMAND, MONOMIALS = 0, 1, 2, 3, 4
REGRESSORS = {"states": STATES, "rbf": RBF, "nn_features": NN_FEATURES,
              "states_and_command": STATES_AND_COMMAND, "monomials": MONOMIALS}
#: How many entries of Theta are logged.
N_LOGGED_THETA = 4


@dataclass(frozen=True)
class Projection:
    """The projection operator's convex set (M5)-(M7): ``||Theta[:, j]|| <= bound``.

    bound : ``theta_max``, in the units of Theta (> 0)
    tolerance : ``eps``, the width of the boundary layer (0 < eps <= 1)
    """

    bound: float
    tolerance: float = 0.1


@dataclass(frozen=True)
class MRACGains:
    """Adaptation gain and robustness modifications of (M3)-(M6), shaped as the scenario's
    ``mrac`` section (which the law takes as it is: any object with these attributes).

    gamma : adaptation rate ``Gamma = gamma I`` (> 0)
    projection : :class:`Projection`, or None for no projection
    sigma : sigma-modification gain (>= 0)
    e_modification : e-modification gain ``mu`` (>= 0)
    dead_zone : ``e_0``, adaptation stops while ``||e|| <= e_0`` (>= 0)
    """

    gamma: float
    projection: Projection | None = None
    sigma: float = 0.0
    e_modification: float = 0.0
    dead_zone: float = 0.0


def projection_set(gains) -> tuple[float, float]:
    """``(bound, tolerance)`` of ``gains.projection``; a bound of 0 means no projection."""
    p = gains.projection
    return (0.0, 0.1) if p is None else (float(p.bound), float(p.tolerance))


@dataclass(frozen=True)
class Regressor:
    """``Phi(z)`` of (M1): ``kind`` in :data:`REGRESSORS`.

    centres : (N_c, n_z) RBF centres, in the units of z (``rbf``)
    width : RBF width ``w`` (``rbf``)
    W1 : (n_z + 1, N_h) fixed input weights (``nn_features``)
    activation_potential : ``a`` of Eq. (30) (``nn_features``)
    hidden_bias : ``b_w`` (``nn_features``)
    exponents : (N_t, 2 n_z) the exponents ``E`` then the absolute-value exponents ``A`` of
        each term, side by side (``monomials``)
    """

    kind: str = "states"
    centres: np.ndarray | None = None
    width: float = 1.0
    W1: np.ndarray | None = None
    activation_potential: float = 1.0
    hidden_bias: float = 1.0
    exponents: np.ndarray | None = None

    def size(self, n_z: int, k: int = 0) -> int:
        """``N_phi``, the regressor's length for ``n_z`` states of z and ``k`` commands."""
        if self.kind == "states":
            return n_z + 1
        if self.kind == "states_and_command":
            return n_z + k + 1
        if self.kind == "rbf":
            return np.shape(self.centres)[0] + 1
        if self.kind == "monomials":
            return np.shape(self.exponents)[0] + 1
        return np.shape(self.W1)[1] + 1


class F(FieldEnum):
    """Fields of this law's buffer (shapes: :func:`law_layout`)."""

    # design
    PB = auto()
    regressor = auto()
    centres = auto()
    width = auto()
    W1 = auto()
    a = auto()
    hidden_bias = auto()
    E = auto()
    # gains
    gamma = auto()
    bound = auto()
    tolerance = auto()
    sigma = auto()
    e_mod = auto()
    dead_zone = auto()
    # state
    Theta = auto()
    # scratch
    phi = auto()
    zbar = auto()
    zeta = auto()
    y = auto()


def law_layout(n_z: int, m: int, n_phi: int, n_c: int, n_h: int, n_t: int = 0) -> Layout:
    """Shapes: ``n_z`` states of z, ``m`` controls, ``n_phi`` regressor entries, ``n_c`` RBF
    centres, ``n_h`` hidden neurons of the NN features, ``n_t`` monomials."""
    scalars = (F.regressor, F.width, F.a, F.hidden_bias, F.gamma, F.bound, F.tolerance, F.sigma,
               F.e_mod, F.dead_zone)
    return Layout(F, {F.PB: (n_z, m), F.centres: (n_c, n_z), F.W1: (n_z + 1 if n_h else 0, n_h),
                      F.E: (n_t, 2 * n_z),
                      **{f: () for f in scalars}, F.Theta: (n_phi, m), F.phi: (n_phi,),
                      F.zbar: (n_z + 1,), F.zeta: (m,), F.y: (n_phi,)})


@numba.njit(cache=True, inline="always")
def regressor(kind, z, y_c, centres, width, W1, a, hidden_bias, E, zbar, phi):
    """``Phi(z)`` (module docstring), in place; the last entry (or the first, for the NN
    features' ``b_w``) is the bias."""
    if kind == STATES or kind == STATES_AND_COMMAND:
        for i in range(z.size):
            phi[i] = z[i]
        if kind == STATES_AND_COMMAND:
            for i in range(y_c.size):
                phi[z.size + i] = y_c[i]
        phi[phi.size - 1] = 1.0
    elif kind == RBF:
        for i in range(centres.shape[0]):
            d2 = 0.0
            for j in range(z.size):
                d = z[j] - centres[i, j]
                d2 += d * d
            phi[i] = np.exp(-d2 / (2.0 * width * width))
        phi[centres.shape[0]] = 1.0
    elif kind == MONOMIALS:
        for t in range(E.shape[0]):
            prod = 1.0
            for j in range(z.size):
                for _ in range(int(E[t, j])):
                    prod *= z[j]
                for _ in range(int(E[t, z.size + j])):
                    prod *= abs(z[j])
            phi[t] = prod
        phi[E.shape[0]] = 1.0
    else:
        zbar[0] = 1.0
        for i in range(z.size):
            zbar[i + 1] = z[i]
        phi[0] = hidden_bias
        for j in range(W1.shape[1]):
            acc = 0.0
            for i in range(zbar.size):
                acc += W1[i, j] * zbar[i]
            phi[j + 1] = 1.0 / (1.0 + np.exp(-a * acc))                      # Eq. (30)


@numba.njit(cache=True, inline="always")
def projection(theta, y, bound, tol):
    """(M5)-(M6) in place on ``y``: ``y <- Proj(theta, y)`` for one column ``theta``."""
    t2 = 0.0
    ty = 0.0
    for i in range(theta.size):
        t2 += theta[i] * theta[i]
        ty += theta[i] * y[i]
    f = ((1.0 + tol) * t2 - bound * bound) / (tol * bound * bound)
    if f > 0.0 and ty > 0.0:              # grad f is parallel to theta: project along theta
        c = f * ty / t2
        for i in range(theta.size):
            y[i] -= c * theta[i]


@numba.njit(cache=True, inline="always")
def column_norm(theta, t2):
    """``||theta||`` from its square ``t2``; when ``t2`` overflowed (a huge ``gamma`` stepped
    theta past 1e154) from theta scaled by its largest entry, so that (M7) scales it back to
    the bound rather than by ``bound / inf = 0``."""
    if t2 < np.inf:
        return np.sqrt(t2)
    big = 0.0
    for v in theta:
        big = max(big, abs(v))
    s2 = 0.0
    for v in theta:
        s2 += (v / big) * (v / big)
    return big * np.sqrt(s2)


@numba.njit(cache=True)
def step(lws, llay, e, z, y_c, y_c_dot, u0, dt, u_ad, u_r, lsig):
    """One step: ``u_ad`` (M1), ``u_r = 0``, signals ``[||Theta||, zeta, Theta leading]``,
    then Theta to k+1 by (M2)-(M6)."""
    Theta, phi = matrix(lws, llay, F.Theta), vector(lws, llay, F.phi)
    zeta, y = vector(lws, llay, F.zeta), vector(lws, llay, F.y)
    regressor(int(lws[llay[F.regressor, 0]]), z, y_c, matrix(lws, llay, F.centres),
              lws[llay[F.width, 0]], matrix(lws, llay, F.W1), lws[llay[F.a, 0]],
              lws[llay[F.hidden_bias, 0]], matrix(lws, llay, F.E), vector(lws, llay, F.zbar), phi)
    n_phi, m = Theta.shape
    norm2 = 0.0
    for j in range(m):
        acc = 0.0
        for i in range(n_phi):
            acc += Theta[i, j] * phi[i]
            norm2 += Theta[i, j] * Theta[i, j]
        u_ad[j] = acc                                                          # (M1)
        u_r[j] = 0.0
    zeta_norm = error_projection(e, matrix(lws, llay, F.PB), zeta)             # (M2)
    lsig[0] = np.sqrt(norm2)
    for j in range(m):
        lsig[1 + j] = zeta[j]
    i_log = 0
    for i in range(n_phi):
        for j in range(m):
            if 1 + m + i_log < lsig.size:
                lsig[1 + m + i_log] = Theta[i, j]
                i_log += 1
    e_norm = 0.0
    for v in e:
        e_norm += v * v
    if np.sqrt(e_norm) <= lws[llay[F.dead_zone, 0]]:                           # dead zone
        return
    gamma, bound = lws[llay[F.gamma, 0]], lws[llay[F.bound, 0]]
    leak = lws[llay[F.sigma, 0]] + lws[llay[F.e_mod, 0]] * zeta_norm
    tol = lws[llay[F.tolerance, 0]]
    for j in range(m):
        for i in range(n_phi):
            y[i] = -phi[i] * zeta[j] - leak * Theta[i, j]                      # (M3)
        if bound > 0.0:
            projection(Theta[:, j], y, bound, tol)                             # (M5)-(M6)
        t2 = 0.0
        for i in range(n_phi):
            Theta[i, j] += dt * gamma * y[i]                                   # (M4), Euler
            t2 += Theta[i, j] * Theta[i, j]
        if bound > 0.0 and t2 > bound * bound:
            back = bound / column_norm(Theta[:, j], t2)
            for i in range(n_phi):
                Theta[i, j] *= back                                            # (M7)


class MRAC(AdaptiveLaw):
    """MRAC with projection as designed.

    Parameters
    ----------
    design : AdaptiveDesign
    gains : MRACGains, or any object with its attributes (the scenario's validated ``mrac``
        section is one: a gain goes from YAML to the law's buffer without a copy between)
    regressor : Regressor
    Theta0 : (N_phi, m) initial parameter estimate (default 0: ``u_ad = 0`` at the start)
    """

    name = "mrac"
    law_id = LAW_ID

    def __init__(self, design: AdaptiveDesign, gains: MRACGains, regressor: Regressor = Regressor(),
                 Theta0=None):
        n_z, m, k = design.n_z, design.n_controls, design.n_commands
        if regressor.kind not in REGRESSORS:
            raise ValueError(f"regressor kind {regressor.kind!r} is not one of {sorted(REGRESSORS)}")
        centres = np.zeros((0, n_z)) if regressor.centres is None else np.asarray(regressor.centres, float)
        W1 = np.zeros((0, 0)) if regressor.W1 is None else np.asarray(regressor.W1, float)
        if regressor.kind == "rbf" and (centres.ndim != 2 or centres.shape[1] != n_z):
            raise ValueError(f"RBF centres need {n_z} coordinates each (one per state of z), "
                             f"got shape {centres.shape}")
        if regressor.kind == "nn_features" and (W1.ndim != 2 or W1.shape[0] != n_z + 1):
            raise ValueError(f"NN-feature weights need {n_z + 1} rows ([1; z]), got shape {W1.shape}")
        E = (np.zeros((0, 2 * n_z)) if regressor.exponents is None
             else np.asarray(regressor.exponents, dtype=float))
        if regressor.kind == "monomials" and (E.ndim != 2 or E.shape[1] != 2 * n_z
                                              or E.shape[0] == 0):
            raise ValueError(f"monomial exponents need {n_z} columns (one per state of z), got "
                             f"{E.shape[1] // 2 if E.ndim == 2 else E.shape}")
        n_t = E.shape[0] if regressor.kind == "monomials" else 0
        n_phi = regressor.size(n_z, k)
        n_c = centres.shape[0] if regressor.kind == "rbf" else 0
        n_h = W1.shape[1] if regressor.kind == "nn_features" else 0
        Theta0 = np.zeros((n_phi, m)) if Theta0 is None else np.asarray(Theta0, float)
        if Theta0.shape != (n_phi, m):
            raise ValueError(f"Theta0 needs shape ({n_phi}, {m}), has {Theta0.shape}")
        self.gains, self.regressor, self.n_controls, self.n_phi = gains, regressor, m, n_phi
        bound, tolerance = projection_set(gains)
        self.n_logged_theta = min(N_LOGGED_THETA, n_phi * m)
        values = {F.PB: design.PB, F.regressor: float(REGRESSORS[regressor.kind]),
                  F.centres: centres if n_c else np.zeros((0, n_z)), F.width: regressor.width,
                  F.W1: W1 if n_h else np.zeros((0, 0)), F.a: regressor.activation_potential,
                  F.hidden_bias: regressor.hidden_bias, F.E: E if n_t else np.zeros((0, 2 * n_z)),
                  F.gamma: gains.gamma, F.bound: bound, F.tolerance: tolerance, F.sigma: gains.sigma,
                  F.e_mod: gains.e_modification, F.dead_zone: gains.dead_zone}
        super().__init__(design, law_layout(n_z, m, n_phi, n_c, n_h, n_t), values, {F.Theta: Theta0})

    @property
    def signal_names(self) -> tuple[str, ...]:
        return (("mrac_theta_norm",) + vector_names("zeta", self.n_controls)
                + tuple(f"mrac_theta_{i}" for i in range(self.n_logged_theta)))

    def info(self) -> dict:
        g = self.gains
        bound, tolerance = projection_set(g)
        return {**super().info(), "regressor": self.regressor.kind, "regressor_size": self.n_phi,
                "gamma": g.gamma, "projection_bound": bound or None,
                "projection_tolerance": tolerance if bound else None, "sigma": g.sigma,
                "e_modification": g.e_modification, "dead_zone": g.dead_zone}

    def checks(self) -> dict:
        """``sampled_leakage``: (M4)'s sigma-modification leak at this law's step
        (:func:`sampled_leakage`), below :data:`SAMPLED_LEAKAGE_LIMIT`; ``max_dt_s`` is the
        step that reaches it (None without leakage)."""
        g = self.gains
        h = sampled_leakage(self.design.dt_s, g.gamma, g.sigma)
        return {"sampled_leakage": {"value": h, "limit": SAMPLED_LEAKAGE_LIMIT,
                                    "max_dt_s": self.design.dt_s * SAMPLED_LEAKAGE_LIMIT / h if h else None,
                                    "holds": bool(h < SAMPLED_LEAKAGE_LIMIT)}}


#: Where the Euler step of (M4) stops damping sigma-modification's leak: ``Theta <- (1 - h) Theta``
#: with ``h = dt gamma sigma`` flips Theta's sign at ``h > 1`` and grows it at ``h > 2``.
SAMPLED_LEAKAGE_LIMIT = 2.0


def sampled_leakage(dt_s: float, gamma: float, sigma: float) -> float:
    """``dt gamma sigma``: one Euler step of (M4)'s leakage term ``-gamma sigma Theta``
    multiplies Theta by ``1 - dt gamma sigma`` (the rest of (M3) aside), so the sampled law
    diverges on it at :data:`SAMPLED_LEAKAGE_LIMIT` whatever the continuous one does."""
    return dt_s * gamma * sigma


def nn_feature_weights(n_z: int, n_hidden: int, seed: int, scale: float) -> np.ndarray:
    """Seeded fixed input weights of the ``nn_features`` regressor, ``U(-scale, scale)``,
    shape (n_z + 1, n_hidden)."""
    return np.random.default_rng(seed).uniform(-scale, scale, size=(n_z + 1, n_hidden))
