"""Eqs. (11)-(14), the Lyapunov equation and Eq. (25), built by the project's own code."""

import numpy as np
import pytest

from bench.sim.plants.simple import A_NOMINAL, B_NOMINAL, C1_NOMINAL, F_U
from controllers.closed_loop import assemble_closed_loop, contraction_measure, lyapunov_p
from controllers.linear import (StateSpaceCompensator, pi_compensator,
                                state_feedback_compensator, zero_compensator)

PRINTED_A_HAT = np.array([[0.0, -2.2, 0.0], [0.0, 0.0, 1.0], [7.3, -16.3, -6.0]])
PRINTED_B_HAT = np.array([[2.2], [0.0], [7.3]])


def simple_closed_loop():
    inner = state_feedback_compensator([[8.0, 4.0]])
    outer = pi_compensator(7.3, 2.2, integrator_gain=2.2)
    return assemble_closed_loop(A_NOMINAL, B_NOMINAL, C1_NOMINAL, np.eye(2), inner, outer)


def test_assembly_reproduces_the_printed_simple_example():
    model = simple_closed_loop()
    np.testing.assert_allclose(model.A_hat, PRINTED_A_HAT, atol=1e-12)
    np.testing.assert_allclose(model.B_hat, PRINTED_B_HAT, atol=1e-12)
    np.testing.assert_allclose(model.B_delta.ravel(), [0.0, 0.0, 1.0])
    np.testing.assert_allclose(model.C.ravel(), [0.0, 1.0, 0.0])


def test_printed_gain_order_does_not_reproduce_a_hat():
    """READING.md: K = [4 8] as printed gives another A_hat; the order matters."""
    inner = state_feedback_compensator([[4.0, 8.0]])
    outer = pi_compensator(7.3, 2.2, integrator_gain=2.2)
    model = assemble_closed_loop(A_NOMINAL, B_NOMINAL, C1_NOMINAL, np.eye(2), inner, outer)
    assert not np.allclose(model.A_hat, PRINTED_A_HAT)


def test_a_hat_is_hurwitz():
    assert simple_closed_loop().is_hurwitz()


def _routh_hurwitz_stable(A) -> bool:
    """Independently of eigenvalues: det(sI - A) = s^3 + c1 s^2 + c2 s + c3 with c1 = -tr A,
    c2 = sum of the principal 2x2 minors, c3 = -det A; stable iff all c > 0 and c1 c2 > c3."""
    c1 = -np.trace(A)
    c2 = sum(A[i, i] * A[j, j] - A[i, j] * A[j, i] for i in range(3) for j in range(i + 1, 3))
    c3 = -np.linalg.det(A)
    return bool(c1 > 0 and c2 > 0 and c3 > 0 and c1 * c2 > c3)


def test_the_assembled_a_hat_passes_routh_hurwitz_as_is_hurwitz_says():
    """The criterion on the matrix the code assembles agrees with is_hurwitz, for the
    simple example's design and for a destabilising one (so the check is not vacuous)."""
    stable = simple_closed_loop()
    unstable = assemble_closed_loop(A_NOMINAL, B_NOMINAL, C1_NOMINAL, np.eye(2),
                                    state_feedback_compensator([[-8.0, 4.0]]),
                                    pi_compensator(7.3, 2.2, integrator_gain=2.2))
    assert _routh_hurwitz_stable(stable.A_hat) and stable.is_hurwitz()
    assert not _routh_hurwitz_stable(unstable.A_hat) and not unstable.is_hurwitz()


def test_is_hurwitz_refuses_a_destabilising_design():
    """A positive-feedback state gain makes the loop unstable: is_hurwitz must say so."""
    inner = state_feedback_compensator([[-8.0, 4.0]])
    outer = pi_compensator(7.3, 2.2, integrator_gain=2.2)
    model = assemble_closed_loop(A_NOMINAL, B_NOMINAL, C1_NOMINAL, np.eye(2), inner, outer)
    assert not model.is_hurwitz()


def test_lyapunov_p_solves_the_equation_and_is_positive_definite():
    model = simple_closed_loop()
    Q = np.diag([10.0, 1.0, 0.1])
    P = lyapunov_p(model.A_hat, Q)
    np.testing.assert_allclose(model.A_hat.T @ P + P @ model.A_hat + Q, 0.0, atol=1e-10)
    assert np.all(np.linalg.eigvalsh(P) > 0)


def test_lyapunov_refuses_an_unstable_a_hat():
    with pytest.raises(ValueError, match="not Hurwitz"):
        lyapunov_p(np.array([[0.1, 0.0], [0.0, -1.0]]), np.eye(2))


def test_contraction_measure_of_eq_39_is_one_half():
    assert contraction_measure(B_NOMINAL, F_U["simple_true"]) == pytest.approx(0.5, abs=1e-12)
    assert contraction_measure(B_NOMINAL, F_U["simple_nominal"]) == pytest.approx(0.0, abs=1e-12)


