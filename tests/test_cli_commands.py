"""``bench list``, ``bench trim``, ``bench linearize`` and ``bench run``'s exit statuses.

Exit statuses (bench/cli/app.py): 0 success, 1 the run departed, 2 bad user input (e.g. no trim
at that condition).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from bench.cli import main

EXIT_OK, EXIT_DEPARTED, EXIT_USER_ERROR = 0, 1, 2


def test_list_names_every_shipped_scenario(capsys):
    from bench.config.scenario import SCENARIO_DIR
    assert main(["list"]) == EXIT_OK
    out = capsys.readouterr().out
    for path in SCENARIO_DIR.glob("*.yaml"):
        assert path.stem in out


def test_trim_json_is_a_level_trim_at_the_requested_condition(capsys):
    assert main(["trim", "--speed-fps", "300", "--altitude-ft", "5000", "--json"]) == EXIT_OK
    info = json.loads(capsys.readouterr().out)
    assert info["speed_fps"] == 300.0 and info["altitude_ft"] == 5000.0
    assert info["theta_trim_deg"] == pytest.approx(info["alpha_trim_deg"], abs=1e-6)   # level flight


def test_trim_where_the_wing_cannot_fly_is_a_user_error(capsys):
    assert main(["trim", "--speed-fps", "100", "--altitude-ft", "5000"]) == EXIT_USER_ERROR
    assert "100 ft/s" in capsys.readouterr().err


def _trim_json(capsys, *args) -> dict:
    assert main(["trim", *args, "--json"]) == EXIT_OK
    return json.loads(capsys.readouterr().out)


def test_trim_of_a_scenario_s_aircraft_is_a_level_trim_at_its_condition(capsys):
    f16 = _trim_json(capsys, "--scenario", "f16_600_baseline")
    assert (f16["aircraft"], f16["speed_fps"], f16["altitude_ft"]) == ("f16", 600.0, 5000.0)
    assert f16["theta_trim_deg"] == pytest.approx(f16["alpha_trim_deg"], abs=1e-6)   # level flight
    slower = _trim_json(capsys, "--scenario", "f16_600_baseline", "--speed-fps", "450")
    assert slower["speed_fps"] == 450.0
    assert slower["alpha_trim_deg"] > f16["alpha_trim_deg"]      # less dynamic pressure, more alpha


def test_trim_takes_a_plant_fragment_as_the_scenarios_that_extend_it_fly_it(capsys):
    fragment = _trim_json(capsys, "--scenario", "aircraft/f16", "--speed-fps", "600")
    scenario = _trim_json(capsys, "--scenario", "f16_600_baseline")     # extends aircraft/f16
    def trim(info):
        return info["alpha_trim_deg"], info["throttle_trim"], info["controls_trim"]["elevator"]["value"]
    assert fragment["aircraft"] == "f16"
    assert trim(fragment) == pytest.approx(trim(scenario), rel=1e-9)


@pytest.mark.parametrize("args, expect", [
    (["--scenario", "simple_baseline"], "plant 'simple_true' is not a JSBSim aircraft"),
    ([], "--speed-fps and --altitude-ft required (or --scenario"),
    (["--speed-fps", "300"], "--altitude-ft required"),
    (["--scenario", "f16_600_baseline", "--speed-fps", "-5"], "--speed-fps -5: key 'plant.trim.speed_fps'"),
    (["--speed-fps", "300", "--altitude-ft", "5000", "--set", "x=1"], "--set needs --scenario"),
    (["--scenario", "f16_600_baseline", "--speed-fps", "5000"], "trim failed at f16: V = 5000 ft/s"),
])
def test_trim_and_linearize_refuse_what_they_cannot_trim_naming_it(args, expect, capsys):
    for command in ("trim", "linearize"):
        assert main([command, *args]) == EXIT_USER_ERROR
        assert expect in capsys.readouterr().err


def test_linearize_of_a_mapped_aircraft_is_the_design_s_linearisation(capsys):
    """The numbers bench linearize --scenario prints are those the alpha autopilot is designed on."""
    from bench.config.scenario import load_scenario
    from bench.flight.build import aircraft_derivatives
    assert main(["linearize", "--scenario", "f16_600_baseline", "--json"]) == EXIT_OK
    m = json.loads(capsys.readouterr().out)
    plant = load_scenario("f16_600_baseline")[0].plant
    d = aircraft_derivatives(plant, 600.0, 5000.0)
    assert (m["control"], m["M_alpha"], m["M_delta"]) == ("elevator", d.m_alpha_per_s2, d.m_delta_per_s2)
    assert m["M_alpha"] < 0 and m["short-period zeta"] > 0       # statically stable, damped


def test_linearize_of_the_wing_s_scenario_carries_its_aero_scale(capsys):
    def m_delta(*args):
        assert main(["linearize", *args, "--json"]) == EXIT_OK
        return json.loads(capsys.readouterr().out)["m_delta_per_s2"]
    nominal = m_delta("--speed-fps", "600", "--altitude-ft", "5000")
    assert m_delta("--scenario", "flying_wing_600_baseline") == nominal
    halved = m_delta("--scenario", "flying_wing_600_baseline", "--set", "plant.aero_scale.cm_delta=0.5")
    assert halved == pytest.approx(0.5 * nominal, rel=1e-3)


def test_linearize_json_gives_a_statically_stable_short_period(capsys):
    """A flying wing that trims must be statically stable (M_alpha < 0) with an elevon that
    pitches it (M_delta != 0)."""
    assert main(["linearize", "--speed-fps", "300", "--altitude-ft", "5000", "--json"]) == EXIT_OK
    m = json.loads(capsys.readouterr().out)
    assert m["m_alpha_per_s2"] < 0 and m["m_delta_per_s2"] != 0


def test_linearize_names_a_divergent_short_period_by_its_roots(capsys):
    """The F-16 at 800 ft/s, 5000 ft is statically unstable (M_alpha > Z_alpha/U0 M_q): its
    short period is two real roots, one positive.  Before, the text said only "wn nan, zeta nan"."""
    assert main(["linearize", "--scenario", "f16_600_baseline", "--speed-fps", "800", "--json"]) == EXIT_OK
    d = json.loads(capsys.readouterr().out)
    A = np.array([[d["Z_alpha/U0"], 1.0], [d["M_alpha"], d["M_q"]]])
    lo, hi = sorted(np.linalg.eigvals(A).real)
    assert hi > 0 and d["short-period wn"] is None
    assert main(["linearize", "--scenario", "f16_600_baseline", "--speed-fps", "800"]) == EXIT_OK
    out = capsys.readouterr().out
    assert f"short-period roots     {lo:+.5f}, {hi:+.5f} 1/s (real: no wn or zeta; a divergence" in out
    assert main(["linearize", "--scenario", "f16_600_baseline"]) == EXIT_OK
    assert "short-period roots" not in capsys.readouterr().out      # 600 ft/s: an oscillation


def test_linearize_where_the_wing_cannot_fly_is_a_user_error(capsys):
    assert main(["linearize", "--speed-fps", "100", "--altitude-ft", "5000"]) == EXIT_USER_ERROR


def test_run_that_stays_in_the_envelope_is_status_0(tmp_path):
    assert main(["run", "simple_augmented", "--set", "duration_s=1", "--no-plots",
                 "--out", str(tmp_path)]) == EXIT_OK


def test_run_warns_of_a_command_that_never_moves_and_still_flies(tmp_path, capsys):
    """A command starting at or after the run's end holds trim: flown (a hold-trim check is a
    fair thing to fly), but never silently; one that moves draws no warning."""
    assert main(["run", "two_axis_baseline", "--set", "duration_s=2", "--no-plots",
                 "--out", str(tmp_path / "short")]) == EXIT_OK
    err = capsys.readouterr().err
    assert "warning: command[1].start_s = 3 s is at or after the run's end (duration_s = 2 s)" in err
    assert "command[0]" not in err                   # the first starts at 1 s: it moves
    assert (tmp_path / "short" / "log.parquet").is_file()
    assert main(["run", "two_axis_baseline", "--set", "duration_s=4", "--no-plots",
                 "--out", str(tmp_path / "long")]) == EXIT_OK
    assert "warning" not in capsys.readouterr().err


@pytest.mark.parametrize("command, words", [
    ("command.amplitude=0", "command.amplitude is 0: that command never moves"),
    ("command={type: sine, amplitude: 0, frequency_rad_s: 1}",
     "command.amplitude and command.offset are 0: that command never moves"),
])
def test_run_warns_of_a_command_of_zero_amplitude(tmp_path, capsys, command, words):
    """A zero amplitude never moves the command either (before: flown without a word, its
    peak_tracking_error_pct NaN); a sine's offset alone is a step at t = 0 and moves it."""
    assert main(["run", "simple_augmented", "--set", "duration_s=2", "--set", command, "--no-plots",
                 "--out", str(tmp_path / "zero")]) == EXIT_OK
    assert f"warning: {words}" in capsys.readouterr().err
    assert main(["run", "simple_augmented", "--set", "duration_s=2", "--no-plots", "--set",
                 "command={type: sine, amplitude: 0, offset: 0.1, frequency_rad_s: 1}",
                 "--out", str(tmp_path / "offset")]) == EXIT_OK
    assert "warning" not in capsys.readouterr().err


