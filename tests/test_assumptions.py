"""The theorem's bookkeeping in summary.json: each assumption judged from the run's own facts."""

from __future__ import annotations

import numpy as np
import pytest

from bench.analysis.assumptions import (BREAKS, MEETS, NA, UNKNOWN, contraction_entry, gains_entry,
                               matching_entry, unmatched_fraction)
from bench.config.scenario import load_scenario
from controllers.adaptive.sharma_calise import slope_variation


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
    from bench.flight.build import assemble
    return assemble(load_scenario("flying_wing_600_augmented",
                                  {"plant.speed_fps": speed_fps})[0]).design


def test_the_flight_example_is_matched_at_its_design_point_and_not_at_600():
    """At 600 ft/s the alpha row changes (a_q doubles), outside range(B) = the q row."""
    assert matching_entry("flying_wing", _flight_design(300.0))["status"] == MEETS
    assert matching_entry("flying_wing", _flight_design(600.0))["status"] == BREAKS


@pytest.mark.parametrize("a, linear", [(1e-3, True), (30.0, False)])
def test_the_activation_potential_decides_whether_the_units_stay_linear(a, linear):
    """The law's own record of its hidden layer (not the log): a = 0.001 keeps sigma' flat."""
    from bench.flight.build import assemble
    from bench.sim.runner import run_closed_loop
    scenario, _ = load_scenario("simple_augmented", {"duration_s": 4.0, "nn.activation_potential": a})
    parts = assemble(scenario)
    run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s)
    var = np.array(parts.controller.law.run_facts()["hidden_slope_variation"])
    assert np.all(var < 1e-6) if linear else np.all(var > 0.1)


def test_summary_lists_every_assumption():
    from bench.flight.experiment import run_scenario
    out = run_scenario("simple_augmented", {"duration_s": 2.0})
    assert [e["id"] for e in out.summary["assumptions"]] == ["gains", "contraction", "matching",
                                                            "hidden_layer"]


def test_slope_variation_equals_the_slopes_taken_at_every_sample():
    from scipy.special import expit
    rng = np.random.default_rng(11)
    for n, units in ((500, 3), (2000, 10), (1, 5)):
        v = rng.normal(scale=3.0, size=(n, units))          # a w of each unit at each step
        slope = expit(v) * (1.0 - expit(v))                  # sigma0' at every sample, directly
        want = 1.0 - slope.min(axis=0) / slope.max(axis=0)
        got = slope_variation(np.abs(v).min(axis=0), np.abs(v).max(axis=0))
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)


def test_a_law_that_flew_no_step_reports_no_slope():
    assert np.all(slope_variation(np.full(3, np.inf), np.zeros(3)) == 1.0)


def test_a_drawn_aero_scale_enters_the_flight_condition_derivatives_not_the_design():
    """plant.aero_scale is the true wing's, unknown to the designer: with half the elevon's
    pitching moment (cm_delta 0.5) the flight-condition M_delta halves (to the trim's small
    move), and with it the control-power ratio of Eq. (27), while the design point's
    derivatives stay the nominal wing's."""
    from bench.flight.build import assemble
    facts = {}
    for scale in (1.0, 0.5):
        scenario, _ = load_scenario("flying_wing_600_baseline", {"plant.aero_scale.cm_delta": scale})
        facts[scale] = assemble(scenario).design
    nominal, half = facts[1.0], facts[0.5]
    assert half["design_point"] == nominal["design_point"]
    ratio = (half["flight_condition_derivatives"]["m_delta_per_s2"]
             / nominal["flight_condition_derivatives"]["m_delta_per_s2"])
    assert ratio == pytest.approx(0.5, rel=1e-3)
    assert half["m_delta_ratio"] == pytest.approx(0.5 * nominal["m_delta_ratio"], rel=1e-3)
    assert half["control_power_ratio_eq27"] < 0.6 * nominal["control_power_ratio_eq27"]


@pytest.mark.parametrize("name, status", [("f16_300_baseline", MEETS), ("f16_600_baseline", BREAKS)])
def test_a_mapped_aircraft_s_matching_condition_is_judged_from_its_derivatives(name, status):
    """At its design point the F-16's model error is nil; flown at 600 ft/s it is not all in
    range(B) (as the wing's): judged, not 'unknown', once the derivatives are the bench's own."""
    from bench.flight.experiment import run_scenario
    summary = run_scenario(name, {"duration_s": 0.01}, plots=False).summary
    matching = next(a for a in summary["assumptions"] if a["id"] == "matching")
    assert matching["status"] == status


def test_the_uncertainty_s_input_gain_enters_the_flight_condition_derivatives():
    """The plant receives input_gain u: twice the gain is twice the control derivatives the
    contraction and the margins are judged on (the gain margin 20 log10 2 less)."""
    from bench.flight.build import assemble
    facts = {k: assemble(load_scenario("flying_wing_600_baseline", {"uncertainty.input_gain": k})[0]).design
             for k in (1.0, 2.0)}
    assert facts[2.0]["m_delta_ratio"] == pytest.approx(2 * facts[1.0]["m_delta_ratio"], rel=1e-12)
    assert facts[2.0]["margins"]["gain_margin_db"] == pytest.approx(
        facts[1.0]["margins"]["gain_margin_db"] - 20 * np.log10(2.0), abs=1e-6)
    simple = assemble(load_scenario("simple_augmented", {"uncertainty.input_gain": 2.0})[0]).design
    assert simple["contraction_measure_eq25"] == 0.0       # 2 f_u = b: the design's control power