def test_contraction_measure_exceeds_one_when_control_power_is_underestimated_3x():
    """Eq. (28): the design may not underestimate the control power by more than 2x."""
    assert contraction_measure(B_NOMINAL, 3.0 * B_NOMINAL) == pytest.approx(2.0)


def test_generic_mimo_assembly_matches_direct_interconnection():
    """A 3-state, 2-input plant with a dynamic inner compensator: Eq. (11) against the
    closed loop derived by substituting the compensator outputs by hand."""
    rng = np.random.default_rng(3)
    n, m = 3, 2
    A, B = rng.normal(size=(n, n)), rng.normal(size=(n, m))
    C1, C2 = rng.normal(size=(1, n)), np.eye(n)
    inner = StateSpaceCompensator(A=-np.eye(1), B=rng.normal(size=(1, n)),
                                  C=rng.normal(size=(m, 1)), D=rng.normal(size=(m, n)))
    outer = StateSpaceCompensator(A=np.zeros((1, 1)), B=np.ones((1, 1)),
                                  C=rng.normal(size=(m, 1)), D=rng.normal(size=(m, 1)))
    model = assemble_closed_loop(A, B, C1, C2, inner, outer)
    xi, phi, x, yc = rng.normal(size=1), rng.normal(size=1), rng.normal(size=n), rng.normal(size=1)
    u = inner.C @ xi + inner.D @ (C2 @ x) + outer.C @ phi + outer.D @ (yc - C1 @ x)
    z_dot = np.concatenate([inner.A @ xi + inner.B @ (C2 @ x),
                            outer.A @ phi + outer.B @ (yc - C1 @ x),
                            A @ x + B @ u])
    z = np.concatenate([xi, phi, x])
    np.testing.assert_allclose(model.A_hat @ z + model.B_hat @ yc, z_dot, atol=1e-12)


def test_zero_inner_compensator_gives_the_outer_loop_alone():
    outer = pi_compensator(2.0, 0.5)
    model = assemble_closed_loop([[-1.0]], [[1.0]], [[1.0]], [[1.0]], zero_compensator(1, 1), outer)
    np.testing.assert_allclose(model.A_hat, [[0.0, -1.0], [1.0, -3.0]])


def _baseline_controller(dt_s):
    from controllers.augmented import AugmentedLinearController
    from controllers.linear import NominalController
    inner = state_feedback_compensator([[8.0, 4.0]])
    outer = pi_compensator(7.3, 2.2, integrator_gain=2.2)
    nominal = NominalController(C1_NOMINAL, np.eye(2), inner, outer)
    return AugmentedLinearController(nominal, simple_closed_loop(), dt_s)


def test_nominal_control_is_eq_10_for_the_simple_example():
    """u0 = u_xi + u_phi = -(8 x1 + 4 x2) + 7.3 phi + 7.3 (y_c - x1)."""
    ctrl = _baseline_controller(0.01)
    x, y_c, y_c_dot = np.array([0.3, -0.2]), np.array([1.0]), np.zeros(1)
    ctrl.reset(x, y_c)
    u0 = ctrl.update(x, y_c, y_c_dot)[0]
    assert u0 == pytest.approx(-(8 * 0.3 - 4 * 0.2) + 7.3 * (1.0 - 0.3))
    phi = ctrl.field("c")[0]                         # phi <- phi + 2.2 (y_c - x1) dt (exact ZOH)
    assert phi == pytest.approx(2.2 * 0.7 * 0.01)
    assert ctrl.update(x, y_c, y_c_dot)[0] == pytest.approx(u0 + 7.3 * phi)


def test_response_model_matches_the_continuous_closed_loop():
    """The zero-order-hold response model reproduces z_m_dot = A_hat z_m + B_hat y_c
    exactly for a held command (unit step from rest): the y_model the controller logs."""
    from scipy.signal import StateSpace, lsim
    model = simple_closed_loop()
    dt = 0.01
    ctrl = _baseline_controller(dt)
    x, y_c, y_c_dot = np.zeros(2), np.ones(1), np.zeros(1)
    ctrl.reset(x, y_c)
    y_model = ctrl.signal_names.index("y_model")
    y = []
    for _ in range(500):
        ctrl.update(x, y_c, y_c_dot)
        y.append(ctrl.signals[y_model])
    t = np.arange(500) * dt
    _, y_ct, _ = lsim(StateSpace(model.A_hat, model.B_hat, model.C, [[0.0]]), np.ones_like(t), t)
    np.testing.assert_allclose(y, y_ct, atol=1e-9)
    assert y[-1] == pytest.approx(1.0, abs=0.02)      # PI: unit DC gain