@pytest.mark.parametrize("scenario, overrides, reason", [
    ("simple_baseline", ["plant.state_bound=0.5", "duration_s=10"], "|x| exceeded"),
    ("flying_wing_300_baseline", ["plant.departure.alpha_max_deg=7.0", "duration_s=6"], "alpha"),
    ("flying_wing_300_baseline", ["plant.departure.q_max_deg_s=1.0", "duration_s=6"], "|q|"),
    ("flying_wing_300_baseline", ["plant.departure.altitude_loss_max_ft=1.0", "duration_s=20"],
     "altitude lost"),
], ids=["state_bound", "alpha", "q", "altitude"])
def test_each_departure_kind_is_status_1(tmp_path, scenario, overrides, reason):
    argv = ["run", scenario, "--no-plots", "--out", str(tmp_path)]
    for o in overrides:
        argv += ["--set", o]
    status = main(argv)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["run"]["departed"] and reason in summary["run"]["departure_reason"]
    assert status == EXIT_DEPARTED


def test_run_with_an_unknown_key_is_a_user_error(tmp_path, capsys):
    assert main(["run", "simple_augmented", "--set", "nn.gama1=1", "--out", str(tmp_path)]) \
        == EXIT_USER_ERROR
    assert "nn.gama1" in capsys.readouterr().err


