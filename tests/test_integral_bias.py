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


@pytest.mark.parametrize("scenario", ["simple_augmented", "simple_mrac", "simple_l1", "simple_integral_bias"])
def test_a_run_describes_its_adaptive_law(scenario, tmp_path):
    """summary.json carries the law's name and the design every law shares: B_delta, Q, and a
    P that solves A_hat' P + P A_hat + Q = 0, with P B_delta."""
    import json
    from bench import run_scenario
    run_scenario(scenario, {"duration_s": 0.5}, out_dir=tmp_path / "run", plots=False)
    d = json.loads((tmp_path / "run" / "summary.json").read_text())["design"]
    A, P, Q, B = (np.array(d[k]) for k in ("A_hat", "P", "Q", "B_delta"))
    np.testing.assert_allclose(A.T @ P + P @ A + Q, 0.0, atol=1e-9 * np.abs(P).max())
    np.testing.assert_allclose(np.array(d["P_B_delta"]), P @ B, rtol=1e-12)
    assert d["adaptive_law"] == {"simple_augmented": "sharma_calise_nn"}.get(scenario, scenario[7:])


def _one_state_loop():
    none = StateSpaceCompensator(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[0.5]]))
    gain = StateSpaceCompensator(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[1.5]]))
    model = assemble_closed_loop(-np.eye(1), 2 * np.eye(1), np.eye(1), np.eye(1), none, gain)
    return NominalController(np.eye(1), np.eye(1), none, gain), model


def test_a_law_whose_step_has_no_branch_in_the_dispatch_is_refused_when_flown():
    """A new law whose branch in controllers/adaptive/dispatch.py is missing flew as the
    baseline (u_ad = 0), and its run was reported as flown."""
    class Undispatched(IntegralBias):
        law_id = 97

    nominal, model = _one_state_loop()
    ctrl = AugmentedLinearController(nominal, model, 0.01,
                                     Undispatched(AdaptiveDesign.from_model(model, None, 0.01), gamma=4.0))
    ctrl.reset(np.zeros(1), np.zeros(1))
    with pytest.raises(ValueError, match=r"adaptive_step has no branch for this law's law_id"):
        ctrl.update(np.array([0.3]), np.ones(1), np.zeros(1))


@pytest.mark.parametrize("law_id, taken", [(4, r"law_id 4 is already controllers\.adaptive\.integral_bias\.IntegralBias's"),
                                           (0, r"law_id 0 is the baseline's")])
def test_a_law_id_that_is_taken_is_refused(law_id, taken):
    """A copied law that keeps its original's LAW_ID flew the original's step on its own buffer."""
    with pytest.raises(TypeError, match=taken):
        type("Copied", (IntegralBias,), {"law_id": law_id})
