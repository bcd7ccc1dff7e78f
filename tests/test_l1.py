"""L1 adaptive augmentation (controllers/adaptive/l1.py): the design condition's L1 norm,
exact cancellation of a constant matched disturbance (C(0) = 1), and every key of the
``l1`` section validated."""

import math

import numpy as np
import pytest
import yaml

from bench.cli import main
from controllers.adaptive.l1 import l1_norm_G


def test_the_l1_norm_of_G_is_that_of_its_impulse_response_worked_by_hand():
    """Scalar loop: G(s) = b/(s + a) (1 - w/(s + w)) = b s / ((s + a)(s + w)), whose impulse
    response b (w e^-wt - a e^-at) / (w - a) changes sign once, at t* = ln(w/a)/(w - a);
    its integral is G(0) = 0, so ||G||_L1 = 2 b (e^-a t* - e^-w t*) / (w - a)."""
    a, b, w = 3.0, 2.0, 20.0
    t_star = math.log(w / a) / (w - a)
    exact = 2 * b * (math.exp(-a * t_star) - math.exp(-w * t_star)) / (w - a)
    assert l1_norm_G(np.array([[-a]]), np.array([[b]]), w, 1) == pytest.approx(exact, rel=1e-3)
    # a faster filter leaves less of the uncertainty to H(s): the norm falls with w
    assert l1_norm_G(np.array([[-a]]), np.array([[b]]), 10 * w, 1) < exact / 5


# A first-order plant under a static controller (no integral action) with a constant
# matched disturbance d = 0.5 (the monomial of all-zero exponents):
#   x_dot = -x + 2 (u + d),   u0 = 0.5 x + 1.5 (y_c - x):  A_hat = -3, B_hat = 3.
# The baseline settles at x = (3 y_c + 2 d) / 3, off the reference model's y_c by 2d/3.
PLANT = {"type": "polynomial", "states": ["x"], "inputs": 1,
         "exponents": [[1, 0], [0, 1], [0, 0]], "F": [[-1.0, 2.0, 1.0]], "C": [[1.0]],
         "state_bound": 100.0}
CONTROLLER = {"type": "state_space", "matrices": {
    "A": [[-1.0]], "B": [[2.0]], "C1": [[1.0]], "C2": [[1.0]], "D_xi": [[0.5]], "D_phi": [[1.5]]}}


def _disturbed(tmp_path, law: dict):
    doc = {"description": "constant matched disturbance", "plant": PLANT, "controller": CONTROLLER,
           "command": {"type": "sine", "offset": 1.0, "amplitude": 0.0, "frequency_rad_s": 1.0},
           "duration_s": 20.0, "dt_s": 0.001, **law}
    path = tmp_path / f"disturbed_{len(law)}_{next(iter(law), 'baseline')}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


@pytest.mark.parametrize("law", [
    {"l1": {"enabled": True, "filter": {"bandwidth_rad_s": 10.0}}},
    {"l1": {"enabled": True, "filter": {"bandwidth_rad_s": 10.0, "order": 2},
            "adaptation": {"type": "gradient", "gamma": 2000.0}}},
    {"mrac": {"enabled": True, "gamma": 50.0}},
    {"integral_bias": {"enabled": True, "gamma": 50.0}},
], ids=["l1 piecewise constant", "l1 gradient", "mrac", "integral bias"])
def test_a_constant_matched_disturbance_is_cancelled(tmp_path, law):
    from bench import load_log, run_scenario
    run_scenario(str(_disturbed(tmp_path, {})), out_dir=tmp_path / "baseline", plots=False)
    base = load_log(tmp_path / "baseline")
    assert base["y"].iloc[-1] - base["y_model"].iloc[-1] == pytest.approx(1 / 3, rel=1e-3)
    run_scenario(str(_disturbed(tmp_path, law)), out_dir=tmp_path / "law", plots=False)
    log = load_log(tmp_path / "law")
    assert abs(log["y"].iloc[-1] - log["y_model"].iloc[-1]) < 1e-3
    # the law learned the disturbance: u = u0 - u_c with u_c = u_ad -> Delta = d (Eq. 19)
    assert log["u_adaptive"].iloc[-1] == pytest.approx(0.5, abs=1e-2)


@pytest.mark.parametrize("override, key", [
    ("l1.filter.bandwidth_rad_s=0", "l1.filter.bandwidth_rad_s"),
    ("l1.filter.bandwidth_rad_s=1000", "l1.filter"),             # above 0.2 x Nyquist
    ("l1.filter.order=5", "l1.filter.order"),
    ("l1.adaptation={type: gradient}", "l1.adaptation"),
    ("l1.adaptation={type: gradient, gamma: 0}", "l1.adaptation.gamma"),
    ("l1.adaptation={type: gradient, gamma: 100, bound: 1e-300}", "too small to compute with"),
    ("l1.adaptation={type: piecewise_constant, gamma: 3}", "l1.adaptation"),
    ("l1.adaptation={type: sliding}", "l1.adaptation.type"),
    ("l1.lipschitz_bound=1000", "l1.lipschitz_bound"),            # the L1 condition fails
    ("l1.lipschitz_bound=-1", "l1.lipschitz_bound"),
    ("mrac.enabled=true", "mrac.enabled and l1.enabled"),
])
def test_a_bad_l1_key_exits_2_naming_it(override, key, tmp_path, capsys):
    code = main(["run", "simple_l1", "--set", override, "--set", "duration_s=1", "--no-plots",
                 "--out", str(tmp_path / "run")])
    err = capsys.readouterr().err
    assert code == 2, err
    assert key in err, err
    assert not (tmp_path / "run").exists()


def test_the_design_condition_is_reported(tmp_path):
    import json
    from bench import run_scenario
    run_scenario("simple_l1", {"duration_s": 1, "l1.lipschitz_bound": 2.0},
                 out_dir=tmp_path / "run", plots=False)
    check = json.loads((tmp_path / "run" / "summary.json").read_text())["design"]["design_checks"]
    c = check["l1_condition"]
    assert c["holds"] is True and c["stated_L"] == 2.0
    assert c["l1_norm_G"] * 2.0 < 1.0 and c["largest_L_covered"] == pytest.approx(1 / c["l1_norm_G"])


@pytest.mark.parametrize("scenario, column", [("simple_mrac", "mrac_theta_norm"), ("simple_l1", "l1_sigma_norm"),
                                              ("simple_l1", "l1_prediction_error_norm")])
def test_a_law_s_logged_norm_is_a_summary_metric(tmp_path, scenario, column):
    """The NN's nn_weight_norm had its peak in summary.json; MRAC's and L1's norms had none."""
    from bench import load_log, run_scenario
    out = run_scenario(scenario, {"duration_s": 3}, out_dir=tmp_path, plots=False)
    peak = float(np.abs(load_log(tmp_path)[column]).max())
    assert out.summary["metrics"][f"peak_{column}"] == pytest.approx(peak) and peak > 0
