"""L1 adaptive augmentation of the baseline linear controller (law name ``l1``).

Source: N. Hovakimyan and C. Cao, *L1 Adaptive Control Theory*, SIAM 2010 (H&C): the
state predictor, fast adaptation and a strictly proper low-pass filter on the adaptive
signal (ch. 2; the piecewise-constant law of sec. 2.2 / 3.x).  Equation tags are ours,
``(L1)``..; the paper's conventions are kept (``u = u0 - u_c``; the true closed loop is
``z_dot = A_hat z + B_hat y_c + B_Delta (Delta - u_c)``, Eqs. 11-13 and 19)::

    zh_dot  = A_hat zh + B_hat y_c - B_Delta u_c + sigma_hat           (L1) predictor
    z~      = zh - z                                                    (L2) prediction error
    sigma_hat(iT) = -Phi(T)^-1 e^{A_hat T} z~(iT),
            Phi(T) = int_0^T e^{A_hat t} dt                             (L3) piecewise constant
    or  sigma_hat_dot = Gamma Proj(sigma_hat, -P z~)                    (L3') gradient
    sigma_m = (B_Delta' B_Delta)^-1 B_Delta' sigma_hat                  (L4) matched part
    u_ad    = C(s) sigma_m,   C(s) = (w_c / (s + w_c))^N  per control   (L5)
    ||G||_L1 L < 1,   G(s) = (s I - A_hat)^-1 B_Delta (1 - C(s))        (L6) design condition

``sigma_hat`` estimates the whole ``B_Delta Delta`` (n_z entries, matched and not), so the
predictor tracks the plant; only its matched part is cancelled (``u_r = 0``), through the
filter, which is what bounds the loop's bandwidth whatever the adaptation rate.

Adaptation forms.  ``piecewise_constant`` (the default) updates at every controller step
``T = dt_s``: its rate is the sample rate, with no gain to tune, and (L3) makes the next
prediction start from the measured ``z`` (H&C's choice for implementation).
``gradient`` integrates (L3') by forward Euler with a gain ``Gamma = gamma I`` and the
projection of :mod:`controllers.adaptive.mrac` (bound on ``||sigma_hat||``): the form whose
rate can be swept (the delay-margin-against-adaptation-rate question).

Discretisation: the predictor by zero-order hold at ``dt_s`` (``zh[k+1] = e^{A T} zh[k]
+ Phi(T) (B_hat y_c - B_Delta u_c + sigma_hat)[k]``), the filter by zero-order hold.
(L6): ``L`` is the Lipschitz bound of the uncertainty, which the design does not know;
the law reports ``||G||_L1`` and the largest ``L = 1 / ||G||_L1`` it covers, and a
scenario that states its ``L`` is refused if the condition fails.

Logged signals: ``l1_sigma_norm`` (``||sigma_hat||``), ``l1_sigma_m`` (one per control, in
the control's unit) and ``l1_prediction_error_norm`` (``||z~||``, units of z).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import auto

import numba
import numpy as np
from scipy.integrate import trapezoid
from scipy.signal import StateSpace, impulse

from controllers.adaptive.interface import AdaptiveDesign, AdaptiveLaw
from controllers.adaptive.mrac import projection
from controllers.interface import vector_names
from controllers.kernels import matvec
from controllers.linear import zoh_discretize
from controllers.workspace import FieldEnum, Layout, matrix, vector

#: This law's case in :func:`controllers.adaptive.dispatch.adaptive_step`.
LAW_ID = 3
#: Adaptation forms (the ``adaptation`` field).
PIECEWISE_CONSTANT, GRADIENT = 0, 1
ADAPTATIONS = {"piecewise_constant": PIECEWISE_CONSTANT, "gradient": GRADIENT}
#: The filter's bandwidth may be at most this fraction of the Nyquist rate pi / dt_s:
#: above it the zero-order hold's phase lag at w_c (w_c dt / 2 rad) passes ~18 deg and the
#: discrete filter no longer behaves as the C(s) the design condition was checked on.
MAX_BANDWIDTH_FRACTION_OF_NYQUIST = 0.2
#: Filter orders offered (a chain of N first-order lags, DC gain 1).
MAX_FILTER_ORDER = 4


@dataclass(frozen=True)
class LowPass:
    """``C(s) = (w_c / (s + w_c))^N`` (L5).

    bandwidth_rad_s : ``w_c``, rad/s
    order : ``N``, 1..:data:`MAX_FILTER_ORDER`
    """

    bandwidth_rad_s: float
    order: int = 1


@dataclass(frozen=True)
class Adaptation:
    """How ``sigma_hat`` adapts.

    type : ``"piecewise_constant"`` (L3) or ``"gradient"`` (L3')
    gamma : the gradient form's rate (``Gamma = gamma I``, > 0; None otherwise)
    bound : the gradient form's projection bound on ``||sigma_hat||`` (None: none)
    tolerance : its projection tolerance
    """

    type: str = "piecewise_constant"
    gamma: float | None = None
    bound: float | None = None
    tolerance: float = 0.1


@dataclass(frozen=True)
class L1Gains:
    """The L1 law's parameters, shaped as the scenario's ``l1`` section (which the law takes as
    it is: any object with these attributes).

    filter : :class:`LowPass`
    adaptation : :class:`Adaptation`
    lipschitz_bound : the uncertainty's Lipschitz bound ``L`` if known, else None: (L6) is
        then checked and a design that fails it refused
    """

    filter: LowPass
    adaptation: Adaptation = Adaptation()
    lipschitz_bound: float | None = None


def low_pass(bandwidth_rad_s: float, order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(A_f, B_f, C_f)`` of ``C(s) = (w_c / (s + w_c))^N``: N first-order lags in series."""
    w = float(bandwidth_rad_s)
    A = -w * np.eye(order) + w * np.eye(order, k=-1)
    B = np.zeros((order, 1))
    B[0, 0] = w
    C = np.zeros((1, order))
    C[0, -1] = 1.0
    return A, B, C


def l1_norm_G(A_hat, B_delta, bandwidth_rad_s: float, order: int) -> float:
    """``||G||_L1`` of (L6): the largest row sum of the integrals of ``|g_ij(t)|``, from the
    impulse response of ``G(s) = (sI - A_hat)^-1 B_Delta (1 - C(s))``, integrated over 30
    times the slowest time constant of ``A_hat`` and ``C(s)`` (the tail beyond is below
    e^-30 of the peak); infinite when ``A_hat`` is not Hurwitz."""
    A_f, B_f, C_f = low_pass(bandwidth_rad_s, order)
    n, m, N = A_hat.shape[0], B_delta.shape[1], order
    rows = []
    slowest = min(np.min(-np.linalg.eigvals(A_hat).real), bandwidth_rad_s)
    if slowest <= 0.0:                        # A_hat not Hurwitz: G is not in L1
        return float("inf")
    t = np.linspace(0.0, 30.0 / slowest, 20001)
    for j in range(m):
        # G_j(s) = H(s) b_j (1 - C(s)): the filter's 1 - C in series before H.
        A = np.block([[A_f, np.zeros((N, n))], [-B_delta[:, [j]] @ C_f, A_hat]])
        B = np.vstack([B_f, B_delta[:, [j]]])
        C = np.hstack([np.zeros((n, N)), np.eye(n)])
        _, y = impulse(StateSpace(A, B, C, np.zeros((n, 1))), T=t)
        rows.append(trapezoid(np.abs(np.atleast_2d(y.T).T), t, axis=0))
    return float(np.max(np.sum(np.array(rows), axis=0)))


class F(FieldEnum):
    """Fields of this law's buffer (shapes: :func:`law_layout`)."""

    # design: the predictor's ZOH (e^{A T}, Phi(T) B_hat, Phi(T) B_Delta, Phi(T)), the
    # piecewise-constant gain -Phi^-1 e^{A T}, the matched part's pseudo-inverse, P
    Ad = auto()
    PhiB_hat = auto()
    PhiB_delta = auto()
    Phi = auto()
    K_pc = auto()
    B_pinv = auto()
    P = auto()
    # the filter's ZOH, shared by every control channel
    Af = auto()
    Bf = auto()
    Cf = auto()
    # gains
    adaptation = auto()
    gamma = auto()
    bound = auto()
    tolerance = auto()
    # state: the predictor, the estimate, the filters (one row per control), started flag
    z_hat = auto()
    sigma_hat = auto()
    x_f = auto()
    started = auto()
    # scratch
    z_tilde = auto()
    sigma_m = auto()
    work = auto()
    y = auto()


def law_layout(n_z: int, k: int, m: int, N: int) -> Layout:
    """Shapes: ``n_z`` states of z, ``k`` commands, ``m`` controls, ``N`` filter order."""
    return Layout(F, {F.Ad: (n_z, n_z), F.PhiB_hat: (n_z, k), F.PhiB_delta: (n_z, m),
                      F.Phi: (n_z, n_z), F.K_pc: (n_z, n_z), F.B_pinv: (m, n_z),
                      F.P: (n_z, n_z), F.Af: (N, N), F.Bf: (N,), F.Cf: (N,),
                      F.adaptation: (), F.gamma: (), F.bound: (), F.tolerance: (),
                      F.z_hat: (n_z,), F.sigma_hat: (n_z,), F.x_f: (m, N), F.started: (),
                      F.z_tilde: (n_z,), F.sigma_m: (m,), F.work: (n_z,), F.y: (n_z,)})


@numba.njit(cache=True)
def step(lws, llay, e, z, y_c, y_c_dot, u0, dt, u_ad, u_r, lsig):
    """One step: ``u_ad`` from the filters (L5, strictly proper: the state of step k),
    ``u_r = 0``, then the estimate (L2)-(L4), the filters and the predictor (L1) to k+1."""
    z_hat, sigma_hat = vector(lws, llay, F.z_hat), vector(lws, llay, F.sigma_hat)
    x_f, z_tilde = matrix(lws, llay, F.x_f), vector(lws, llay, F.z_tilde)
    sigma_m, work = vector(lws, llay, F.sigma_m), vector(lws, llay, F.work)
    Af, Bf, Cf = matrix(lws, llay, F.Af), vector(lws, llay, F.Bf), vector(lws, llay, F.Cf)
    m, N = x_f.shape
    if lws[llay[F.started, 0]] == 0.0:             # the predictor starts where the plant is
        for i in range(z.size):
            z_hat[i] = z[i]
        lws[llay[F.started, 0]] = 1.0
    for j in range(m):
        acc = 0.0
        for i in range(N):
            acc += Cf[i] * x_f[j, i]
        u_ad[j] = acc                                                          # (L5)
        u_r[j] = 0.0
    norm2 = 0.0
    for i in range(z.size):
        z_tilde[i] = z_hat[i] - z[i]                                           # (L2)
        norm2 += z_tilde[i] * z_tilde[i]
    if lws[llay[F.adaptation, 0]] == PIECEWISE_CONSTANT:
        matvec(matrix(lws, llay, F.K_pc), z_tilde, sigma_hat)                 # (L3)
    else:
        y = vector(lws, llay, F.y)
        matvec(matrix(lws, llay, F.P), z_tilde, y)
        for i in range(y.size):
            y[i] = -y[i]
        bound = lws[llay[F.bound, 0]]
        if bound > 0.0:
            projection(sigma_hat, y, bound, lws[llay[F.tolerance, 0]])
        gamma = lws[llay[F.gamma, 0]]
        s2 = 0.0
        for i in range(y.size):
            sigma_hat[i] += dt * gamma * y[i]                                  # (L3'), Euler
            s2 += sigma_hat[i] * sigma_hat[i]
        if bound > 0.0 and s2 > bound * bound:                                 # (M7) of mrac
            back = bound / np.sqrt(s2)
            for i in range(y.size):
                sigma_hat[i] *= back
    matvec(matrix(lws, llay, F.B_pinv), sigma_hat, sigma_m)                   # (L4)
    s2 = 0.0
    for i in range(sigma_hat.size):
        s2 += sigma_hat[i] * sigma_hat[i]
    lsig[0] = np.sqrt(s2)
    for j in range(m):
        lsig[1 + j] = sigma_m[j]
    lsig[1 + m] = np.sqrt(norm2)
    for j in range(m):                                                         # (L5) to k+1
        for i in range(N):
            acc = Bf[i] * sigma_m[j]
            for l in range(N):
                acc += Af[i, l] * x_f[j, l]
            work[i] = acc
        for i in range(N):
            x_f[j, i] = work[i]
    # (L1) to k+1: zh <- e^{AT} zh + Phi (B_hat y_c - B_Delta u_c + sigma_hat), u_c = u_ad
    Ad, PhiB_hat = matrix(lws, llay, F.Ad), matrix(lws, llay, F.PhiB_hat)
    PhiB_d, Phi = matrix(lws, llay, F.PhiB_delta), matrix(lws, llay, F.Phi)
    n_z = z_hat.size
    for i in range(n_z):
        acc = 0.0
        for l in range(n_z):
            acc += Ad[i, l] * z_hat[l] + Phi[i, l] * sigma_hat[l]
        for l in range(y_c.size):
            acc += PhiB_hat[i, l] * y_c[l]
        for l in range(m):
            acc -= PhiB_d[i, l] * u_ad[l]
        z_tilde[i] = acc                                  # z_tilde as scratch for zh[k+1]
    for i in range(n_z):
        z_hat[i] = z_tilde[i]


class L1(AdaptiveLaw):
    """L1 adaptive augmentation as designed.

    Parameters
    ----------
    design : AdaptiveDesign
    gains : L1Gains, or any object with its attributes (the scenario's validated ``l1``
        section is one: a gain goes from YAML to the law's buffer without a copy between)

    Raises
    ------
    ValueError
        For a filter above :data:`MAX_BANDWIDTH_FRACTION_OF_NYQUIST` of the Nyquist rate, a
        bad order or adaptation form, a gradient form without a positive gamma, or a failed
        (L6) with a stated ``L``.
    """

    name = "l1"
    law_id = LAW_ID

    def __init__(self, design: AdaptiveDesign, gains: L1Gains):
        dt = design.dt_s
        nyquist = np.pi / dt
        f, a, lipschitz_bound = gains.filter, gains.adaptation, gains.lipschitz_bound
        if not 0 < f.bandwidth_rad_s <= MAX_BANDWIDTH_FRACTION_OF_NYQUIST * nyquist:
            raise ValueError(f"bandwidth_rad_s = {f.bandwidth_rad_s:g} rad/s: the filter must lie "
                             f"in (0, {MAX_BANDWIDTH_FRACTION_OF_NYQUIST:g} x Nyquist] = (0, "
                             f"{MAX_BANDWIDTH_FRACTION_OF_NYQUIST * nyquist:.4g}] rad/s at dt_s = {dt:g} s")
        if not 1 <= f.order <= MAX_FILTER_ORDER:
            raise ValueError(f"order = {f.order}: 1..{MAX_FILTER_ORDER}")
        if a.type not in ADAPTATIONS:
            raise ValueError(f"adaptation {a.type!r} is not one of {sorted(ADAPTATIONS)}")
        if a.type == "gradient" and not (a.gamma or 0.0) > 0:
            raise ValueError("gamma must be > 0 for the gradient adaptation")
        model = design.model
        A, B_hat, B_d = model.A_hat, model.B_hat, model.B_delta
        n_z, k, m = design.n_z, design.n_commands, design.n_controls
        Ad, Phi = zoh_discretize(A, np.eye(n_z), dt)              # e^{AT}, int_0^T e^{At} dt
        A_f, B_f, C_f = low_pass(f.bandwidth_rad_s, f.order)
        Afd, Bfd = zoh_discretize(A_f, B_f, dt)
        self.gains, self.n_controls, self.lipschitz_bound = gains, m, lipschitz_bound
        self.g_l1 = l1_norm_G(A, B_d, f.bandwidth_rad_s, f.order)
        if lipschitz_bound is not None and self.g_l1 * lipschitz_bound >= 1.0:
            raise ValueError(f"the L1 design condition ||G||_L1 L < 1 fails: ||G||_L1 = "
                             f"{self.g_l1:.4g}, L = {lipschitz_bound:g} (it holds for L < "
                             f"{1 / self.g_l1:.4g}); raise bandwidth_rad_s or lower L")
        values = {F.Ad: Ad, F.PhiB_hat: Phi @ B_hat, F.PhiB_delta: Phi @ B_d, F.Phi: Phi,
                  F.K_pc: -np.linalg.solve(Phi, Ad), F.B_pinv: np.linalg.pinv(B_d),
                  F.P: design.P, F.Af: Afd, F.Bf: Bfd[:, 0], F.Cf: C_f[0],
                  F.adaptation: float(ADAPTATIONS[a.type]), F.gamma: a.gamma or 0.0,
                  F.bound: a.bound or 0.0, F.tolerance: a.tolerance}
        initial = {F.z_hat: 0.0, F.sigma_hat: 0.0, F.x_f: 0.0, F.started: 0.0}
        super().__init__(design, law_layout(n_z, k, m, f.order), values, initial)

    @property
    def signal_names(self) -> tuple[str, ...]:
        return (("l1_sigma_norm",) + vector_names("l1_sigma_m", self.n_controls)
                + ("l1_prediction_error_norm",))

    def info(self) -> dict:
        f, a = self.gains.filter, self.gains.adaptation
        return {**super().info(), "filter_bandwidth_rad_s": f.bandwidth_rad_s,
                "filter_order": f.order, "adaptation": a.type,
                "gamma": a.gamma if a.type == "gradient" else None,
                "projection_bound": a.bound if a.type == "gradient" else None,
                "l1_norm_G": self.g_l1, "lipschitz_bound_covered": 1.0 / self.g_l1}

    def checks(self) -> dict:
        L = self.lipschitz_bound
        return {"l1_condition": {
            "l1_norm_G": self.g_l1, "largest_L_covered": 1.0 / self.g_l1,
            "stated_L": L, "holds": None if L is None else bool(self.g_l1 * L < 1.0)}}
