"""``bench compare``: the metrics table against values computed here from the logs, and refusals."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from bench.cli import main
from bench.analysis.compare import RunLog, check_comparable, load_runs
from bench.flight.experiment import run_scenario
from bench.io.log import load_log


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    """Shortened simple-example runs: a comparable pair and two that differ from it."""
    root = tmp_path_factory.mktemp("logs")
    runs = {
        "base": ("simple_baseline", {"duration_s": 5}),
        "aug": ("simple_augmented", {"duration_s": 5}),
        "short": ("simple_augmented", {"duration_s": 4}),
        "half_amp": ("simple_augmented", {"duration_s": 5, "command.amplitude": 0.5}),
    }
    for label, (scenario, overrides) in runs.items():
        run_scenario(scenario, overrides, out_dir=root / label, plots=False)
    return root


def _expected(run_dir) -> dict:
    """The table's values, computed independently from the log with numpy."""
    f = load_log(run_dir)
    dt = f["time_s"].iloc[1] - f["time_s"].iloc[0]
    err = f["y"].to_numpy() - f["y_model"].to_numpy()
    u = f["u"].to_numpy()
    return {
        "rms_tracking_error": np.sqrt(np.mean(err ** 2)),
        "peak_tracking_error": np.abs(err).max(),
        "peak_tracking_error_pct": 100 * np.abs(err).max() / np.abs(f["y_model"].to_numpy()).max(),
        "peak_u": np.abs(u).max(),
        "peak_u_rate_per_s": np.abs(np.diff(u)).max() / dt,
        "peak_nn_output": np.abs(f["u_adaptive"].to_numpy()).max(),
    }


