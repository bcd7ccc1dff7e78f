"""MRAC with projection (controllers/adaptive/mrac.py): its update law is the one that
cancels the parameter-error term of the Lyapunov derivative, the projection keeps every
column of Theta inside its bound, and every key of the ``mrac`` section is validated."""

import numpy as np
import pytest

from bench.cli import main
from controllers.adaptive.interface import AdaptiveDesign
from controllers.adaptive.mrac import MRAC, MRACGains, Regressor, projection
from controllers.closed_loop import assemble_closed_loop
from controllers.linear import StateSpaceCompensator


def _design(seed, n=2, m=1):
    """A Hurwitz Eq. (11) loop: x = [position, velocity], PI on the position."""
    A = np.array([[0.0, 1.0], [-2.0, -1.5]])          # a damped plant under a PI loop
    B = np.array([[0.0], [0.5 + 0.4 * seed]])
    C1 = np.eye(n)[:1]
    none = StateSpaceCompensator(np.zeros((0, 0)), np.zeros((0, n)), np.zeros((m, 0)), np.zeros((m, n)))
    pi = StateSpaceCompensator(np.zeros((1, 1)), np.ones((1, 1)), np.ones((m, 1)), np.full((m, 1), 2.0))
    model = assemble_closed_loop(A, B, C1, np.eye(n), none, pi)
    return AdaptiveDesign.from_model(model, None, 0.01)


def _theta_rate(law, e, z):
    """Theta_dot of one compiled step: (Theta[k+1] - Theta[k]) / dt."""
    from controllers.adaptive.mrac import step
    m = law.n_controls
    before = law.field("Theta").copy()
    u_ad, u_r, sig = np.zeros(m), np.zeros(m), np.zeros(len(law.signal_names))
    step(law.buffer, law.layout.table, e, z, np.zeros(1), np.zeros(1), np.zeros(m),
         law.design.dt_s, u_ad, u_r, sig)
    return (law.field("Theta") - before) / law.design.dt_s


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_update_law_cancels_the_lyapunov_parameter_term(seed):
    """V = e'Pe + tr(Theta~' G^-1 Theta~), e_dot = A_hat e + B_Delta Theta~' Phi: the term
    2 e' P B_Delta Theta~' Phi + 2 tr(Theta~' G^-1 Theta_dot) is zero for every Theta~."""
    design = _design(seed)
    rng = np.random.default_rng(10 + seed)
    gamma = 3.7
    law = MRAC(design, MRACGains(gamma=gamma), Regressor("states"),
               Theta0=rng.normal(size=(design.n_z + 1, 1)))
    e, z = rng.normal(size=design.n_z), rng.normal(size=design.n_z)
    Theta_dot = _theta_rate(law, e, z)
    Phi = np.concatenate([z, [1.0]])
    for _ in range(3):
        Theta_err = rng.normal(size=Theta_dot.shape)
        coupling = 2 * e @ design.P @ design.model.B_delta @ (Theta_err.T @ Phi)
        adaptation = 2 * np.sum(Theta_err * Theta_dot) / gamma
        assert abs(coupling) > 1e-3                      # the check is not vacuous
        assert coupling + adaptation == pytest.approx(0.0, abs=1e-9 * abs(coupling))


def test_projection_leaves_the_inside_alone_and_stops_outward_motion_on_the_bound():
    bound, tol = 2.0, 0.2
    inside = np.array([0.3, -0.4])
    y = np.array([1.0, 2.0])
    y_in = y.copy()
    projection(inside, y_in, bound, tol)
    np.testing.assert_array_equal(y_in, y)               # f <= 0: Proj(theta, y) = y
    on_bound = np.array([bound, 0.0])                     # f = 1
    y_out = np.array([3.0, 1.0])                          # pointing outward
    projection(on_bound, y_out, bound, tol)
    assert y_out @ on_bound == pytest.approx(0.0, abs=1e-12)   # only the tangent part is left
    assert y_out[1] == pytest.approx(1.0)
    y_back = np.array([-3.0, 1.0])                        # pointing inward: untouched
    projection(on_bound, y_back, bound, tol)
    np.testing.assert_array_equal(y_back, [-3.0, 1.0])


