"""The flight example's baseline alpha autopilot (Fig. 13, Eqs. 41-50).

Units: alpha in rad (perturbation about trim), q in rad/s, elevon in rad
(perturbation about trim, positive trailing edge down), time in s.

Inner loop: pitch-rate inversion (explicit model following)
-----------------------------------------------------------
The q row of the design model, Eq. (41), is ``q_dot = M_a alpha + M_q q + M_d delta``.
Demanding the first-order response ``q_dot_des = (q_c - q) / tau_q`` and solving
for the elevon gives the inverting law::

    delta = (q_dot_des - M_a alpha - M_q q) / M_d
          = [(q_c - q)/tau_q - M_a alpha - M_q q] / M_d

which yields ``q / q_c = 1 / (tau_q s + 1)`` exactly when the design derivatives
are the true ones (actuator dynamics neglected).  The derivatives are those of
one design point and are never rescheduled (the paper's reading).

Outer loop: PI on alpha, Eq. (48)
---------------------------------
With the fast zero of Eq. (42) neglected, ``alpha/q = k_a a_a / (k_q (s + a_q))``
(Eq. 44).  The PI ``K_p (1 + K_i/s)`` with::

    K_i = a_q,   K_p = k_q omega_n / (2 zeta k_a a_a),   tau_q = 1 / (2 zeta omega_n)   (48)

cancels the plant pole and gives ``H(s) = omega_n^2 / (s^2 + 2 zeta omega_n s + omega_n^2)``.

For the NN augmentation (Eqs. 49-50, ``G_xi = 0``) the plant is the inner loop
with ``G_alpha,q``, states ``x = [alpha, q]``, control ``u = q_c``::

    A = [[-a_q, k_a a_a / k_q], [0, -1/tau_q]],  B = [0, 1/tau_q]',  C1 = [1, 0]
    G_phi: phi_dot = e,  u_phi = K_p K_i phi + K_p e      (e = alpha_c - alpha)
"""

from __future__ import annotations

import math

from dataclasses import dataclass

import numpy as np

from controllers.adaptive.interface import AdaptiveLaw
from controllers.augmented import AugmentedLinearController, PlantInputMap
from controllers.closed_loop import ClosedLoopModel, assemble_closed_loop
from controllers.linear import NominalController, pi_compensator, zero_compensator


@dataclass(frozen=True)
class ShortPeriodDerivatives:
    """The design derivatives of Eq. (41) (rad, s)."""

    z_alpha_over_u0_per_s: float
    m_alpha_per_s2: float
    m_q_per_s: float
    z_delta_over_u0_per_s: float
    m_delta_per_s2: float

    @property
    def A(self) -> np.ndarray:
        """2x2 state matrix of Eq. (41), states [alpha (rad), q (rad/s)]."""
        return np.array([[self.z_alpha_over_u0_per_s, 1.0], [self.m_alpha_per_s2, self.m_q_per_s]])

    @property
    def B(self) -> np.ndarray:
        """2x1 input matrix of Eq. (41), input elevon position (rad)."""
        return np.array([[self.z_delta_over_u0_per_s], [self.m_delta_per_s2]])

    @property
    def k_alpha(self) -> float:
        """Eq. (42): gain of ``G_alpha,delta``, ``Z_d/U0``, 1/s."""
        return self.z_delta_over_u0_per_s

    @property
    def a_alpha(self) -> float:
        """Eq. (42): zero of ``G_alpha,delta``, ``M_d U0/Z_d - M_q``, 1/s."""
        return self.m_delta_per_s2 / self.z_delta_over_u0_per_s - self.m_q_per_s

    @property
    def k_q(self) -> float:
        """Eq. (43): high-frequency gain of ``G_q,delta``, 1/s^2."""
        return self.m_delta_per_s2

    @property
    def a_q(self) -> float:
        """Eq. (43): zero of ``G_q,delta``, ``(M_a Z_d - M_d Z_a) / (U0 M_d)``, 1/s."""
        return (self.m_alpha_per_s2 * self.z_delta_over_u0_per_s
                - self.m_delta_per_s2 * self.z_alpha_over_u0_per_s) / self.m_delta_per_s2

    @property
    def k_alpha_a_alpha(self) -> float:
        """Eq. (42): ``k_a a_a = (Z_d/U0)(M_d U0/Z_d - M_q) = M_d - M_q Z_d/U0``, 1/s^2."""
        return self.m_delta_per_s2 - self.m_q_per_s * self.z_delta_over_u0_per_s

    @property
    def characteristic(self) -> tuple[float, float]:
        """``D(s) = s^2 + c1 s + c0`` of Eqs. (42)-(43): returns ``(c1, c0)`` (1/s, 1/s^2)."""
        c1 = -(self.z_alpha_over_u0_per_s + self.m_q_per_s)
        c0 = self.z_alpha_over_u0_per_s * self.m_q_per_s - self.m_alpha_per_s2
        return c1, c0

    @property
    def short_period_wn_rad_s(self) -> float:
        """Natural frequency of ``D(s)``, rad/s (NaN when ``c0 <= 0``: no oscillatory mode)."""
        c1, c0 = self.characteristic
        return math.sqrt(c0) if c0 > 0 else float("nan")

    @property
    def short_period_zeta(self) -> float:
        """Damping ratio of ``D(s)`` (NaN when ``c0 <= 0``)."""
        c1, c0 = self.characteristic
        return c1 / (2 * math.sqrt(c0)) if c0 > 0 else float("nan")


