"""The paper's adaptive law: the online NN augmentation, Eqs. (29)-(34), with
e-modification (law name ``sharma_calise_nn``).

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
allocation-free); :func:`step` calls them in the order of the paper, and is this law's
case of the seam (:mod:`controllers.adaptive.interface`).  Logged signals:
``nn_weight_norm`` (``||Z||_F``), ``zeta`` (one per control, in the control's unit
times the units of ``P``), ``nn_w2_0..`` (the first entries of ``W2``, row-major).  The plain-numpy transcription that tests check them
against is :mod:`controllers.reference`.  To step through them in a debugger,
run with ``NUMBA_DISABLE_JIT=1`` (every function here is then ordinary Python).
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
LAW_ID = 1
#: How many output-layer weights are logged (Fig. 12, "select NN weights").
N_LOGGED_W2 = 4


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
def hidden_extent(w, a, v_min, v_max):
    """The range of ``|a w_j|`` each hidden unit has seen, in place (the extremes of its
    slope ``sigma0'``, which falls as ``|a w|`` grows: :meth:`SharmaCaliseNN.run_facts`)."""
    for j in range(w.size):
        v = abs(a * w[j])
        if v < v_min[j]:
            v_min[j] = v
        if v > v_max[j]:
            v_max[j] = v


@numba.njit(cache=True, inline="always")
def network_output(W2, sigma, u_ad):
    """Eq. (29), in place: ``u_ad = W2' sigma``."""
    for k in range(u_ad.size):
        acc = 0.0
        for j in range(sigma.size):
            acc += sigma[j] * W2[j, k]
        u_ad[k] = acc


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


#: Where the sampled robustifying term starts to overshoot: :func:`sampled_robust_gain` at or
#: above it and ``e`` grows from one step to the next (forward Euler of a gain, whose step
#: must stay below 2).  Measured on wing rock (``L_delta`` 3, Table 1 gains): flies at
#: 1.96, departs within a second at 2.05.
SAMPLED_ROBUST_GAIN_LIMIT = 2.0


def sampled_robust_gain(dt_s: float, k_z: float, z_norm: float, z_bar: float, B_delta) -> float:
    """How far one controller step of Eq. (31)'s switching term moves ``e``, per unit of ``e``::

        rho = dt K_z (||Z||_F + Zbar) ||B_Delta||_2

    ``nu_r`` pushes ``e`` along ``B_Delta zeta/||zeta||`` with a magnitude ``K_z (||Z|| +
    Zbar) ||e||`` held over the step (Eq. 21 subtracts ``B_Delta nu_r``), so a step moves
    ``e`` by up to ``rho ||e||``.  At ``rho`` >= :data:`SAMPLED_ROBUST_GAIN_LIMIT` it
    overshoots by more than ``e`` itself and the sampled loop diverges, whatever the
    continuous-time theorem says.  The ``K_v zeta`` part of Eq. (31), linear in ``e``, is
    not counted.  :meth:`SharmaCaliseNN.checks` evaluates it at the initial weights, where
    the run starts; ``||Z||`` moves as the weights learn (and e-modification may shrink it).
    """
    return float(dt_s * k_z * (z_norm + z_bar) * np.linalg.norm(np.atleast_2d(B_delta), 2))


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
class NNInputScaling:
    """Multipliers applied to each group of NN inputs (dimensionless or 1/unit).

    The paper does not state its input units (READING.md); 1 keeps the controller's units.
    """

    bias: float = 1.0
    z: tuple[float, ...] | float = 1.0
    y_c: float = 1.0
    y_c_dot: float = 1.0
    u_ad: float = 1.0
    z_norm: float = 1.0

    def vector(self, n_z: int, k: int, m: int) -> np.ndarray:
        """The multiplier of each entry of ``xbar`` (Assumption 4 order), shape (N_in,)."""
        return input_multipliers(self, n_z, k, m)


def input_multipliers(scale, n_z: int, k: int, m: int) -> np.ndarray:
    """The multiplier of each entry of ``xbar`` (Assumption 4 order), shape (N_in,), from any
    object with the attributes of :class:`NNInputScaling` (the scenario's validated
    ``nn.input_scale`` is one: it reaches the law as it was validated, not copied)."""
    z = np.asarray(scale.z, dtype=float)
    if z.ndim and z.shape != (n_z,):
        raise ValueError(f"NN input scale z needs {n_z} entries (one per state of z), got {z.size}")
    return np.concatenate([[scale.bias], np.broadcast_to(z, (n_z,)), np.full(k, scale.y_c),
                           np.full(k, scale.y_c_dot), np.full(m, scale.u_ad), [scale.z_norm]])


def nn_input_size(n_z: int, n_commands: int, n_controls: int) -> int:
    """``N_in`` of Assumption 4: bias, z (n_z), y_c (k), y_c_dot (k), u_ad (m), ||Z||."""
    return 1 + n_z + 2 * n_commands + n_controls + 1


@numba.njit(cache=True, inline="always")
def nn_input(z, y_c, y_c_dot, u_ad_prev, z_norm, scale, xbar):
    """Assumption 4: ``xbar = [1, z, y_c, y_c_dot, u_ad[k-1], ||Z||] * scale`` (in place)."""
    i = 0
    xbar[i] = 1.0
    i += 1
    for v in z:
        xbar[i] = v
        i += 1
    for v in y_c:
        xbar[i] = v
        i += 1
    for v in y_c_dot:
        xbar[i] = v
        i += 1
    for v in u_ad_prev:
        xbar[i] = v
        i += 1
    xbar[i] = z_norm
    for j in range(xbar.size):
        xbar[j] *= scale[j]


class F(FieldEnum):
    """Fields of this law's buffer (shapes: :func:`law_layout`)."""

    # design: P B_Delta of Eq. (33) and the Assumption 4 input multipliers
    PB = auto()
    xbar_scale = auto()
    # gains (Tables 1-2); learning and robust are 1.0 or 0.0
    gamma1 = auto()
    gamma2 = auto()
    lambda1 = auto()
    lambda2 = auto()
    k_z = auto()
    k_v = auto()
    z_bar = auto()
    a = auto()
    zeta_epsilon = auto()
    learning = auto()
    robust = auto()
    # state: the weights of Eq. (29) and the delayed output u_ad[k-1] of Assumption 4
    W1 = auto()
    W2 = auto()
    u_ad_prev = auto()
    # what the run showed the hidden layer: the least and largest |a w| of each unit
    v_min = auto()
    v_max = auto()
    # scratch of one step
    xbar = auto()
    w = auto()
    sigma = auto()
    zeta = auto()


_GAIN_FIELDS = {F.gamma1: "gamma1", F.gamma2: "gamma2", F.lambda1: "lambda1", F.lambda2: "lambda2",
                F.k_z: "k_z", F.k_v: "k_v", F.z_bar: "z_bar", F.a: "activation_potential",
                F.zeta_epsilon: "zeta_epsilon", F.learning: "learning", F.robust: "robust"}


def law_layout(n_z: int, m: int, n_in: int, n_h: int) -> Layout:
    """Shapes of the fields: ``n_z`` states of z, ``m`` controls, ``n_in`` NN inputs,
    ``n_h`` hidden neurons."""
    return Layout(F, {F.PB: (n_z, m), F.xbar_scale: (n_in,), **{f: () for f in _GAIN_FIELDS},
                      F.W1: (n_in, n_h), F.W2: (n_h + 1, m), F.u_ad_prev: (m,),
                      F.v_min: (n_h,), F.v_max: (n_h,),
                      F.xbar: (n_in,), F.w: (n_h,), F.sigma: (n_h + 1,), F.zeta: (m,)})


@numba.njit(cache=True, inline="always")
def _copy_leading(A, out):
    """``out = A.ravel()[:out.size]`` (row-major)."""
    i = 0
    for r in range(A.shape[0]):
        for c in range(A.shape[1]):
            if i == out.size:
                return
            out[i] = A[r, c]
            i += 1


@numba.njit(cache=True)
def step(lws, llay, e, z, y_c, y_c_dot, u0, dt, u_ad, u_r, lsig):
    """One step of the law: ``u_ad`` (Eq. 29) and ``u_r = nu_r`` (Eq. 31) from ``e`` (Eq. 17),
    signals into ``lsig = [||Z||, zeta, W2 leading]``, then the weights to k+1 (Eq. 34)."""
    W1, W2 = matrix(lws, llay, F.W1), matrix(lws, llay, F.W2)
    xbar, w, sigma = vector(lws, llay, F.xbar), vector(lws, llay, F.w), vector(lws, llay, F.sigma)
    zeta, u_ad_prev = vector(lws, llay, F.zeta), vector(lws, llay, F.u_ad_prev)
    a = lws[llay[F.a, 0]]
    z_norm = frobenius_norm(W1, W2)                                             # Eq. (32)
    nn_input(z, y_c, y_c_dot, u_ad_prev, z_norm, vector(lws, llay, F.xbar_scale), xbar)  # As. 4
    hidden_layer(W1, xbar, a, w, sigma)                                         # Eq. (30)
    hidden_extent(w, a, vector(lws, llay, F.v_min), vector(lws, llay, F.v_max))
    network_output(W2, sigma, u_ad)                                             # Eq. (29)
    zeta_norm = error_projection(e, matrix(lws, llay, F.PB), zeta)              # Eq. (33)
    if lws[llay[F.robust, 0]] != 0.0:
        robustifying_term(e, zeta, zeta_norm, z_norm, lws[llay[F.k_z, 0]],      # Eq. (31)
                          lws[llay[F.k_v, 0]], lws[llay[F.z_bar, 0]],
                          lws[llay[F.zeta_epsilon, 0]], u_r)
    else:
        u_r[:] = 0.0
    lsig[0] = z_norm
    m = zeta.size
    for j in range(m):
        lsig[1 + j] = zeta[j]
    _copy_leading(W2, lsig[1 + m:])
    if lws[llay[F.learning, 0]] != 0.0:
        weight_update(W1, W2, xbar, w, sigma, zeta, zeta_norm,                  # Eq. (34)
                      lws[llay[F.gamma1, 0]], lws[llay[F.gamma2, 0]], lws[llay[F.lambda1, 0]],
                      lws[llay[F.lambda2, 0]], a, dt)
    for j in range(m):
        u_ad_prev[j] = u_ad[j]


class SharmaCaliseNN(AdaptiveLaw):
    """The NN of Eqs. (29)-(34) as designed: gains, input multipliers, initial weights.

    Parameters
    ----------
    design : AdaptiveDesign
    gains : NNGains, or any object with its attributes (the scenario's validated ``nn``
        section is one: a gain goes from YAML to the law's buffer without a copy between)
    W1 : (N_in, N_h) initial input-layer weights (row 0 multiplies the input bias)
    W2 : (N_h + 1, m) initial output-layer weights (row 0 multiplies the hidden bias)
    scaling : NNInputScaling, or any object with its attributes (``nn.input_scale``)
    hidden_bias : ``b_w`` of Eq. (30)
    """

    name = "sharma_calise_nn"
    law_id = LAW_ID

    def __init__(self, design: AdaptiveDesign, gains: NNGains, W1, W2,
                 scaling: NNInputScaling = NNInputScaling(), hidden_bias: float = 1.0):
        W1, W2 = np.asarray(W1, dtype=float), np.asarray(W2, dtype=float)
        n_z, k, m = design.n_z, design.n_commands, design.n_controls
        n_in, n_h = W1.shape
        if n_in != nn_input_size(n_z, k, m):
            raise ValueError(f"NN has {n_in} inputs; Assumption 4 needs {nn_input_size(n_z, k, m)}")
        if W2.shape != (n_h + 1, m):
            raise ValueError(f"W2 needs shape ({n_h + 1}, {m}) (hidden neurons + bias, one column "
                             f"per control), has {W2.shape}")
        self.gains, self.hidden_bias = gains, float(hidden_bias)
        self.n_inputs, self.n_hidden, self.n_outputs = n_in, n_h, m
        self.n_logged_w2 = min(N_LOGGED_W2, (n_h + 1) * m)
        values = {F.PB: design.PB, F.xbar_scale: input_multipliers(scaling, n_z, k, m),
                  **{f: float(getattr(gains, name)) for f, name in _GAIN_FIELDS.items()}}
        sigma0 = np.zeros(n_h + 1)
        sigma0[0] = hidden_bias                       # b_w, the hidden layer's bias (Eq. 30)
        initial = {F.W1: W1, F.W2: W2, F.u_ad_prev: 0.0, F.sigma: sigma0,
                   F.v_min: np.inf, F.v_max: 0.0}
        super().__init__(design, law_layout(n_z, m, n_in, n_h), values, initial)

    @property
    def signal_names(self) -> tuple[str, ...]:
        return (("nn_weight_norm",) + vector_names("zeta", self.n_outputs)
                + tuple(f"nn_w2_{i}" for i in range(self.n_logged_w2)))

    def info(self) -> dict:
        return {**super().info(), "nn_inputs": self.n_inputs, "nn_hidden": self.n_hidden}

    def checks(self) -> dict:
        """``sampled_robust_gain``: Eq. (31)'s switching term at this law's step
        (:func:`sampled_robust_gain`, at the initial weights), below
        :data:`SAMPLED_ROBUST_GAIN_LIMIT`; ``max_dt_s`` is the step that reaches it."""
        g = self.gains
        if not (g.robust and g.k_z > 0):
            return {"sampled_robust_gain": {"value": 0.0, "limit": SAMPLED_ROBUST_GAIN_LIMIT,
                                            "max_dt_s": None, "holds": True}}
        z0 = frobenius_norm(self.field("W1"), self.field("W2"))
        rho = sampled_robust_gain(self.design.dt_s, g.k_z, z0, g.z_bar, self.design.model.B_delta)
        return {"sampled_robust_gain": {
            "value": rho, "limit": SAMPLED_ROBUST_GAIN_LIMIT,
            "max_dt_s": self.design.dt_s * SAMPLED_ROBUST_GAIN_LIMIT / rho,
            "holds": bool(rho < SAMPLED_ROBUST_GAIN_LIMIT)}}

    def run_facts(self) -> dict:
        """``hidden_slope_variation``: per hidden unit, ``1 - min sigma0' / max sigma0'`` over
        the steps flown since the last reset (0: the unit stayed linear, the NN affine in it;
        1: it saturated or no step was flown).  ``sigma0'(v) = s (1 - s)``, ``s = 1 / (1 +
        exp(-v))``, is even in ``v`` and falls as ``|v|`` grows, so its extremes are at the
        least and largest ``|a w|`` the unit saw (:func:`hidden_extent`)."""
        return {"hidden_slope_variation": slope_variation(self.field("v_min"), self.field("v_max")).tolist()}


def build(design: AdaptiveDesign, gains: NNGains, n_hidden: int, seed: int, w1_scale: float,
          scaling: NNInputScaling = NNInputScaling()) -> SharmaCaliseNN:
    """The NN for a design: seeded initial weights (:func:`initial_weights`)."""
    W1, W2 = initial_weights(nn_input_size(design.n_z, design.n_commands, design.n_controls),
                             n_hidden, design.n_controls, seed, w1_scale)
    return SharmaCaliseNN(design, gains, W1, W2, scaling)


def slope_variation(v_min: np.ndarray, v_max: np.ndarray) -> np.ndarray:
    """``1 - sigma0'(v_max) / sigma0'(v_min)`` per unit (1 where no step was seen)."""
    from scipy.special import expit
    s_far, s_near = expit(v_max), expit(np.where(np.isfinite(v_min), v_min, 0.0))
    lo, hi = s_far * (1.0 - s_far), s_near * (1.0 - s_near)
    var = np.where(hi > 0, 1.0 - lo / np.where(hi > 0, hi, 1.0), 1.0)
    return np.where(np.isfinite(v_min), var, 1.0)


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
