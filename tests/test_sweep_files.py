"""Sweep files: clear errors for bad ones (exit status 2, no traceback); the shipped ones load."""

from __future__ import annotations

import pytest

from bench.cli import main
from bench.errors import SweepError
from bench.studies.sweep import SWEEP_DIR, load_sweep

GOOD = "base: simple_augmented\nset: {duration_s: 2}\ngrid: {nn.k_z: [1, 10]}\n"

BAD = {
    "unknown top-level key": ("base: simple_augmented\ngird: {nn.k_z: [1]}\n", "key 'gird': unknown key"),
    "no cases": ("base: simple_augmented\n", "exactly one of grid, cases, random"),
    "two kinds of cases": (GOOD + "cases: [{nn.k_z: 1}]\n", "exactly one of grid, cases, random"),
    "missing base": ("grid: {nn.k_z: [1]}\n", "key 'base': required key is missing"),
    "no such base scenario": ("base: no_such_scenario\ngrid: {nn.k_z: [1]}\n", "no scenario 'no_such_scenario'"),
    "unknown varied key": ("base: simple_augmented\ngrid: {nn.gama1: [1]}\n", "'nn.gama1'"),
    "unknown fixed key": ("base: simple_augmented\nset: {durations: 2}\ngrid: {nn.k_z: [1]}\n", "'durations'"),
    "invalid fixed value": ("base: simple_augmented\nset: {dt_s: -1}\ngrid: {nn.k_z: [1]}\n", "dt_s"),
    "empty grid values": ("base: simple_augmented\ngrid: {nn.k_z: []}\n", "'nn.k_z' has no values"),
    "reversed random range": ("base: simple_augmented\nrandom: {samples: 2, ranges: {nn.k_z: [10, 1]}}\n",
                              "low < high"),
    "negative random seed": ("base: simple_augmented\nrandom: {samples: 2, seed: -1, ranges: {nn.k_z: [1, 2]}}\n",
                             "key 'random.seed': Input should be greater than or equal to 0 (got -1)"),
    "fractional random seed": ("base: simple_augmented\nrandom: {samples: 2, seed: 1.5, ranges: {nn.k_z: [1, 2]}}\n",
                               "key 'random.seed'"),
    "step wider than its range": ("base: simple_augmented\nrandom: {samples: 2, ranges: {nn.k_z: [1, 2]}, "
                                  "step: {nn.k_z: 10}}\n",
                                  "key 'random.step.nn.k_z': step 10 is larger than the width 1 of its range"),
    "step rounding an end out": ("base: simple_augmented\nrandom: {samples: 2, ranges: {nn.k_z: [1, 2]}, "
                                 "step: {nn.k_z: 0.3}}\n",
                                 "key 'random.step.nn.k_z': step 0.3 rounds the ends of its range [1, 2] "
                                 "to 0.9 and 2.1"),
    "integer draws rounding out of their range": (
        "base: simple_augmented\nrandom: {samples: 2, ranges: {nn.hidden_neurons: [0.2, 0.4]}, "
        "integer: [nn.hidden_neurons]}\n",
        "key 'random.integer': 'nn.hidden_neurons' over [0.2, 0.4] rounds its draws to 0 .. 0, outside the range"),
    "key both set and varied": ("base: simple_augmented\nset: {nn.k_z: 3}\ngrid: {nn.k_z: [1, 2]}\n",
                                "key 'set.nn.k_z': also varied (grid), whose values would replace set's 3"),
    "key both set and drawn": ("base: simple_augmented\nset: {nn.k_z: 3}\nrandom: {samples: 2, ranges: "
                               "{nn.k_z: [1, 2]}}\n", "key 'set.nn.k_z': also varied (random.ranges)"),
    "log key without range": ("base: simple_augmented\nrandom: {samples: 2, ranges: {nn.k_z: [1, 10]}, "
                              "log: [nn.gamma1]}\n", "'nn.gamma1' is listed in log"),
    "map axis not varied": (GOOD + "map: {x: nn.k_z, y: nn.gamma1}\n", "map.y"),
    "map of no metric": (GOOD.replace("[1, 10]}", "[1, 10], nn.gamma1: [1, 2]}")
                         + "map: {x: nn.k_z, y: nn.gamma1, metric: rms_trackin_error}\n",
                         "key 'map.metric': 'rms_trackin_error' is no metric the bench computes"),
    "map on one key twice": (GOOD + "map: {x: nn.k_z, y: nn.k_z}\n", "map: x and y are both 'nn.k_z'"),
    "whole-number key drawn unrounded": ("base: simple_augmented\nrandom: {samples: 2, ranges: "
                                         "{nn.hidden_neurons: [1, 20]}}\n",
                                         "key 'random.ranges.nn.hidden_neurons': scenario 'simple_augmented' "
                                         "takes a whole number there (10)"),
    "not yaml": ("base: [unclosed\n", "not valid YAML"),
    "not a mapping": ("- 1\n- 2\n", "expected a mapping"),
}


