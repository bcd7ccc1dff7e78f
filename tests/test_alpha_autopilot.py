"""The flight example's design (Eqs. 41-50) checked on its own linear models."""

import numpy as np
import pytest
from scipy.signal import StateSpace, lsim

from controllers.alpha_autopilot import AlphaLoopDesign, PitchRateInversion, ShortPeriodDerivatives

D300 = ShortPeriodDerivatives(z_alpha_over_u0_per_s=-1.07, m_alpha_per_s2=-3.8, m_q_per_s=-0.97,
                              z_delta_over_u0_per_s=-0.215, m_delta_per_s2=-6.96)


def test_eq_48_places_the_outer_loop_poles():
    design = AlphaLoopDesign(D300, omega_n_rad_s=3.0, zeta=0.7)
    _, model = design.nominal_controller()
    poles = np.sort_complex(np.linalg.eigvals(model.A_hat))
    wn, z = 3.0, 0.7
    expected = np.sort_complex(np.array([-D300.a_q, -z * wn + 1j * wn * np.sqrt(1 - z * z),
                                         -z * wn - 1j * wn * np.sqrt(1 - z * z)]))
    np.testing.assert_allclose(poles, expected, atol=1e-9)


def test_inversion_gives_first_order_q_response_on_the_design_model():
    """q/q_c = 1/(tau_q s + 1) when the derivatives are exact (Eq. 41 plant)."""
    tau = 0.25
    inv = PitchRateInversion(D300, tau)
    g_a, g_q, g_c = inv.gains
    A = np.array([[D300.z_alpha_over_u0_per_s, 1.0], [D300.m_alpha_per_s2, D300.m_q_per_s]])
    B = np.array([[D300.z_delta_over_u0_per_s], [D300.m_delta_per_s2]])
    K = np.array([[g_a, g_q]])
    closed = StateSpace(A + B @ K, B * g_c, np.array([[0.0, 1.0]]), [[0.0]])
    t = np.linspace(0.0, 3.0, 301)
    _, q, _ = lsim(closed, np.ones_like(t), t)
    np.testing.assert_allclose(q, 1.0 - np.exp(-t / tau), atol=1e-6)


def test_k_alpha_a_alpha_over_k_q_is_near_one_for_a_moment_controlled_wing():
    """Eq. (44) on the aircraft's own linearisation at 300 ft/s: the elevon is a moment
    device (|Z_delta/U0| << |M_delta|), so k_a a_a / k_q = 1 - M_q Z_d / M_d is 1 to within
    |M_q Z_d / M_d| (first order in Z_delta), and a_q -> -Z_alpha/U0 likewise."""
    from bench.flight.build import design_derivatives
    d = design_derivatives(300.0, 5000.0)
    small = abs(d.z_delta_over_u0_per_s / d.m_delta_per_s2)
    assert small < 0.1                                        # a moment-controlled wing
    assert d.k_alpha_a_alpha / d.k_q == pytest.approx(1.0, abs=abs(d.m_q_per_s) * small * 1.001)
    assert d.a_q == pytest.approx(-d.z_alpha_over_u0_per_s, abs=abs(d.m_alpha_per_s2) * small * 1.001)
