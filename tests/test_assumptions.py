"""The theorem's bookkeeping in summary.json: each assumption judged from the run's own facts."""

from __future__ import annotations

import numpy as np
import pytest

from bench.assumptions import (BREAKS, MEETS, NA, UNKNOWN, contraction_entry, gains_entry,
                               hidden_slope_variation, matching_entry, nn_inputs_from_log,
                               unmatched_fraction)
from bench.scenario import load_scenario


def _nn(overrides):
    return load_scenario("simple_augmented", overrides)[0].nn


@pytest.mark.parametrize("overrides, status", [
    ({}, MEETS),                          # Table 1: K_z = 10, K_v = 1
    ({"nn.k_z": 0.0}, BREAKS),            # the flight scenarios' choice
    ({"nn.k_v": 0.0}, BREAKS),
    ({"nn.robust": False}, BREAKS),       # nu_r not applied at all
    ({"nn.enabled": False}, NA),
])
def test_gains_entry(overrides, status):
    assert gains_entry(_nn(overrides))["status"] == status


@pytest.mark.parametrize("design, status", [
    ({"contraction_measure_eq25": 0.5}, MEETS),                                      # Eq. (39)
    ({"contraction_measure_eq25": 3.25, "control_power_ratio_eq27": 4.25}, BREAKS),
    ({}, UNKNOWN),
])
def test_contraction_entry(design, status):
    assert contraction_entry(design)["status"] == status


def test_an_error_in_the_range_of_b_is_matched():
    A, B = np.array([[0.0, 1.0], [-1.0, -2.0]]), np.array([[0.0], [1.0]])
    A_t = A + B @ np.array([[4.0, -3.0]])
    assert unmatched_fraction(A, B, A_t, 0.5 * B) == 0.0


def test_an_error_outside_the_range_of_b_is_not():
    A, B = np.array([[0.0, 1.0], [-1.0, -2.0]]), np.array([[0.0], [1.0]])
    A_t = A + np.array([[0.3, 0.0], [0.0, 0.0]])
    assert unmatched_fraction(A, B, A_t, B) == pytest.approx(0.3 / np.linalg.norm(np.hstack([A, B]), 2))


def test_the_simple_examples_model_error_is_matched():
    """Eq. (39): Delta enters the x2 row, the row B = [0, 1]' drives."""
    assert matching_entry("simple_true", {})["status"] == MEETS


def _flight_design(speed_fps):
    from bench.build import assemble
    return assemble(load_scenario("flying_wing_600_augmented",
                                  {"plant.speed_fps": speed_fps})[0]).design


def test_the_flight_example_is_matched_at_its_design_point_and_not_at_600():
    """At 600 ft/s the alpha row changes (a_q doubles), outside range(B) = the q row."""
    assert matching_entry("flying_wing", _flight_design(300.0))["status"] == MEETS
    assert matching_entry("flying_wing", _flight_design(600.0))["status"] == BREAKS


def test_a_tiny_activation_potential_keeps_every_unit_linear():
    rng = np.random.default_rng(1)
    xbar, W1 = rng.normal(size=(500, 6)), rng.uniform(-0.1, 0.1, size=(6, 4))
    assert np.all(hidden_slope_variation(xbar, [W1], 1e-3) < 1e-6)
    assert np.all(hidden_slope_variation(xbar, [W1], 30.0) > 0.1)


def test_the_nn_input_rebuilt_from_the_log_is_the_controllers():
    """Assumption 4's xbar at the last step, from the log, equals the controller's own
    (y_c_dot by differences: the command is a held square-wave level there)."""
    from bench.build import assemble
    from bench.log import result_frame
    from bench.runner import run_closed_loop
    scenario, _ = load_scenario("simple_augmented", {"duration_s": 8.0})
    parts = assemble(scenario)
    result = run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s)
    frame = result_frame(result)
    xbar = nn_inputs_from_log(frame, scenario.dt_s, parts.controller.field("xbar_scale"))
    np.testing.assert_allclose(xbar[-1], parts.controller.field("xbar"), rtol=1e-9, atol=1e-12)


def test_summary_lists_every_assumption():
    from bench.experiment import run_scenario
    out = run_scenario("simple_augmented", {"duration_s": 2.0})
    assert [e["id"] for e in out.summary["assumptions"]] == ["gains", "contraction", "matching",
                                                            "hidden_layer"]


def test_slope_variation_equals_the_slopes_taken_at_every_sample():
    from scipy.special import expit
    rng = np.random.default_rng(11)
    for n, n_in, units, a in ((500, 4, 3, 0.7), (2000, 9, 10, 4.0), (1, 2, 5, 1.0)):
        xbar = rng.normal(size=(n, n_in))
        W1_list = [rng.normal(size=(n_in, units)) for _ in range(2)]
        want = np.zeros(units)
        for W1 in W1_list:                               # sigma' at every sample, directly
            s = expit(a * (xbar @ W1))
            slope = s * (1.0 - s)
            want = np.maximum(want, 1.0 - slope.min(axis=0) / slope.max(axis=0))
        np.testing.assert_allclose(hidden_slope_variation(xbar, W1_list, a), want, rtol=1e-12, atol=1e-15)