def test_compare_writes_table_with_values_from_the_logs(logs, tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare", str(logs / "base"), str(logs / "aug"), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "peak_tracking_error_pct" in printed and "base" in printed and "aug" in printed

    table = pd.read_csv(out / "metrics.csv")
    assert list(table["run"]) == ["base", "aug"]
    assert not table["departed"].any()
    for _, row in table.iterrows():
        for key, value in _expected(logs / row["run"]).items():
            assert row[key] == pytest.approx(value, rel=1e-6, abs=1e-12), (row["run"], key)
    # the baseline has no NN output; the augmented run's NN is active
    assert table.loc[0, "peak_nn_output"] == 0.0 and table.loc[1, "peak_nn_output"] > 0.0
    # the NN shrinks the tracking error: the comparison must show it
    assert table.loc[1, "peak_tracking_error"] < table.loc[0, "peak_tracking_error"]

    md = (out / "metrics.md").read_text()
    assert md.startswith("| run |") and md.count("\n| ") == 2  # header, rule, one row per run
    for name in ("response", "controls", "nn", "errors"):
        assert (out / f"overlay_{name}.png").stat().st_size > 10_000


@pytest.mark.parametrize("other, what", [("short", "durations differ (5 s vs 4 s)"),
                                         ("half_amp", "command signals differ")])
def test_compare_refuses_logs_that_differ(logs, tmp_path, capsys, other, what):
    out = tmp_path / "cmp"
    rc = main(["compare", str(logs / "aug"), str(logs / other), "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    assert f"'aug' and '{other}'" in err and what in err and "--force" in err
    assert not (out / "metrics.csv").exists()


def test_compare_force_compares_anyway(logs, tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare", str(logs / "aug"), str(logs / "half_amp"), "--out", str(out), "--force",
                 "--no-plots"]) == 0
    assert "command signals differ" in capsys.readouterr().err
    assert len(pd.read_csv(out / "metrics.csv")) == 2


def test_compare_refuses_a_run_given_twice(logs, tmp_path, capsys):
    """A run against itself (the same directory, or it and its log file) is a slip of the shell."""
    out = tmp_path / "cmp"
    rc = main(["compare", str(logs / "aug"), str(logs / "aug" / "log.parquet"), "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and "the same run given twice" in err
    assert not out.exists()


def test_compare_refuses_a_directory_without_a_log(logs, tmp_path, capsys):
    assert main(["compare", str(logs / "aug"), str(tmp_path)]) == 2
    assert "no log.parquet" in capsys.readouterr().err


def test_a_departed_run_stays_comparable_over_the_time_it_flew(logs):
    base, aug = load_runs([logs / "base", logs / "aug"])
    frame = aug.frame.iloc[:2000].copy()
    frame.attrs = {**aug.frame.attrs,
                   "summary": {"run": {"departed": True, "departure_time_s": 1.999}}}
    departed = RunLog("departed", frame)
    assert check_comparable([base, departed]) == []
    # ... but not when its command differs over that time
    frame2 = frame.copy()
    frame2.attrs = frame.attrs
    frame2.loc[1500, "y_cmd"] += 0.1
    problems = check_comparable([base, RunLog("edited", frame2)])
    assert len(problems) == 1 and "'base' and 'edited'" in problems[0] and "t = 1.5 s" in problems[0]


@pytest.mark.parametrize("two_axis_first", [False, True])
def test_compare_force_across_plants_with_other_outputs_draws_what_it_can(logs, tmp_path, capsys,
                                                                         two_axis_first):
    """A simple-example run (y, u) against a two-axis one (y_0, y_1, u_0, u_1): the overlays
    draw the first run's outputs, the other run is left out of them, and one warning says so."""
    two = tmp_path / "two_axis"
    run_scenario("two_axis_baseline", {"duration_s": 2}, out_dir=two, plots=False)
    pair = [str(two), str(logs / "base")] if two_axis_first else [str(logs / "base"), str(two)]
    out = tmp_path / "cmp"
    assert main(["compare", *pair, "--out", str(out), "--force"]) == 0
    err = capsys.readouterr().err
    other = "base" if two_axis_first else "two_axis"
    gaps = [line for line in err.splitlines() if line.startswith(f"warning (--force): {other!r} has no")]
    assert len(gaps) == 1 and "overlay_response" in gaps[0] and "overlay_controls" in gaps[0]
    for name in ("response", "controls", "errors"):
        assert (out / f"overlay_{name}.png").stat().st_size > 10_000
    assert not (out / "overlay_difference.png").exists()     # no later run has the first's outputs
    assert len(pd.read_csv(out / "metrics.csv")) == 2


def test_compare_says_when_the_tables_y_and_u_are_other_quantities_in_other_runs(logs, tmp_path, capsys):
    """The simple example's y is x1 (no unit), the flying wing's alpha - alpha_trim [rad]: under
    one [y] heading the note and a warning say so, naming each run's."""
    wing = tmp_path / "wing"
    run_scenario("flying_wing_600_baseline", {"duration_s": 0.5}, out_dir=wing, plots=False)
    out = tmp_path / "cmp"
    assert main(["compare", str(logs / "base"), str(wing), "--out", str(out), "--force", "--no-plots"]) == 0
    captured = capsys.readouterr()
    assert ("bench compare: warning: the table's [y] columns mix quantities: x1 in 'base', "
            "alpha - alpha_trim [rad] in 'wing'") in captured.err
    assert "the table's [u] columns mix quantities: u in 'base', q_c [rad/s] in 'wing'" in captured.err
    note = "y = x1 in 'base', alpha - alpha_trim [rad] in 'wing' (different quantities"
    assert note in captured.out and note in (out / "metrics.md").read_text()
    assert main(["compare", str(logs / "base"), str(logs / "aug"), "--out", str(out), "--no-plots"]) == 0
    assert "mix quantities" not in capsys.readouterr().err
    assert "y = x1 as logged; u = u" in (out / "metrics.md").read_text()


def test_the_adaptive_overlay_draws_every_law_s_u_ad_and_no_baseline(logs, tmp_path):
    """overlay_nn drew the NN's runs only: an MRAC run beside them had no u_ad overlay at all."""
    from bench.figures.compare_plots import fig_overlay_nn
    run_scenario("simple_mrac", {"duration_s": 5}, out_dir=tmp_path / "mrac", plots=False)
    runs = load_runs([logs / "base", logs / "aug", tmp_path / "mrac"])
    fig = fig_overlay_nn(runs)
    labels = [line.get_label() for line in fig.axes[0].get_lines()]
    assert labels == ["aug (nn)", "mrac (mrac)"]
    assert "adaptive control" in fig.axes[0].get_ylabel()
    mrac_u_ad = load_log(tmp_path / "mrac")["u_adaptive"].to_numpy()
    drawn = np.asarray(fig.axes[0].get_lines()[1].get_ydata())         # decimated for drawing,
    assert np.abs(drawn).max() == pytest.approx(np.abs(mrac_u_ad).max())  # its peaks kept
