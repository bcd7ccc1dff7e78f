"""The NN update law is the one that cancels the weight-error terms of the Lyapunov derivative.

With V = 1/2 e'Pe + 1/2 tr(W1~' G1^-1 W1~) + 1/2 tr(W2~' G2^-1 W2~) and the error dynamics
e_dot = A_hat e + B_Delta (u_ad - Delta - nu_r), the weight errors enter V_dot through
zeta (u_ad(W_hat) - u_ad(W*)), whose first-order part is (paper's Taylor expansion)

    zeta [ W2~' (sigma - sigma' W1_hat' xbar) + W2_hat' sigma' W1~' xbar ].

Eq. (34) with lambda = 0 must make tr(W1~' G1^-1 W1_dot) + tr(W2~' G2^-1 W2_dot) equal to
minus that, for every W~.  The first-order part is computed here by finite differences
of the network output, independently of the update-law code.
"""

import numpy as np
import pytest

from controllers.adaptive.sharma_calise import NNGains, initial_weights, weight_derivatives


def nn_output(W1, W2, xbar, a, hidden_bias=1.0):
    """Eqs. (29)-(30) written out independently of the controller code."""
    s = 1.0 / (1.0 + np.exp(-a * (xbar @ W1)))
    return np.concatenate([[hidden_bias], s]) @ W2

GAINS = NNGains(gamma1=100.0, gamma2=1000.0, lambda1=0.0, lambda2=0.0, k_z=10.0, k_v=1.0,
                z_bar=100.0, activation_potential=0.7)


def _random_case(seed, n_in=8, n_h=5, m=2):
    rng = np.random.default_rng(seed)
    W1 = rng.normal(scale=0.5, size=(n_in, n_h))
    W2 = rng.normal(scale=0.5, size=(n_h + 1, m))
    xbar = np.concatenate([[1.0], rng.normal(size=n_in - 1)])
    zeta = rng.normal(size=m)
    dW1 = rng.normal(size=W1.shape)
    dW2 = rng.normal(size=W2.shape)
    return W1, W2, xbar, zeta, dW1, dW2


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_update_law_cancels_the_lyapunov_weight_terms(seed):
    W1, W2, xbar, zeta, W1t, W2t = _random_case(seed)
    a = GAINS.activation_potential
    h = 1e-6
    # directional derivative of u_ad along (W1t, W2t), by central differences
    d_out = (nn_output(W1 + h * W1t, W2 + h * W2t, xbar, a)
             - nn_output(W1 - h * W1t, W2 - h * W2t, xbar, a)) / (2 * h)
    # = W2t' sigma + W2' sigma' W1t' xbar.  The paper's form moves W2t' sigma' W1' xbar
    # from the W2 term (the rest of it is bounded by the ideal weights):
    s = 1.0 / (1.0 + np.exp(-a * (xbar @ W1)))
    w2t_sigma_prime_w1_x = W2t[1:].T @ (a * s * (1 - s) * (xbar @ W1))
    weight_terms = zeta @ (d_out - w2t_sigma_prime_w1_x)
    W1_dot, W2_dot = weight_derivatives(W1, W2, xbar, zeta, GAINS)
    lyap = (np.sum(W1t * W1_dot) / GAINS.gamma1 + np.sum(W2t * W2_dot) / GAINS.gamma2)
    assert lyap == pytest.approx(-weight_terms, rel=1e-6, abs=1e-9)
    assert abs(weight_terms) > 1e-3  # the check is not vacuous


def test_e_modification_pulls_weights_toward_zero_when_zeta_is_large():
    W1, W2, xbar, zeta, _, _ = _random_case(4)
    gains = NNGains(gamma1=1.0, gamma2=1.0, lambda1=0.5, lambda2=0.5, k_z=0.0, k_v=0.0,
                    z_bar=0.0, activation_potential=1.0)
    no_mod = NNGains(**{**gains.__dict__, "lambda1": 0.0, "lambda2": 0.0})
    d1, d2 = weight_derivatives(W1, W2, xbar, zeta, gains)
    n1, n2 = weight_derivatives(W1, W2, xbar, zeta, no_mod)
    norm = np.linalg.norm(zeta)
    np.testing.assert_allclose(d1 - n1, -0.5 * norm * W1)
    np.testing.assert_allclose(d2 - n2, -0.5 * norm * W2)


PB = np.array([[0.3], [0.2], [1.1]])
K_Z, K_V, Z_BAR = 10.0, 1.0, 100.0


def _nu_r(e, eps=0.0, Z_norm=1.0):
    """Eq. (31) through the compiled functions the controller step calls."""
    from controllers.adaptive.sharma_calise import error_projection, robustifying_term
    zeta, nu_r = np.zeros(1), np.zeros(1)
    zeta_norm = error_projection(np.asarray(e, dtype=float), PB, zeta)
    robustifying_term(np.asarray(e, dtype=float), zeta, zeta_norm, Z_norm, K_Z, K_V, Z_BAR, eps, nu_r)
    return nu_r[0], zeta[0]