@pytest.mark.parametrize("name", list(BAD))
def test_bad_sweep_files_name_file_and_key(tmp_path, name):
    text, expected = BAD[name]
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(SweepError) as info:
        load_sweep(path)
    assert str(path) in str(info.value) and expected in str(info.value)


def test_cli_bad_sweep_file_exits_2_without_traceback(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(BAD["unknown varied key"][0])
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "nn.gama1" in err and "Traceback" not in err
    assert main(["sweep", str(tmp_path / "absent.yaml")]) == 2


def test_cli_runs_a_sweep_and_a_failed_case_gives_status_1(tmp_path, capsys):
    good = tmp_path / "good.yaml"
    good.write_text(GOOD.replace("grid: {nn.k_z: [1, 10]}", "grid: {nn.k_z: [1, 10], nn.gamma1: [50]}")
                    + "map: {x: nn.k_z, y: nn.gamma1}\n")
    out = tmp_path / "out"
    assert main(["sweep", str(good), "--out", str(out), "--workers", "1", "--no-progress",
                 "--no-plots"]) == 0
    assert (out / "results.parquet").is_file() and len(list((out / "cases").glob("*.json"))) == 2
    assert not (out / "map.png").exists()                       # --no-plots: no map drawn
    assert "2 cases run, 0 already finished" in capsys.readouterr().out
    failing = tmp_path / "failing.yaml"
    failing.write_text("base: simple_augmented\nset: {duration_s: 2}\ncases: [{nn.k_z: 1}, {dt_s: -1}]\n")
    assert main(["sweep", str(failing), "--out", str(tmp_path / "f"), "--workers", "1",
                 "--no-progress"]) == 1
    assert "failed" in capsys.readouterr().out


def test_dry_run_lists_cases_and_runs_nothing(tmp_path, capsys):
    good = tmp_path / "good.yaml"
    good.write_text(GOOD)
    assert main(["sweep", str(good), "--dry-run", "--out", str(tmp_path / "out")]) == 0
    assert "2 cases" in capsys.readouterr().out and not (tmp_path / "out").exists()


def test_a_map_metric_any_run_can_have_loads(tmp_path):
    """Per-output metrics, an aircraft's own and a run's design and robustness entries are
    columns some case can have: checked against the table once the cases have flown."""
    grid = GOOD.replace("[1, 10]}", "[1, 10], nn.gamma1: [1, 2]}")
    for metric in ("peak_tracking_error_pct_1", "time_on_rate_limit_s", "design.contraction_measure_eq25",
                   "robustness.alpha_band", "departure_time_s"):
        path = tmp_path / f"{metric}.yaml"
        path.write_text(grid + f"map: {{x: nn.k_z, y: nn.gamma1, metric: {metric}}}\n")
        assert load_sweep(path).sweep.map.metric == metric


def test_shipped_simple_sweep_loads():
    loaded = load_sweep("simple_gains")
    assert len(loaded.cases()) == 18 and loaded.sweep.map is not None


@pytest.mark.parametrize("path", sorted(SWEEP_DIR.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_shipped_sweep_validates(path):
    """Every shipped sweep names existing scenarios and keys they have (checked at load)."""
    loaded = load_sweep(path)
    n_points = len(loaded.cases()) // len(loaded.sweep.variants)
    assert n_points >= 2


def test_envelope_covers_the_issue_grid():
    loaded = load_sweep("envelope")
    assert len(loaded.cases()) == 100


def test_a_monte_carlo_where_no_draw_flies_writes_its_statistics_without_a_figure(tmp_path, capsys):
    """Every draw of duration_s is shorter than the scenario's 1-ms dt_s, which the scenario
    refuses: each case is an error (status 1), the statistics say so (no draw, NaN), and no
    figure of nothing is drawn.  (A range its key refuses alone, nn.gamma1 below 0, is
    refused before anything flies: bench.studies.sweep.cases.check_range_ends.)"""
    import json
    path = tmp_path / "mc.yaml"
    path.write_text("monte_carlo: true\nbase: {augmented: simple_augmented}\n"
                    "random: {samples: 3, seed: 1, ranges: {duration_s: [0.0001, 0.0009]}}\n")
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--workers", "1", "--out", str(out)]) == 1
    printed = capsys.readouterr()
    assert "Traceback" not in printed.err and "no draw was flown" in printed.out
    stats = json.loads((out / "monte_carlo.json").read_text())
    assert stats["figure"] is False and stats["summary"][0]["draws"] == 0
    assert stats["summary"][0]["not_flown"] == 3
    assert not (out / "monte_carlo.png").exists()


def test_cli_refuses_a_negative_seed_before_making_its_out_dir(tmp_path, capsys):
    path = tmp_path / "seed.yaml"
    path.write_text(BAD["negative random seed"][0])
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "random.seed" in err and "Traceback" not in err and not (tmp_path / "out").exists()


def test_a_command_that_never_moves_is_warned_of_once_per_file(tmp_path, capsys):
    path = tmp_path / "idle.yaml"
    path.write_text("base: {baseline: simple_baseline, augmented: simple_augmented}\n"
                    "set: {duration_s: 0.5}\ngrid: {nn.k_z: [1, 2]}\n")
    assert main(["sweep", str(path), "--dry-run"]) == 0
    err = capsys.readouterr().err
    assert err.count("bench: warning:") == 1
    assert f"{path}: base 'baseline' with set: command.start_s = 1 s is at or after the run's end" in err
    path.write_text(path.read_text().replace("grid: {nn.k_z: [1, 2]}", "grid: {duration_s: [0.5, 2]}")
                    .replace("set: {duration_s: 0.5}\n", ""))
    capsys.readouterr()
    assert main(["sweep", str(path), "--dry-run"]) == 0
    assert "warning" not in capsys.readouterr().err          # each case has its own duration


@pytest.mark.parametrize("low, high", [(0.501, 3.499), (0.5, 2.5), (1, 3)])
def test_integer_ranges_whose_draws_round_inside_them_load(tmp_path, low, high):
    """As the shipped Monte Carlo draws turbulence severity over [-0.499, 3.499] (0 to 3 equally
    likely); half-integer ends round inside too (a draw is never exactly an end)."""
    path = tmp_path / "ok.yaml"
    path.write_text(f"base: simple_augmented\nrandom: {{samples: 2, ranges: {{nn.hidden_neurons: [{low}, {high}]}}, "
                    f"integer: [nn.hidden_neurons]}}\n")
    assert load_sweep(path).sweep.random.ranges["nn.hidden_neurons"] == (low, high)


def test_a_law_key_swept_over_a_base_flying_another_law_is_warned_of(tmp_path, capsys):
    """base {mrac, l1} over mrac keys: the l1 cases are one flight repeated; a baseline base
    over a law's keys (the shipped simple_gains) is the sweep's pairing and is not warned of."""
    path = tmp_path / "sw.yaml"
    path.write_text("base: {mrac: simple_mrac, l1: simple_l1}\nset: {duration_s: 3}\n"
                    "grid: {mrac.gamma: [1, 1000]}\n")
    assert main(["sweep", str(path), "--dry-run"]) == 0
    err = capsys.readouterr().err
    assert "base 'l1': mrac.gamma changes nothing: the mrac law is not enabled" in err
    assert "its cases repeat one flight" in err and "base 'mrac'" not in err
    assert main(["sweep", "simple_gains", "--dry-run"]) == 0
    assert "changes nothing" not in capsys.readouterr().err


@pytest.mark.parametrize("metric", ["peak_mrac_theta_norm", "peak_l1_sigma_norm", "peak_elevator_pos_rad",
                                    "peak_elevator_rate_rad_s", "time_on_rate_limit_s"])
def test_a_map_of_a_law_or_mapped_control_metric_loads(tmp_path, metric):
    """Metrics only some runs have (another law's norm, a mapped aircraft's control) are known."""
    path = tmp_path / "ok.yaml"
    path.write_text(GOOD.replace("[1, 10]}", "[1, 10], nn.gamma1: [1, 2]}")
                    + f"map: {{x: nn.k_z, y: nn.gamma1, metric: {metric}}}\n")
    assert load_sweep(path).sweep.map.metric == metric