def test_a_design_point_that_cannot_be_trimmed_is_named_as_the_design_point(tmp_path, capsys):
    assert main(["run", "flying_wing_300_augmented", "--set", "controller.design_speed_fps=50",
                 "--out", str(tmp_path / "out")]) == EXIT_USER_ERROR
    err = capsys.readouterr().err
    assert "design point cannot be trimmed" in err and "V = 50 ft/s" in err
    assert not (tmp_path / "out").exists()


def test_bench_run_prints_every_metric_with_its_unit(tmp_path, capsys):
    """The printout gives each metric its unit: the output's and the control's as the log
    declares them (metadata units), a percentage as such, chatter as reversals/s."""
    import json
    from bench.cli import main
    out = tmp_path / "fw"
    assert main(["run", "flying_wing_300_baseline", "--set", "duration_s=1", "--no-plots",
                 "--out", str(out)]) == 0
    printed = {line.split()[0]: line.split()[1:] for line in capsys.readouterr().out.splitlines()
               if line.startswith("  ")}
    summary = json.loads((out / "summary.json").read_text())
    units = summary["metadata"]["units"]
    assert units["y"] not in ("", "-") and units["u"] not in ("", "-")
    assert set(summary["metrics"]) <= set(printed)
    assert printed["peak_tracking_error"][1:] == [units["y"]]
    assert printed["rms_tracking_error"][1:] == [units["y"]]
    assert printed["peak_u"][1:] == [units["u"]]
    assert " ".join(printed["peak_tracking_error_pct"][1:]) == "% of peak y_model"
    assert " ".join(printed["chatter_u_per_s"][1:]) == "reversals/s"
    assert printed["peak_elevon_deg"][1:] == ["deg"]
    assert float(printed["peak_tracking_error"][0]) == pytest.approx(
        summary["metrics"]["peak_tracking_error"], rel=1e-3)


def test_bench_margins_prints_four_significant_digits_with_units(tmp_path, capsys):
    import json
    from bench.cli import main
    assert main(["margins", "flying_wing_600_baseline", "--out", str(tmp_path)]) == 0
    printed = {line.split()[0]: line.split()[1:] for line in capsys.readouterr().out.splitlines()
               if line.startswith("  ")}
    margins = json.loads((tmp_path / "margins.json").read_text())
    value, unit = printed["gain_margin_db"]
    assert unit == "dB" and value == f"{margins['gain_margin_db']:.4g}"
    assert printed["phase_margin_deg"][1] == "deg"


def test_run_warns_of_a_set_on_a_law_that_is_not_enabled(tmp_path, capsys):
    """--set mrac.gamma=5 on simple_l1 flew unchanged without a word."""
    assert main(["run", "simple_l1", "--set", "mrac.gamma=5", "--set", "duration_s=1", "--no-plots",
                 "--out", str(tmp_path / "r")]) == 0
    assert "--set mrac.gamma changes nothing: the mrac law is not enabled in this run (it flies l1)" \
        in capsys.readouterr().err


@pytest.mark.parametrize("module", ["bench", "bench.cli"])
def test_python_dash_m_runs_the_bench_command(module):
    """``python -m bench`` and ``python -m bench.cli`` are the ``bench`` command."""
    import subprocess
    import sys
    done = subprocess.run([sys.executable, "-m", module, "list"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "simple_augmented" in done.stdout


def test_a_run_length_that_is_no_whole_number_of_steps_is_warned_of(tmp_path, capsys):
    """0.004 s at the wing's 2.5-ms step is 1.6 steps: the runner flies 2 (0.005 s), and says so;
    a whole number of steps says nothing."""
    assert main(["run", "flying_wing_600_baseline", "--set", "duration_s=0.004", "--no-plots",
                 "--out", str(tmp_path / "a")]) == 0
    assert ("bench: warning: duration_s = 0.004 s is 1.6 steps of dt_s = 0.0025 s, not a whole number: "
            "the run flies 2 steps, 0.005 s") in capsys.readouterr().err
    assert main(["run", "flying_wing_600_baseline", "--set", "duration_s=0.005", "--no-plots",
                 "--out", str(tmp_path / "b")]) == 0
    assert "whole number" not in capsys.readouterr().err
