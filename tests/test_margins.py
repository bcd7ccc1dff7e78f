"""python-control conventions: linear models as StateSpace, Bode/Nichols of the margins' loop."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from bench.cli import main
from bench.flight.experiment import run_scenario
from bench.sim.linearize import linearize_short_period, state_space


def test_state_space_is_the_linearisation_as_a_control_statespace():
    sys = state_space(300.0, 5000.0)
    m = linearize_short_period(300.0, 5000.0)
    assert isinstance(sys, control.StateSpace)
    np.testing.assert_array_equal(sys.A, m.A)
    np.testing.assert_array_equal(sys.B, m.B)
    assert sys.input_labels == ["elevon_rad"] and sys.state_labels == ["alpha_rad", "q_rad_s"]
    long = state_space(300.0, 5000.0, "longitudinal")
    np.testing.assert_array_equal(long.A, m.A_long)


def test_linearize_python_prints_a_statespace(capsys):
    assert main(["linearize", "--speed-fps", "300", "--altitude-ft", "5000", "--python"]) == 0
    out = capsys.readouterr().out
    assert "<StateSpace>" in out and "elevon_rad" in out and "bench.sim.linearize.state_space(300, 5000)" in out


@pytest.mark.parametrize("scenario, overrides", [
    ("flying_wing_600_baseline", {}),
    ("flying_wing_600_baseline", {"plant.aero_scale.cm_delta": 0.5}),    # the true wing's loop
    ("flying_wing_600_baseline", {"uncertainty.input_gain": 2.0}),       # and the gain before it
    ("f16_600_baseline", {}),                                            # a mapped aircraft's
    ("flying_wing_600_baseline", {"uncertainty.transport_delay_s": 0.03}),  # the delay it flies with
])
def test_margins_plots_the_loop_whose_margins_the_run_summary_reports(scenario, overrides, tmp_path, capsys):
    summary = run_scenario(scenario, {"duration_s": 0.5, **overrides}, plots=False).summary
    out = tmp_path / "m"
    assert main(["margins", scenario, "--out", str(out),
                 *(f for k, v in overrides.items() for f in ("--set", f"{k}={v}"))]) == 0
    margins = json.loads((out / "margins.json").read_text())
    reported = summary["design"]["margins"]
    assert margins.keys() == reported.keys()
    for key, value in reported.items():        # a margin that does not exist is None in both
        assert margins[key] == (value if value is None or isinstance(value, bool)
                                else pytest.approx(value, rel=1e-12)), key
    assert margins["transport_delay_s"] == overrides.get("uncertainty.transport_delay_s", 0.0)
    assert margins["gain_margin_db"] > 0 and margins["phase_margin_deg"] > 0
    for name in ("bode.png", "nichols.png"):
        assert (out / name).stat().st_size > 10_000


def test_margins_refuses_a_scenario_without_the_alpha_autopilot(tmp_path, capsys):
    assert main(["margins", "simple_baseline", "--out", str(tmp_path)]) == 2
    assert "alpha_autopilot" in capsys.readouterr().err
    assert not (tmp_path / "margins.json").exists()
