"""Wing rock (scenarios/wing_rock_*.yaml): MRAC with the true regressor recovers the
uncertainty's coefficients under persistent excitation, its absolute-value terms are
the plant's own (|phi| p, |p| p), and the NN's sampled switching term diverges where its
design check says it will."""

import numpy as np
import pytest

from bench.flight.build import assemble
from bench.sim.runner import run_closed_loop
from bench.config.scenario import load_scenario

#: W of the scenario's p_dot = L_delta delta + W' [phi, p, |phi| p, |p| p, phi^3]; L_delta = 3
W = np.array([0.2314, 0.6918, -0.6245, 0.0095, 0.0214])
L_DELTA = 3.0


def test_mrac_with_the_true_regressor_recovers_the_coefficients():
    scenario, _ = load_scenario("wing_rock_mrac")
    parts = assemble(scenario)
    result = run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s)
    assert not result.departed
    theta = parts.controller.field("Theta")[:, 0]
    # u = u0 - Theta' Phi cancels L_delta (Delta/L_delta): Theta -> W / L_delta, the bias -> 0
    np.testing.assert_allclose(L_DELTA * theta[:5], W, atol=0.01)
    assert abs(theta[5]) < 0.01                             # (Theta starts at 0)


def test_the_plant_s_absolute_value_terms():
    """p_dot at phi = -0.5, p = -2, delta = 0: every term's sign from the formula."""
    from bench.flight.build import build_plant
    scenario, _ = load_scenario("wing_rock_baseline", {"plant.x0": [-0.5, -2.0]})
    plant = build_plant(scenario.plant, scenario.dt_s)
    out = np.zeros(len(plant.channel_names))
    plant.reset()
    plant.write_channels(out, np.zeros(1))
    phi, p = -0.5, -2.0
    expected = W @ [phi, p, abs(phi) * p, abs(p) * p, phi ** 3]
    assert out[plant.channel_names.index("delta_wing_rock")] == pytest.approx(expected, rel=1e-12)


#: Table 1's K_z, which the shipped wing_rock_nn halves for its 1-ms step
TABLE1_K_Z = 10.0


def _fly_nn(dt_s: float, duration_s: float = 3.0, k_z: float = TABLE1_K_Z):
    scenario, _ = load_scenario("wing_rock_nn", {"dt_s": dt_s, "duration_s": duration_s, "nn.k_z": k_z})
    parts = assemble(scenario)
    check = parts.controller.info()["design_checks"]["sampled_robust_gain"]
    return check, run_closed_loop(parts.plant, parts.controller, parts.command, duration_s)


def test_the_sampled_robust_gain_check_marks_where_the_nn_loop_diverges():
    """Eq. (31)'s switching term sampled at dt moves e by dt K_z (||Z|| + Zbar) ||B_Delta||
    per unit of e: just below the step where that reaches 2 the loop flies, just above it
    it diverges at once (it is the sampling, not the law: the continuous theorem holds)."""
    check, _ = _fly_nn(1e-3)
    max_dt = check["max_dt_s"]
    assert check["value"] == pytest.approx(3.0, rel=0.01) and not check["holds"]   # 1e-3 K_z Zbar L_delta
    below, flown = _fly_nn(0.95 * max_dt)
    assert below["holds"] and not flown.departed
    above, flown = _fly_nn(1.05 * max_dt)
    assert not above["holds"] and flown.departed and flown.departure_time_s < 1.0


def test_the_shipped_wing_rock_nn_meets_its_check_and_tracks():
    shipped = load_scenario("wing_rock_nn")[0]
    check, flown = _fly_nn(shipped.dt_s, 20.0, shipped.nn.k_z)
    assert check["holds"] and not flown.departed
    e = flown.column("y") - flown.column("y_model")
    assert np.max(np.abs(e)) < 0.01 * np.max(np.abs(flown.column("y_model")))


def test_the_linearisation_at_the_origin_keeps_only_the_degree_one_terms():
    """|phi| p and |p| p are of degree two: p_dot's linear part is W_phi phi + W_p p + L_delta delta
    (they were counted as p terms, which put the linear p coefficient at 0.077, not 0.692)."""
    from bench.flight.build import build_plant
    scenario, _ = load_scenario("wing_rock_baseline")
    A, B = build_plant(scenario.plant, scenario.dt_s).model.linearisation()
    np.testing.assert_array_equal(A, [[0.0, 1.0], [W[0], W[1]]])
    np.testing.assert_array_equal(B, [[0.0], [L_DELTA]])


def test_the_nn_s_contraction_and_matching_are_judged_on_the_known_plant():
    """The design model (W = 0) and the plant differ in the p_dot row only, which B drives."""
    from bench.flight.experiment import run_scenario
    summary = run_scenario("wing_rock_nn", {"duration_s": 0.01}, plots=False).summary
    status = {a["id"]: a["status"] for a in summary["assumptions"]}
    assert (status["contraction"], status["matching"]) == ("meets", "meets")
    assert summary["design"]["contraction_measure_eq25"] == 0.0
