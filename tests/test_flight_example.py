"""Smoke versions (shortened) of the four shipped flying-wing scenarios: their qualitative
outcome, whatever it honestly is (data/flight_investigation.md)."""

import pytest

from bench.flight.experiment import run_scenario

SHORT = {"duration_s": 36.0}   # two doublets


@pytest.fixture(scope="module")
def runs():
    names = ["flying_wing_300_baseline", "flying_wing_300_augmented",
             "flying_wing_600_baseline", "flying_wing_600_augmented"]
    return {n: run_scenario(n, SHORT).summary for n in names}


def _m(runs, name, key):
    return runs[name]["metrics"][key]


def test_nobody_departs(runs):
    assert not any(s["run"]["departed"] for s in runs.values())


def test_300_baseline_tracks_the_response_model(runs):
    assert _m(runs, "flying_wing_300_baseline", "peak_tracking_error_pct") < 15.0


def test_300_nn_is_barely_active_and_changes_little(runs):
    """Paper Figs. 14-15: at the design point the augmented response ~ baseline."""
    assert _m(runs, "flying_wing_300_augmented", "peak_nn_output") < 0.05       # rad/s of q_c
    base = _m(runs, "flying_wing_300_baseline", "peak_tracking_error_pct")
    aug = _m(runs, "flying_wing_300_augmented", "peak_tracking_error_pct")
    assert aug < base + 2.0


def test_600_baseline_tracks_poorly(runs):
    """Paper Fig. 16, in part: the unscheduled design tracks much worse at 600 ft/s
    (it does not depart on this aircraft)."""
    e300 = _m(runs, "flying_wing_300_baseline", "rms_tracking_error")
    e600 = _m(runs, "flying_wing_600_baseline", "rms_tracking_error")
    assert e600 > 3.0 * e300
    assert _m(runs, "flying_wing_600_baseline", "peak_tracking_error_pct") > 30.0


def test_600_nn_restores_much_of_the_tracking(runs):
    """Paper Fig. 17, in part: the NN cuts the tracking error at 600 ft/s."""
    base = _m(runs, "flying_wing_600_baseline", "rms_tracking_error")
    aug = _m(runs, "flying_wing_600_augmented", "rms_tracking_error")
    assert aug < 0.6 * base
    assert _m(runs, "flying_wing_600_augmented", "peak_elevon_deg") < 10.0


def test_eq_27_is_violated_at_600_not_at_300(runs):
    """The unscheduled inversion multiplies the q-loop control power by M_delta(600)/M_delta(300)."""
    assert runs["flying_wing_300_augmented"]["design"]["control_power_ratio_eq27"] == pytest.approx(1.0, abs=1e-6)
    assert runs["flying_wing_600_augmented"]["design"]["control_power_ratio_eq27"] > 2.0


def test_table_2_taken_literally_departs_quickly():
    out = run_scenario("flying_wing_300_augmented_table2", {"duration_s": 15.0}).summary
    assert out["run"]["departed"] and out["run"]["departure_time_s"] < 10.0