@dataclass(frozen=True)
class AlphaLoopDesign:
    """Gains of Eq. (48) for a desired (omega_n, zeta) on a set of design derivatives."""

    derivatives: ShortPeriodDerivatives
    omega_n_rad_s: float
    zeta: float

    @property
    def k_i_per_s(self) -> float:
        return self.derivatives.a_q

    @property
    def k_p(self) -> float:
        """``K_p`` of Eq. (48), (rad/s of q_c) per rad of alpha error."""
        d = self.derivatives
        return d.k_q * self.omega_n_rad_s / (2.0 * self.zeta * d.k_alpha_a_alpha)

    @property
    def tau_q_s(self) -> float:
        return 1.0 / (2.0 * self.zeta * self.omega_n_rad_s)

    def outer_loop_plant(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C1)`` of Eq. (49): inner loop plus ``G_alpha,q``, states ``[alpha, q]``."""
        d, tau = self.derivatives, self.tau_q_s
        A = np.array([[-d.a_q, d.k_alpha_a_alpha / d.k_q], [0.0, -1.0 / tau]])
        B = np.array([[0.0], [1.0 / tau]])
        C1 = np.array([[1.0, 0.0]])
        return A, B, C1

    def nominal_controller(self) -> tuple[NominalController, ClosedLoopModel]:
        """The PI of Eq. (50) with ``G_xi = 0``, and the closed loop of Eq. (11) it forms."""
        A, B, C1 = self.outer_loop_plant()
        C2 = np.eye(2)
        inner = zero_compensator(2, 1)
        outer = pi_compensator(self.k_p, self.k_i_per_s, integrator_gain=1.0)   # Eq. (50)
        model = assemble_closed_loop(A, B, C1, C2, inner, outer)
        return NominalController(C1, C2, inner, outer), model

    def as_dict(self) -> dict:
        return {"omega_n_rad_s": self.omega_n_rad_s, "zeta": self.zeta, "k_p": self.k_p,
                "k_i_per_s": self.k_i_per_s, "tau_q_s": self.tau_q_s,
                "a_q_per_s": self.derivatives.a_q, "k_q_per_s2": self.derivatives.k_q,
                "k_alpha_a_alpha_per_s2": self.derivatives.k_alpha_a_alpha}


@dataclass(frozen=True)
class PitchRateInversion:
    """The inverting inner loop: ``delta = g_alpha alpha + g_q q + g_c q_c`` (rad).

    Gains from the design derivatives and ``tau_q`` (module docstring)::

        g_alpha = -M_a / M_d,   g_q = -(M_q + 1/tau_q) / M_d,   g_c = 1 / (tau_q M_d)
    """

    derivatives: ShortPeriodDerivatives
    tau_q_s: float

    @property
    def gains(self) -> tuple[float, float, float]:
        d, tau = self.derivatives, self.tau_q_s
        return (-d.m_alpha_per_s2 / d.m_delta_per_s2,
                -(d.m_q_per_s + 1.0 / tau) / d.m_delta_per_s2,
                1.0 / (tau * d.m_delta_per_s2))


def alpha_autopilot(design: AlphaLoopDesign, inversion: PitchRateInversion, dt_s: float,
                    law: AdaptiveLaw | None = None) -> AugmentedLinearController:
    """Fig. 13: the PI outer alpha loop (optionally augmented on ``q_c`` by an adaptive law) driving the
    inverting q loop.

    The outer loop's ``u`` is ``q_c`` (rad/s, the NN's channel); the inversion is the
    controller's plant-input map ``delta = g_alpha alpha + g_q q + g_c q_c``, logged as
    ``elevon_cmd_dev_rad``.  Measurement ``x = [alpha - alpha_trim (rad), q (rad/s)]``;
    the plant receives the elevon command deviation from trim (rad), shape (1,).
    """
    nominal, model = design.nominal_controller()
    g_alpha, g_q, g_c = inversion.gains
    inner_loop = PlantInputMap(G_x=np.array([[g_alpha, g_q]]), G_u=np.array([[g_c]]),
                               name="elevon_cmd_dev_rad")
    return AugmentedLinearController(nominal, model, dt_s, law, plant_input=inner_loop,
                                     control_label=CONTROL_LABEL, z_labels=Z_LABELS)


#: Name and unit of the outer loop's control ``u = q_c`` (plots).
CONTROL_LABEL = "q_c [rad/s]"
#: Entries of ``z = [phi, alpha, q]`` (plots).
Z_LABELS = ["integral of alpha error [rad s]", "alpha [rad]", "q [rad/s]"]
