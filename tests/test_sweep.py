"""Sweeps: same table serially, on local workers and on Dask; failures recorded; restarts resume."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pandas as pd
import pytest

from bench.studies.sweep import case_path, comparable, load_sweep, parameter_points, run_sweep

# Three points x two variants, 3-s runs of the simple example; the last point is invalid
# (dt_s = -1: a ScenarioError inside the case) and must be recorded, not stop the sweep.
SMALL_SWEEP = """\
description: test sweep
base: {baseline: simple_baseline, augmented: simple_augmented}
set: {duration_s: 3}
cases:
  - {nn.k_z: 1.0}
  - {nn.k_z: 10.0}
  - {dt_s: -1}
map: {x: nn.k_z, y: dt_s}
"""


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("sweep") / "small.yaml"
    path.write_text(SMALL_SWEEP)
    return path


@pytest.fixture(scope="module")
def serial(sweep_file, tmp_path_factory):
    return run_sweep(sweep_file, tmp_path_factory.mktemp("serial"), workers=1, progress=False)


def test_every_case_gives_one_row_in_sweep_order(serial):
    t = serial.table
    assert list(t["case"]) == list(range(6))
    assert list(t["variant"]) == ["baseline", "augmented"] * 3
    assert list(t["nn.k_z"].iloc[:4]) == [1.0, 1.0, 10.0, 10.0]
    assert {"rms_tracking_error", "peak_u", "peak_nn_output", "departure_time_s",
            "design.contraction_measure_eq25", "sim_wall_time_s", "case_wall_time_s"} <= set(t.columns)


def test_a_failing_case_is_recorded_and_the_rest_complete(serial):
    t = serial.table
    failed = t[t["status"] == "error"]
    assert list(failed["case"]) == [4, 5]
    assert all("ScenarioError" in e and "dt_s" in e for e in failed["error"])
    done = t[t["status"] != "error"]
    assert len(done) == 4 and done["rms_tracking_error"].notna().all()
    # the NN reduces the tracking error of the baseline on the true plant (paper Figs. 5-9)
    base, aug = done[done.variant == "baseline"], done[done.variant == "augmented"]
    assert (aug["rms_tracking_error"].to_numpy() < base["rms_tracking_error"].to_numpy()).all()


def test_table_is_written_as_parquet_and_csv(serial):
    parquet = pd.read_parquet(serial.out_dir / "results.parquet")
    csv = pd.read_csv(serial.out_dir / "results.csv")
    assert len(parquet) == len(csv) == 6
    pd.testing.assert_frame_equal(comparable(parquet), comparable(serial.table))
    assert list(csv["status"]) == list(parquet["status"])


def test_two_local_workers_give_the_serial_table(sweep_file, serial, tmp_path):
    parallel = run_sweep(sweep_file, tmp_path, workers=2, progress=False)
    assert len(parallel.ran) == 6
    pd.testing.assert_frame_equal(comparable(parallel.table), comparable(serial.table))


def test_a_dask_local_cluster_gives_the_serial_table(sweep_file, serial, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        on_dask = run_sweep(sweep_file, tmp_path, dask=cluster.scheduler_address, progress=False)
    assert len(on_dask.ran) == 6
    pd.testing.assert_frame_equal(comparable(on_dask.table), comparable(serial.table))


def test_a_restart_runs_only_the_cases_whose_files_are_gone(sweep_file, serial, tmp_path):
    first = run_sweep(sweep_file, tmp_path, workers=1, progress=False)
    keys = list(first.table["key"])
    mtimes = {k: os.stat(case_path(tmp_path, k)).st_mtime_ns for k in keys}
    lost = [keys[1], keys[2]]
    for k in lost:
        case_path(tmp_path, k).unlink()
    again = run_sweep(sweep_file, tmp_path, workers=1, progress=False)
    assert sorted(again.ran) == sorted(lost)
    assert sorted(again.skipped) == sorted(set(keys) - set(lost))
    for k in set(keys) - set(lost):
        assert os.stat(case_path(tmp_path, k)).st_mtime_ns == mtimes[k]
    pd.testing.assert_frame_equal(comparable(again.table), comparable(serial.table))


def test_an_interrupted_sweep_keeps_finished_cases_and_resumes(sweep_file, serial, tmp_path):
    seen = []

    def stop_after_two(record):
        seen.append(record["key"])
        if len(seen) == 2:
            raise KeyboardInterrupt

    stopped = run_sweep(sweep_file, tmp_path, workers=1, progress=False, on_case=stop_after_two)
    assert stopped.interrupted and len(stopped.table) == 2
    assert sorted(p.stem for p in (tmp_path / "cases").glob("*.json")) == sorted(seen)
    resumed = run_sweep(sweep_file, tmp_path, workers=1, progress=False)
    assert len(resumed.ran) == 4 and not set(resumed.ran) & set(seen)
    pd.testing.assert_frame_equal(comparable(resumed.table), comparable(serial.table))


def test_failed_cases_are_finished_unless_retried(sweep_file, serial, tmp_path):
    run_sweep(sweep_file, tmp_path, workers=1, progress=False)
    assert run_sweep(sweep_file, tmp_path, workers=1, progress=False).ran == []
    retried = run_sweep(sweep_file, tmp_path, workers=1, progress=False, retry_failed=True)
    assert sorted(retried.ran) == sorted(serial.table.loc[serial.table.status == "error", "key"])


def test_case_files_hold_the_parameters_and_the_outcome(serial):
    key = serial.table["key"].iloc[1]
    record = json.loads(case_path(serial.out_dir, key).read_text())
    assert record["params"] == {"nn.k_z": 1.0}
    assert record["overrides"] == {"duration_s": 3, "nn.k_z": 1.0}
    assert record["status"] == "ok" and record["row"]["rms_tracking_error"] > 0
    assert not list((serial.out_dir / "cases").glob(".*tmp"))   # no temp files left behind


def test_changing_a_fixed_key_changes_every_case_key(tmp_path, sweep_file):
    other = tmp_path / "other.yaml"
    other.write_text(SMALL_SWEEP.replace("duration_s: 3", "duration_s: 4"))
    a = {c.key for c in load_sweep(sweep_file).cases()}
    b = {c.key for c in load_sweep(other).cases()}
    assert len(a) == len(b) == 6 and not a & b


def test_random_samples_are_reproducible_and_in_range(tmp_path):
    path = tmp_path / "random.yaml"
    path.write_text("base: simple_augmented\nrandom: {samples: 50, seed: 3, ranges: "
                    "{nn.gamma1: [10, 1000], nn.hidden_neurons: [2, 20]}, log: [nn.gamma1], "
                    "integer: [nn.hidden_neurons]}\n")
    sweep = load_sweep(path).sweep
    points = parameter_points(sweep)
    assert points == parameter_points(sweep) and len(points) == 50
    gammas = [p["nn.gamma1"] for p in points]
    assert all(10 <= g <= 1000 for g in gammas)
    assert sum(g < 100 for g in gammas) > 15     # log-uniform: about half below the geometric mean
    assert all(isinstance(p["nn.hidden_neurons"], int) and 2 <= p["nn.hidden_neurons"] <= 20
               for p in points)
    path.write_text(path.read_text().replace("seed: 3", "seed: 4"))
    assert parameter_points(load_sweep(path).sweep) != points


def test_grid_is_every_combination(tmp_path):
    path = tmp_path / "grid.yaml"
    path.write_text("base: simple_augmented\ngrid: {nn.gamma1: [1, 2, 3], nn.k_z: [5, 6]}\n")
    loaded = load_sweep(path)
    assert len(loaded.cases()) == 6
    assert parameter_points(loaded.sweep)[1] == {"nn.gamma1": 1, "nn.k_z": 6}
    assert {c.variant for c in loaded.cases()} == {"simple_augmented"}


def test_a_point_drawn_again_is_flown_once_and_counted_at_every_draw(tmp_path):
    """Draws of a whole-number range repeat (8 draws of 2..4): each is a row of the table, with
    the results of the one flight of its point, so a Monte Carlo counts every draw."""
    path = tmp_path / "repeats.yaml"
    path.write_text("description: repeats\nbase: simple_augmented\nset: {duration_s: 1.5}\n"
                    "monte_carlo: true\nrandom:\n  samples: 8\n  ranges: {nn.hidden_neurons: [2, 4]}\n"
                    "  integer: [nn.hidden_neurons]\n")
    points = [p["nn.hidden_neurons"] for p in parameter_points(load_sweep(path).sweep)]
    result = run_sweep(path, tmp_path / "out", workers=1, progress=False)
    t = result.table
    assert list(t["case"]) == list(range(8)) and list(t["nn.hidden_neurons"]) == points
    assert len(result.ran) == len(set(points)) < 8 and result.repeats == 8 - len(set(points))
    for _, same in t.groupby("nn.hidden_neurons"):
        assert same["key"].nunique() == 1 and same["rms_tracking_error"].nunique() == 1
    from bench.studies.sweep.monte_carlo import summarise
    assert summarise(t).iloc[0]["draws"] == 8


@pytest.mark.parametrize("text, field, value", [("[1]", None, None), ('{"status": "ok"}', None, None),
                                               (None, "row", None), (None, "key", "other")],
                         ids=["list", "no-params", "row-null", "other-key"])
def test_a_damaged_case_record_is_flown_again_not_a_traceback(sweep_file, serial, tmp_path, text, field, value):
    """A case file that is JSON but not the whole record of its case (a list, a record without
    its parameters, a row that is not a mapping, another case's record) is flown again, as an
    unreadable one is; it was read back as finished and the table's assembly failed with an
    AttributeError, KeyError or TypeError."""
    first = run_sweep(sweep_file, tmp_path, workers=1, progress=False)
    key = first.table["key"].iloc[0]
    path = case_path(tmp_path, key)
    if text is None:
        record = json.loads(path.read_text())
        record[field] = value
        text = json.dumps(record)
    path.write_text(text)
    again = run_sweep(sweep_file, tmp_path, workers=1, progress=False)
    assert again.ran == [key]
    assert json.loads(path.read_text())["key"] == key
    pd.testing.assert_frame_equal(comparable(again.table), comparable(serial.table))


def test_a_sweep_stopped_before_any_case_finished_does_not_say_cases_are_kept(sweep_file, tmp_path, capsys,
                                                                             monkeypatch):
    """It said 'the finished cases are kept in OUT/cases' with no case finished (and no cases/)."""
    import bench.studies.sweep.run as sweep_run
    from bench.cli import main

    def stopped(*args, **kwargs):
        raise KeyboardInterrupt
        yield
    monkeypatch.setattr(sweep_run, "execute", stopped)
    assert main(["sweep", str(sweep_file), "--no-progress", "--out", str(tmp_path / "o")]) == 130
    err = capsys.readouterr().err
    assert "bench sweep: stopped; no case had finished: run the same command again" in err, err