def test_robust_term_is_zero_and_finite_at_zero_error():
    nu_r, _ = _nu_r(np.zeros(3))
    assert nu_r == 0.0


def test_robust_term_matches_eq_31():
    e = np.array([0.01, -0.02, 0.03])
    nu_r, zeta = _nu_r(e, Z_norm=2.5)
    assert zeta == pytest.approx(e @ PB[:, 0])
    expected = K_Z * (2.5 + Z_BAR) * np.sign(zeta) * np.linalg.norm(e) + K_V * zeta
    assert nu_r == pytest.approx(expected, rel=1e-12)


def _jump_through_zero(delta, eps):
    """|nu_r| change as zeta crosses zero from -delta*1.1 to +delta*1.1, ||e|| = 0.18 held."""
    e_minus, e_plus = np.array([0.1, -0.15, -delta]), np.array([0.1, -0.15, delta])
    return abs(_nu_r(e_plus, eps=eps)[0] - _nu_r(e_minus, eps=eps)[0])


def test_exact_sign_term_jumps_by_twice_its_gain_however_small_the_crossing():
    gain = K_Z * (1.0 + Z_BAR) * np.linalg.norm([0.1, -0.15, 0.0])
    for delta in (1e-6, 1e-9, 1e-12):
        assert _jump_through_zero(delta, 0.0) == pytest.approx(2 * gain, rel=1e-6)


def test_smoothed_sign_term_is_continuous_through_zero_zeta():
    """With eps > 0 the jump vanishes with the crossing (slope ~gain/eps through 0): a crossing
    100x smaller gives a jump 100x smaller; the exact law's stays 2 K_z (||Z|| + Zbar) ||e||."""
    eps = 1e-3
    big, small = _jump_through_zero(1e-5, eps), _jump_through_zero(1e-7, eps)
    assert small == pytest.approx(big / 100.0, rel=1e-3)
    assert big < 0.05 * _jump_through_zero(1e-5, 0.0)


def _augmented_simple(learning=True, robust=True):
    from bench.flight.build import assemble
    from bench.config.scenario import load_scenario
    scenario, _ = load_scenario("simple_augmented", {"nn.learning": learning, "nn.robust": robust})
    return assemble(scenario).controller


def test_learning_off_freezes_weights_and_robust_off_zeroes_nu_r():
    """From weights that are not zero (the shipped W2 starts at 0, so a frozen u_ad = 0 would
    prove nothing): the weights stay, and u_ad is the frozen network's output (Eqs. 29-30)."""
    from controllers.adaptive.sharma_calise import SharmaCaliseNN
    law = _augmented_simple().law
    rng = np.random.default_rng(5)
    W2 = rng.normal(size=law.field("W2").shape)
    gains = NNGains(**{**{f: getattr(law.gains, f) for f in NNGains.__dataclass_fields__},
                       "learning": False, "robust": False})
    frozen = SharmaCaliseNN(law.design, gains, law.field("W1"), W2)
    from controllers.augmented import AugmentedLinearController
    base = _augmented_simple()
    ctrl = AugmentedLinearController(base.nominal, base.model, base.dt_s, frozen)
    x = np.array([0.1, 0.2])
    ctrl.reset(np.zeros(2), np.zeros(1))
    W1 = ctrl.field("W1").copy()
    for _ in range(10):
        ctrl.update(x, np.ones(1), np.zeros(1))
    assert np.any(ctrl.field("e") != 0.0)                       # there was an error to learn from
    np.testing.assert_array_equal(ctrl.field("W1"), W1)
    np.testing.assert_array_equal(ctrl.field("W2"), W2)
    assert ctrl.field("u_r")[0] == 0.0
    xbar = ctrl.law.field("xbar")                               # the last step's input
    expected = nn_output(W1, W2, xbar, gains.activation_potential)
    assert ctrl.field("u_ad")[0] == pytest.approx(expected[0], rel=1e-12)
    assert abs(expected[0]) > 1e-3


def test_weights_move_along_minus_gradient_of_zeta_u_ad():
    """One Euler step of Eq. (34) reduces zeta * u_ad for a fixed input (learning acts to
    cancel the error's drive)."""
    from controllers.adaptive.sharma_calise import (error_projection, hidden_layer, weight_update)
    W1, W2 = initial_weights(8, 4, 1, seed=0, w1_scale=0.1)
    W2 = W2 + 0.05
    xbar = np.linspace(1.0, -1.0, 8)
    e = np.array([0.0, 0.0, 0.05])
    zeta = np.zeros(1)
    zeta_norm = error_projection(e, PB, zeta)
    w, sigma = np.zeros(4), np.ones(5)
    before = nn_output(W1, W2, xbar, 1.0)
    hidden_layer(W1, xbar, 1.0, w, sigma)
    weight_update(W1, W2, xbar, w, sigma, zeta, zeta_norm, 100.0, 1000.0, 0.01, 0.01, 1.0, 1e-3)
    after = nn_output(W1, W2, xbar, 1.0)
    assert zeta[0] * (after[0] - before[0]) < 0
