"""A sweep at scale: the table assembled in chunks is the one-frame table; cases are made and
submitted as workers are free; a Monte Carlo's statistics come from ``bench sweep`` itself."""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest

from bench.cli.app import main
from bench.studies.sweep import comparable, load_sweep, run_sweep
from bench.studies.sweep.cases import iter_cases, table_of_rows
from bench.studies.sweep.executors import execute

# Rows as record_row makes them: columns that only some rows have (the NN's metrics), None in
# one row and a number in another, booleans with a missing value, strings and None.
ROWS = [
    {"case": 0, "variant": "b", "status": "ok", "error": None, "departed": False, "rms": 0.5,
     "departure_time_s": None, "design.m": 1, "key": "b-0"},
    {"case": 1, "variant": "a", "status": "departed", "error": None, "departed": True, "rms": 2.0,
     "departure_time_s": 3.5, "peak_nn": 0.1, "design.m": 2, "key": "a-1"},
    {"case": 2, "variant": "b", "status": "error", "error": "ValueError: x", "departed": False,
     "key": "b-2"},
    {"case": 3, "variant": "a", "status": "ok", "error": None, "departed": True, "rms": math.inf,
     "departure_time_s": None, "peak_nn": None, "design.m": 2.5, "key": "a-3",
     "sim_wall_time_s": 0.1, "case_wall_time_s": 0.2},
    {"case": 4, "variant": "b", "status": "no_trim", "error": "TrimError: y", "departed": None,
     "key": "b-4", "case_wall_time_s": 0.3},
]


@pytest.mark.parametrize("chunk_rows", [1, 2, 3, 4])
def test_a_table_built_in_chunks_is_the_table_built_at_once(chunk_rows):
    whole = table_of_rows(ROWS, chunk_rows=len(ROWS) + 1)
    chunked = table_of_rows(iter(ROWS), chunk_rows=chunk_rows)
    pd.testing.assert_frame_equal(chunked, whole, check_exact=True)
    assert list(whole.columns)[-3:] == ["sim_wall_time_s", "case_wall_time_s", "key"]


MANY = """\
description: scale test
base: simple_augmented
set: {duration_s: 0.05}
monte_carlo: true
random:
  samples: %(samples)d
  seed: 3
  ranges: {nn.gamma1: [10, 1000], nn.k_z: [1, 10]}
"""


def test_cases_are_made_one_at_a_time_in_the_listed_order(tmp_path):
    path = tmp_path / "many.yaml"
    path.write_text(MANY % {"samples": 50})
    loaded = load_sweep(path)
    lazy = iter_cases(loaded.sweep, loaded.scenario_paths)
    assert not isinstance(lazy, list)
    assert [s.key for s in lazy] == [s.key for s in loaded.cases()]


def test_local_workers_are_handed_cases_as_they_are_free(tmp_path):
    """The pool reads the case iterator a little ahead of the workers, never all of it."""
    path = tmp_path / "many.yaml"
    path.write_text(MANY % {"samples": 12})
    specs = load_sweep(path).cases()
    taken = []

    def lazy():
        for spec in specs:
            taken.append(spec.key)
            yield spec
    results = execute(lazy(), workers=2, count=len(specs))
    first = next(results)
    assert len(taken) < len(specs)               # the first result came before all were made
    keys = [first[0].key] + [spec.key for spec, _ in results]
    assert sorted(keys) == sorted(s.key for s in specs)


def test_bench_sweep_writes_the_monte_carlo_statistics(tmp_path, capsys):
    path = tmp_path / "mc.yaml"
    path.write_text(MANY % {"samples": 6})
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--workers", "1", "--no-progress", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "P(departure) = 0/6" in printed
    stats = json.loads((out / "monte_carlo.json").read_text())
    assert stats["summary"][0]["draws"] == 6
    assert (out / "monte_carlo.png").is_file() and (out / "monte_carlo.csv").is_file()


def test_a_sweep_resumed_after_an_interruption_gives_the_uninterrupted_table(tmp_path):
    path = tmp_path / "many.yaml"
    path.write_text(MANY % {"samples": 8})
    whole = run_sweep(path, tmp_path / "whole", workers=1, progress=False)
    seen = []

    def stop_after_three(record):
        seen.append(record["key"])
        if len(seen) == 3:
            raise KeyboardInterrupt
    stopped = run_sweep(path, tmp_path / "resumed", workers=2, progress=False, on_case=stop_after_three)
    assert stopped.interrupted and len(stopped.table) == 3
    resumed = run_sweep(path, tmp_path / "resumed", workers=2, progress=False)
    assert len(resumed.skipped) == 3 and len(resumed.ran) == 5
    pd.testing.assert_frame_equal(comparable(resumed.table), comparable(whole.table), check_exact=True)


def test_a_table_written_in_slices_reads_back_whole(tmp_path, monkeypatch):
    import bench.studies.sweep.cases as cases
    table = table_of_rows(ROWS)
    monkeypatch.setattr(cases, "TABLE_CHUNK_ROWS", 2)
    parquet, csv = cases.write_table(tmp_path, table)
    import pyarrow.parquet as pq
    assert pq.ParquetFile(parquet).num_row_groups == 3
    pd.testing.assert_frame_equal(pd.read_parquet(parquet), table, check_exact=True)
    assert list(pd.read_csv(csv)["key"]) == list(table["key"])


def test_a_sweep_of_some_of_the_cases_runs_those_cases(tmp_path):
    """A LoadedSweep whose iter_cases yields a slice (benchmarks/sweep_throughput.py does)."""
    from bench.studies.sweep import LoadedSweep
    path = tmp_path / "many.yaml"
    path.write_text(MANY % {"samples": 6})
    full = load_sweep(path)

    class Slice(LoadedSweep):
        def iter_cases(self, log_root=None):
            return iter(list(super().iter_cases(log_root))[2:4])
    part = run_sweep(Slice(full.path, full.sweep, full.scenario_paths), tmp_path / "out", workers=1,
                     progress=False)
    assert list(part.table["key"]) == [s.key for s in full.cases()[2:4]] == part.ran
    assert list(part.table["case"]) == [2, 3]