def test_a_flight_never_takes_theta_past_its_bound(tmp_path):
    """The simple example with a bound the unprojected law would pass (its peak ||Theta||
    is checked to exceed it): the logged ||Theta|| reaches the bound and never exceeds it."""
    from bench import load_log, run_scenario
    run_scenario("simple_mrac", {"mrac.projection": None, "duration_s": 20},
                 out_dir=tmp_path / "free", plots=False)
    peak_free = load_log(tmp_path / "free")["mrac_theta_norm"].max()
    bound = 0.5 * peak_free
    run_scenario("simple_mrac", {"mrac.projection.bound": float(bound), "duration_s": 20},
                 out_dir=tmp_path / "bounded", plots=False)
    norm = load_log(tmp_path / "bounded")["mrac_theta_norm"].to_numpy()
    assert norm.max() <= bound * (1 + 1e-12)
    assert norm.max() > 0.99 * bound                      # the bound was reached: not vacuous


def test_a_step_past_the_float_range_is_projected_back_onto_the_bound(tmp_path):
    """gamma 1e170 steps Theta past 1e154, where ||Theta||^2 overflows: (M7) scaled it by
    bound / inf = 0 and the law flew as if disabled; now the norm is held at the bound."""
    from bench import load_log, run_scenario
    from bench.config.scenario import load_scenario
    over = {"mrac.gamma": 1e170, "duration_s": 2}
    bound = load_scenario("simple_mrac", over)[0].mrac.projection.bound
    run_scenario("simple_mrac", over, out_dir=tmp_path, plots=False)
    log = load_log(tmp_path)
    norm = log["mrac_theta_norm"].to_numpy()
    assert np.isfinite(norm).all() and norm.max() == pytest.approx(bound, rel=1e-12)
    assert np.abs(log["u_adaptive"]).max() > 0


@pytest.mark.parametrize("override, key", [
    ("mrac.gamma=0", "mrac.gamma"),
    ("mrac.projection.bound=1e-300", "too small to compute with"),
    ("mrac.projection.bound=-1", "mrac.projection.bound"),
    ("mrac.projection.tolerance=0", "mrac.projection.tolerance"),
    ("mrac.sigma=-0.1", "mrac.sigma"),
    ("mrac.e_modification=-1", "mrac.e_modification"),
    ("mrac.dead_zone=-1", "mrac.dead_zone"),
    ("mrac.q_diag=[1, 1]", "mrac.q_diag"),
    ("mrac.regressor={type: rbf, centres: [[0, 0]], width: 1}", "mrac.regressor"),
    ("mrac.regressor={type: rbf, centres: [[0, 0, 0]], width: 0}", "mrac.regressor.rbf.width"),
    ("mrac.regressor={type: splines}", "mrac.regressor"),
    ("nn.enabled=true", "nn.enabled and mrac.enabled"),
])
def test_a_bad_mrac_key_exits_2_naming_it(override, key, tmp_path, capsys):
    code = main(["run", "simple_mrac", "--set", override, "--set", "duration_s=1", "--no-plots",
                 "--out", str(tmp_path / "run")])
    err = capsys.readouterr().err
    assert code == 2, err
    assert key in err, err
    assert not (tmp_path / "run").exists()                # nothing half-written


@pytest.mark.parametrize("h, holds", [(0.5, True), (3.0, False)])
def test_the_sampled_leakage_check_marks_where_theta_flips_every_step(tmp_path, h, holds):
    """sigma-modification stepped by Euler multiplies Theta by 1 - dt gamma sigma: at h = 3
    the check fails and the projected Theta (so u_ad) swaps sign every step, at h = 0.5 the
    check holds and u_ad keeps its sign from one step to the next."""
    from bench import load_log, run_scenario
    from bench.config.scenario import load_scenario
    scenario, _ = load_scenario("simple_mrac")
    sigma = h / (scenario.dt_s * scenario.mrac.gamma)
    out = run_scenario("simple_mrac", {"mrac.sigma": sigma, "duration_s": 2}, out_dir=tmp_path, plots=False)
    check = out.summary["design"]["design_checks"]["sampled_leakage"]
    assert check["value"] == pytest.approx(h) and check["holds"] is holds
    u_ad = load_log(tmp_path)["u_adaptive"].to_numpy()[-200:]
    swaps = np.mean(np.sign(u_ad[1:]) != np.sign(u_ad[:-1]))
    assert bool(swaps > 0.9) is (not holds)
