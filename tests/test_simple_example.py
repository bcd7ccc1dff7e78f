"""The paper's simple example (Eqs. 35-40, Table 1) flown through the bench."""

import numpy as np
import pytest

from bench.experiment import run_scenario


@pytest.fixture(scope="module")
def augmented():
    return run_scenario("simple_augmented")


@pytest.fixture(scope="module")
def baseline():
    return run_scenario("simple_baseline")


def test_nn_keeps_position_error_within_paper_bound(augmented):
    """Paper, Fig. 9: with the NN the position error stays within 2.5 % of peak y_m."""
    m = augmented.summary["metrics"]
    assert not augmented.result.departed
    assert m["peak_tracking_error_pct"] < 2.5


def test_baseline_does_not_track_but_stays_bounded(baseline):
    """Paper, Figs. 5-6: the nominal controller does not stabilise the true plant;
    its states stay bounded (limit cycle)."""
    m = baseline.summary["metrics"]
    assert not baseline.result.departed
    assert m["peak_tracking_error_pct"] > 50.0
    x = baseline.frame[["x1", "x2"]].to_numpy()
    assert np.all(np.isfinite(x)) and np.max(np.abs(x)) < 10.0


def test_baseline_oscillates_in_a_limit_cycle_not_a_decay(baseline):
    """The last 20 s still swing about the command: the error does not decay."""
    tail = baseline.frame[baseline.frame["time_s"] > 80.0]
    err = (tail["y"] - tail["y_model"]).to_numpy()
    assert np.std(err) > 0.2


def test_nominal_plant_follows_the_response_model():
    """With Delta = 0 the closed loop is the response model (Eq. 18): e stays ~0."""
    out = run_scenario("simple_baseline", {"plant.type": "simple_nominal", "duration_s": 30})
    assert out.summary["metrics"]["peak_tracking_error_pct"] < 0.1


def test_nn_output_approximates_the_model_error(augmented):
    """u_c = u_ad - nu_r should cancel Delta (Eq. 21): their difference is small next to Delta."""
    f = augmented.frame
    f = f[f["time_s"] > 10.0]
    u_c = f["u_adaptive"] - f["u_robust"]
    # Delta acts through B_Delta; the residual of the cancellation is a fraction of Delta itself
    resid = np.sqrt(np.mean((u_c - f["delta"]) ** 2))
    assert resid < 0.5 * np.sqrt(np.mean(f["delta"] ** 2))


def test_robust_term_alone_still_tracks_learning_does_some_of_the_work():
    """READING.md: switch learning and the robustifying term off separately."""
    short = {"duration_s": 30}
    no_learning = run_scenario("simple_augmented", {**short, "nn.learning": False})
    no_robust = run_scenario("simple_augmented", {**short, "nn.robust": False})
    full = run_scenario("simple_augmented", short)
    e_full = full.summary["metrics"]["peak_tracking_error_pct"]
    e_nolearn = no_learning.summary["metrics"]["peak_tracking_error_pct"]
    assert no_learning.summary["metrics"]["peak_u_adaptive"] == 0.0
    assert no_robust.summary["metrics"]["peak_u_robust"] == 0.0
    assert e_full < e_nolearn      # learning reduces the error the robust term leaves
    assert e_nolearn < 2.5


def test_runs_are_deterministic():
    a = run_scenario("simple_augmented", {"duration_s": 5})
    b = run_scenario("simple_augmented", {"duration_s": 5})
    np.testing.assert_array_equal(a.result.data, b.result.data)


def test_boundary_layer_on_the_sign_term_removes_the_chatter(augmented):
    """The exact zeta/|zeta| of Eq. (31), sampled at 1 kHz, switches u every step; a
    boundary layer eps = 1e-3 keeps the tracking within the paper's bound with a smooth u."""
    smooth = run_scenario("simple_augmented", {"nn.zeta_epsilon": 1e-3, "duration_s": 30})
    m = smooth.summary["metrics"]
    assert augmented.summary["metrics"]["peak_u_rate_per_s"] > 1e3
    assert m["peak_u_rate_per_s"] < 100.0
    assert m["peak_tracking_error_pct"] < 2.5


def test_the_digital_loop_converges_at_first_order_in_dt():
    """The controller holds u over a step and integrates the weights by forward Euler: a
    first-order method, so halving dt halves the distance to the continuous-time limit.
    RMS tracking error over the first two transitions (15 s), dt = 1, 0.5, 0.25, 0.125 ms:
    the error decreases monotonically and the observed order log2(d_k / d_k+1) of the
    successive differences is 1 within 0.25 (the two finest pairs; docs/paper_notes.md has
    the table for the whole run)."""
    dts = [1e-3, 5e-4, 2.5e-4, 1.25e-4]
    rms = [run_scenario("simple_augmented", {"dt_s": dt, "duration_s": 15})
           .summary["metrics"]["rms_tracking_error"] for dt in dts]
    d = np.diff(rms)
    assert np.all(d < 0)
    orders = np.log2(d[:-1] / d[1:])
    assert np.all(np.abs(orders - 1.0) < 0.25), orders
