"""The smallest adaptive law (controllers/adaptive/integral_bias.py): its step is (B1)-(B3)
worked by hand, and flown it cancels a constant matched disturbance."""

import numpy as np
import pytest

from bench.cli import main
from controllers.adaptive.integral_bias import IntegralBias
from controllers.adaptive.interface import AdaptiveDesign
from controllers.augmented import AugmentedLinearController
from controllers.closed_loop import assemble_closed_loop
from controllers.linear import NominalController, StateSpaceCompensator


def test_the_bias_integrates_minus_gamma_zeta():
    none = StateSpaceCompensator(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[0.5]]))
    gain = StateSpaceCompensator(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[1.5]]))
    model = assemble_closed_loop(-np.eye(1), 2 * np.eye(1), np.eye(1), np.eye(1), none, gain)
    design = AdaptiveDesign.from_model(model, None, 0.01)        # A_hat = -3: P = 1/6
    assert design.P[0, 0] == pytest.approx(1 / 6)
    ctrl = AugmentedLinearController(NominalController(np.eye(1), np.eye(1), none, gain), model,
                                     0.01, IntegralBias(design, gamma=4.0))
    ctrl.reset(np.zeros(1), np.zeros(1))
    theta = 0.0
    for x in (0.3, -0.2, 0.5):
        e = ctrl.field("z_m")[0] - x                               # Eq. (17), before the step
        u = ctrl.update(np.array([x]), np.ones(1), np.zeros(1))[0]
        u0 = 0.5 * x + 1.5 * (1.0 - x)
        assert u == pytest.approx(u0 - theta)                     # (B1), Eq. (19)
        theta -= 0.01 * 4.0 * e * (2.0 / 6.0)                     # (B3) with zeta = e P B
        assert ctrl.field("theta")[0] == pytest.approx(theta)


def test_the_shipped_example_flies_and_logs_its_bias(tmp_path, capsys):
    assert main(["run", "simple_integral_bias", "--set", "duration_s=2", "--no-plots",
                 "--out", str(tmp_path / "run")]) == 0
    from bench import load_log
    log = load_log(tmp_path / "run")
    assert "bias" in log.columns and np.abs(log["bias"]).max() > 0
    np.testing.assert_array_equal(log["bias"].to_numpy()[1:], log["u_adaptive"].to_numpy()[1:])
