"""STL requirements (bench/analysis/requirements.py): robustness signs and values on hand-built frames,
errors that name the file and the requirement, and the scenario key that writes robustness."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from bench.cli import main
from bench.errors import ScenarioError
from bench.analysis.requirements import (REQUIREMENTS_DIR, Requirement, find_requirement, is_violated,
                                load_requirements, robustness)

DT_S = 0.0025
BAND_RAD = 0.01745          # the shipped alpha_band / recovery band (scenarios/requirements/flight.yaml)


def _frame(error_rad, duration_s=40.0, plant=None, scenario=None):
    """A synthetic log: y_model a smooth doublet, y = y_model + error_rad(t); q, elevon small."""
    t = np.arange(int(round(duration_s / DT_S)) + 1) * DT_S
    y_model = 0.03 * np.sin(0.5 * t)
    frame = pd.DataFrame({"time_s": t, "y": y_model + error_rad(t), "y_model": y_model,
                          "q_deg_s": 4.0 * np.cos(0.5 * t), "elevon_pos_deg": 1.0 + 2.0 * np.sin(t)})
    frame.attrs["metadata"] = {"plant": plant or {"actuator": {"position_limit_deg": 30.0}},
                               "scenario": scenario or {}}
    return frame


def _shipped():
    return load_requirements("flight")


def test_alpha_band_sign_and_margin_match_a_hand_checked_violation():
    reqs = [find_requirement(_shipped(), "alpha_band")]
    bump = lambda t: np.where((t >= 10.0) & (t < 10.5), 0.03, 0.002)       # 0.03 rad > band
    violated = robustness(reqs, _frame(bump))["alpha_band"]
    assert violated == pytest.approx(BAND_RAD - 0.03)
    assert is_violated(violated)
    kept = robustness(reqs, _frame(lambda t: np.full_like(t, -0.01)))["alpha_band"]
    assert kept == pytest.approx(BAND_RAD - 0.01)
    assert not is_violated(kept)


def test_elevon_stop_is_read_from_the_plant_description():
    reqs = [find_requirement(_shipped(), "elevon_off_stop")]
    frame = _frame(lambda t: 0 * t, plant={"actuator": {"position_limit_deg": 30.0}})
    peak = frame["elevon_pos_deg"].abs().max()
    assert robustness(reqs, frame)["elevon_off_stop"] == pytest.approx(30.0 - 3.0 - peak)
    tight = _frame(lambda t: 0 * t, plant={"actuator": {"position_limit_deg": 5.0}})
    assert robustness(reqs, tight)["elevon_off_stop"] == pytest.approx(5.0 - 3.0 - peak)
    with pytest.raises(ScenarioError, match="elevon_off_stop.*elevon_limit_deg"):
        robustness(reqs, _frame(lambda t: 0 * t, plant={"actuator": {}}))


def test_q_limit_is_violated_by_a_pitch_rate_spike():
    reqs = [find_requirement(_shipped(), "q_limit")]
    frame = _frame(lambda t: 0 * t)
    frame.loc[frame.index[4000], "q_deg_s"] = -25.0
    assert robustness(reqs, frame)["q_limit"] == pytest.approx(20.0 - 25.0)


def _failure_error(recovered_s):
    """Tracking error 0.05 rad from the failure at 20 s until ``recovered_s``, 0.005 rad otherwise."""
    return lambda t: np.where((t >= 20.0) & (t < recovered_s), 0.05, 0.005)


def test_recovery_is_read_at_the_failure_start_from_the_scenario():
    reqs = [find_requirement(_shipped(), "recovery")]
    failures = {"failures": [{"type": "stuck", "start_s": 30.0}, {"type": "bias", "start_s": 20.0}]}
    quick = robustness(reqs, _frame(_failure_error(23.0), scenario=failures))["recovery"]
    assert quick == pytest.approx(BAND_RAD - 0.005)            # back in the band 3 s after 20 s
    slow = robustness(reqs, _frame(_failure_error(27.0), scenario=failures))["recovery"]
    assert slow == pytest.approx(BAND_RAD - 0.05)              # still out of it 5 s after
    assert is_violated(slow) and not is_violated(quick)


def test_recovery_takes_its_start_time_as_a_parameter_and_is_none_without_a_failure():
    reqs = [find_requirement(_shipped(), "recovery")]
    frame = _frame(_failure_error(27.0))
    assert robustness(reqs, frame)["recovery"] is None
    # the same error read from a failure at 24 s: back in the band 3 s later
    assert robustness(reqs, frame, t_failure_s=24.0)["recovery"] == pytest.approx(BAND_RAD - 0.005)
    assert robustness(reqs, frame, t_failure_s=20.0)["recovery"] == pytest.approx(BAND_RAD - 0.05)


def test_recovery_read_5_s_after_equals_stl_eventually_always_read_at_the_failure():
    """The shipped recovery form equals its textbook STL form on the same runs."""
    shipped = find_requirement(_shipped(), "recovery")
    textbook = Requirement("textbook", f"eventually[0s:{shipped.after_s:g}s]({shipped.formula})",
                           shipped.signals, shipped.constants, at="failure")
    for recovered_s in (21.0, 24.9, 25.0, 25.1, 27.0):
        frame = _frame(_failure_error(recovered_s), duration_s=30.0)
        ours = robustness([shipped], frame, t_failure_s=20.0)["recovery"]
        assert robustness([textbook], frame, t_failure_s=20.0)["textbook"] == pytest.approx(ours, abs=1e-12)


def test_recovery_of_a_run_that_ended_before_the_deadline_is_a_violation():
    frame = _frame(_failure_error(40.0), duration_s=22.0)      # departed 2 s after the failure
    value = robustness([find_requirement(_shipped(), "recovery")], frame, t_failure_s=20.0)["recovery"]
    assert is_violated(value)


def _write(tmp_path, text):
    path = tmp_path / "reqs.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("body, match", [
    ('  r1:\n    formula: "always(abs(y) <= )"\n    signals: [y]\n', r"'r1'.*not valid STL"),
    ('  r1:\n    formula: "always(abs(y - w) <= 1)"\n    signals: [y]\n', r"'r1'.*reads.*'w'"),
    ('  r1:\n    formula: "always(y <= 1)"\n    signals: [y]\n    limit: 2\n', r"r1\.limit.*unknown key"),
    ('  r1:\n    formula: "always(y <= c)"\n    signals: [y]\n    constants: {c: actuator.x}\n',
     r"'r1'.*constant 'c'.*plant\."),
    ('  r1:\n    formula: "always(y <= 1)"\n    signals: [y]\n    at: end\n', r"r1\.at"),
    # rtamt took it and failed while monitoring: "max() arg is an empty sequence"
    ('  r1:\n    formula: "eventually[2s:1s](y <= 1)"\n    signals: [y]\n',
     r"'r1'.*a time bound \[2s:1s\] starts after it ends; write \[low:high\] with low <= high"),
    ('  r1:\n    formula: "always[0s:1s](eventually[1000ms:0.5s](y <= 1))"\n    signals: [y]\n',
     r"'r1'.*a time bound \[1000ms:0.5s\] starts after it ends"),
])
def test_ill_formed_requirements_name_the_file_and_the_requirement(tmp_path, body, match):
    path = _write(tmp_path, "requirements:\n" + body)
    with pytest.raises(ScenarioError, match=match) as info:
        load_requirements(path)
    assert str(path) in str(info.value)


def test_a_signal_the_log_lacks_is_refused_naming_it(tmp_path):
    path = _write(tmp_path, 'requirements:\n  r1:\n    formula: "always(alpha_rad <= 1)"\n'
                            '    signals: [alpha_rad]\n')
    with pytest.raises(ScenarioError, match=r"'r1'.*alpha_rad.*not columns"):
        robustness(load_requirements(path), _frame(lambda t: 0 * t))


def test_an_ill_formed_requirement_exits_2_before_anything_flies(tmp_path, capsys):
    path = _write(tmp_path, 'requirements:\n  wobbly:\n    formula: "always(y <=)"\n    signals: [y]\n')
    code = main(["run", "flying_wing_600_augmented", "--set", f"requirements={path}",
                 "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert "wobbly" in err and str(path) in err
    assert not (tmp_path / "out").exists()


def test_a_time_bound_off_the_run_step_exits_2_before_the_flight(tmp_path, capsys):
    path = _write(tmp_path, 'requirements:\n  finely:\n    formula: "eventually[0s:0.0011s](y <= 1)"\n'
                            '    signals: [y]\n')
    load_requirements(path)                    # 1.1 ms is a whole number of the parse period
    code = main(["run", "flying_wing_600_augmented", "--set", f"requirements={path}",
                 "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and "finely" in err and "multiple of the sampling period" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("formula, extra, match", [
    ("eventually[0:500](abs(y) <= 0.0001)", "", r"looking 500 s ahead .*, to 500 s, reaches beyond the "
                                                r"run's end, duration_s = 1 s"),
    ("always(abs(y) <= 1)", "    after_s: 1000\n", r"read at 1000 s \(the start \+ after_s 1000 s\) "
                                                    r"reaches beyond the run's end, duration_s = 1 s"),
    ("always[0:1](eventually[0:0.5](y <= 1))", "", r"looking 1.5 s ahead"),
    ("once[0:2](y <= 1)", "", r"time bound of 2 s, longer than the run, duration_s = 1 s"),
    ("always(y <= 1)", "    at: failure\n    after_s: 0.6\n", r"read at 1.1 s \(the first failure \(0.5 s\)"),
])
def test_a_requirement_read_past_the_run_is_refused_naming_it_and_duration(tmp_path, formula, extra, match):
    """rtamt pads a trace to a bound past its end at a cost of the bound squared (500 s: more
    than 300 s on a 1-s run), for a robustness of no sample (NaN, 'violated')."""
    from bench.analysis.requirements import check_duration, check_for_run
    path = _write(tmp_path, f'requirements:\n  late:\n    formula: "{formula}"\n    signals: [y]\n{extra}')
    reqs = load_requirements(path)
    with pytest.raises(ScenarioError, match=match) as info:
        check_duration(reqs, 1.0, t_failure_s=0.5)
    assert f"{path}: requirement 'late'" in str(info.value)
    with pytest.raises(ScenarioError, match=match):
        check_for_run(reqs, ["y"], {"failures": [{"start_s": 0.5}]}, DT_S, duration_s=1.0)


def test_a_requirement_read_up_to_the_runs_last_sample_is_kept(tmp_path):
    from bench.analysis.requirements import check_duration
    path = _write(tmp_path, 'requirements:\n  r:\n    formula: "always[0:1000ms](y <= 1)"\n    signals: [y]\n'
                            '  rec:\n    formula: "always(y <= 1)"\n    signals: [y]\n    at: failure\n'
                            '    after_s: 5\n')
    check_duration(load_requirements(path), 1.0)            # no failure: 'rec' is not read
    check_duration(load_requirements(path), 6.0, t_failure_s=1.0)


def test_bench_run_refuses_a_requirement_read_after_the_run_before_it_flies(tmp_path, capsys):
    path = _write(tmp_path, 'requirements:\n  late:\n    formula: "always(abs(y) <= 1)"\n'
                            '    signals: [y]\n    after_s: 1000\n')
    code = main(["run", "simple_augmented", "--set", f"requirements={path}", "--set", "duration_s=1",
                 "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and "'late'" in err and "duration_s = 1 s" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_unknown_requirements_file_exits_2(tmp_path, capsys):
    code = main(["run", "flying_wing_600_augmented", "--set", "requirements=no_such_reqs",
                 "--out", str(tmp_path / "out")])
    assert code == 2
    assert "no_such_reqs" in capsys.readouterr().err


def test_bench_run_writes_each_robustness_into_the_summary(tmp_path):
    out = tmp_path / "run"
    code = main(["run", "flying_wing_600_augmented", "--set", "requirements=flight", "--set",
                 "duration_s=3", "--no-plots", "--out", str(out)])
    assert code == 0
    written = json.loads((out / "summary.json").read_text())["requirements"]
    assert written["file"] == str((REQUIREMENTS_DIR / "flight.yaml").resolve())
    again = robustness(_shipped(), out)          # the same monitor on the written log
    assert written["robustness"] == again
    assert written["robustness"]["recovery"] is None
    assert all(v > 0 for k, v in again.items() if k != "recovery")


def test_a_sweep_table_row_carries_each_robustness():
    from bench.studies.sweep.cases import summary_row
    summary = {"run": {"departed": False, "departure_time_s": None, "departure_reason": None,
                       "duration_flown_s": 3.0, "wall_time_s": 0.1}, "metrics": {}, "design": {},
               "requirements": {"file": "f.yaml", "robustness": {"alpha_band": -0.01, "recovery": None}}}
    row = summary_row(summary)
    assert row["robustness.alpha_band"] == -0.01 and row["robustness.recovery"] is None


def test_a_robustness_of_no_sample_is_kept_as_a_float_never_the_string_nan():
    """A run that ends before the time a requirement is read at (it departed) has a NaN
    robustness: summary.json and the sweep's table get a number, not the text 'nan'."""
    import math
    from bench.analysis.requirements import json_robustness
    values = json_robustness({"late": float("nan"), "vacuous": float("inf"), "recovery": None, "ok": 0.5})
    assert isinstance(values["late"], float) and math.isnan(values["late"])
    assert values["vacuous"] == float("inf") and values["recovery"] is None and values["ok"] == 0.5
