"""The paper's simple example (Eqs. 35-40, Table 1) flown through the bench."""

import numpy as np
import pytest

from bench.flight.experiment import run_scenario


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


def _low_frequency_residual_effect(augmented, signal):
    """Peak tracking error that the residual ``signal - Delta`` (t > 10 s) can cause through the
    error dynamics of Eq. (21), ``e_dot = A_hat e + B_Delta r``: its moving average over one
    period of the fastest closed-loop mode (faster parts are filtered by those dynamics) times
    the peak-to-peak gain ||C exp(A_hat t) B_Delta||_1 of the error system."""
    import scipy.signal as ss
    design = augmented.summary["design"]
    A = np.asarray(design["A_hat"])
    B, C = np.array([[0.0], [0.0], [1.0]]), np.array([[0.0, 1.0, 0.0]])    # B_Delta, y = x1
    t = np.linspace(0.0, 30.0, 30001)
    _, h = ss.impulse((A, B, C, [[0.0]]), T=t)
    l1 = np.trapezoid(np.abs(h), t)
    period = 2 * np.pi / np.max(np.abs(np.linalg.eigvals(A)))
    f = augmented.frame[augmented.frame["time_s"] > 10.0]
    r = (signal(f) - f["delta"]).to_numpy()
    n = int(round(period / augmented.frame.attrs["metadata"]["dt_s"]))
    return np.max(np.abs(np.convolve(r, np.ones(n) / n, mode="valid"))) * l1


def test_u_c_cancels_the_model_error_within_the_papers_bound(augmented):
    """Eq. (21): u_c = u_ad - nu_r cancels Delta at the loop's frequencies well enough that what
    is left cannot by itself push the error past the paper's 2.5 % of peak y_m."""
    bound = 0.025 * augmented.summary["metrics"]["peak_y_model"]
    assert _low_frequency_residual_effect(augmented, lambda f: f["u_adaptive"] - f["u_robust"]) < bound


def test_the_learned_output_alone_does_not_cancel_the_model_error(augmented):
    """Issue 11: it is nu_r that cancels; u_ad alone leaves a residual that could drive the
    error well past the paper's bound (the ablation: without nu_r the error is 7.5 %)."""
    bound = 0.025 * augmented.summary["metrics"]["peak_y_model"]
    assert _low_frequency_residual_effect(augmented, lambda f: f["u_adaptive"]) > bound


@pytest.fixture(scope="module")
def short_variants():
    short = {"duration_s": 30}
    return {name: run_scenario("simple_augmented", {**short, **ov}).summary["metrics"]
            for name, ov in (("full", {}), ("no_learning", {"nn.learning": False}),
                             ("no_robust", {"nn.robust": False}))}


def test_switches_remove_their_element(short_variants):
    assert short_variants["no_learning"]["peak_u_adaptive"] == 0.0
    assert short_variants["no_robust"]["peak_u_robust"] == 0.0


def test_learning_reduces_the_error_the_robust_term_leaves(short_variants):
    """READING.md: switch learning and the robustifying term off separately; the robust term
    alone still meets the paper's bound, learning lowers the error further."""
    assert short_variants["full"]["peak_tracking_error_pct"] < short_variants["no_learning"]["peak_tracking_error_pct"]
    assert short_variants["no_learning"]["peak_tracking_error_pct"] < 2.5


def test_without_the_robust_term_the_papers_bound_is_lost(short_variants):
    """Table 1 gains without nu_r: learning alone does not keep the error within 2.5 %."""
    assert short_variants["no_robust"]["peak_tracking_error_pct"] > 2.5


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
