"""The smallest adaptive law, and the one to copy: a bias learned by integrating zeta
(law name ``integral_bias``).

It is MRAC (:mod:`controllers.adaptive.mrac`) with the constant regressor ``Phi = 1``::

    u_ad   = theta                                   (B1)  (m,)
    zeta   = e' P B_Delta                            (B2)  as Eq. (33)
    theta <- theta - dt gamma zeta                   (B3)  forward Euler of theta_dot = -gamma zeta

It cancels a constant matched disturbance and nothing else.  Logged signal:
``bias_0..`` (theta, in the control's unit).
"""

from __future__ import annotations

from enum import auto

import numba
import numpy as np

from controllers.adaptive.interface import AdaptiveDesign, AdaptiveLaw
from controllers.interface import vector_names
from controllers.kernels import error_projection
from controllers.workspace import FieldEnum, Layout, matrix, vector

#: This law's case in :func:`controllers.adaptive.dispatch.adaptive_step`.
LAW_ID = 4


class F(FieldEnum):
    """Fields of this law's buffer."""

    PB = auto()       # design: P B_Delta
    gamma = auto()    # gain
    theta = auto()    # state
    zeta = auto()     # scratch


@numba.njit(cache=True)
def step(lws, llay, e, z, y_c, y_c_dot, u0, dt, u_ad, u_r, lsig):
    """``u_ad = theta`` (B1), signals ``[theta]``, then theta to k+1 (B2)-(B3)."""
    theta, zeta = vector(lws, llay, F.theta), vector(lws, llay, F.zeta)
    gamma = lws[llay[F.gamma, 0]]
    error_projection(e, matrix(lws, llay, F.PB), zeta)                         # (B2)
    for j in range(theta.size):
        u_ad[j] = theta[j]                                                     # (B1)
        u_r[j] = 0.0
        lsig[j] = theta[j]
        theta[j] -= dt * gamma * zeta[j]                                       # (B3)


class IntegralBias(AdaptiveLaw):
    """The integral-of-zeta bias as designed: ``gamma`` > 0, theta starts at 0."""

    name = "integral_bias"
    law_id = LAW_ID

    def __init__(self, design: AdaptiveDesign, gamma: float):
        m = design.n_controls
        self.gamma, self.n_controls = float(gamma), m
        layout = Layout(F, {F.PB: (design.n_z, m), F.gamma: (), F.theta: (m,), F.zeta: (m,)})
        super().__init__(design, layout, {F.PB: design.PB, F.gamma: self.gamma},
                         {F.theta: np.zeros(m)})

    @property
    def signal_names(self) -> tuple[str, ...]:
        return vector_names("bias", self.n_controls)
