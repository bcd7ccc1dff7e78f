"""``bench export``: a real short run as .mat and .csv read back equal to the log, and refusals."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from scipy.io import loadmat

from bench.cli import main
from bench.flight.experiment import run_scenario
from bench.io.export import matlab_name, matlab_names, sidecar_path
from bench.io.log import load_log


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A two-second augmented simple-example run."""
    out = tmp_path_factory.mktemp("export") / "simple_augmented"
    run_scenario("simple_augmented", {"duration_s": 2}, out_dir=out, plots=False)
    return out


@pytest.fixture(scope="module")
def mat(run_dir, tmp_path_factory):
    path = tmp_path_factory.mktemp("mat") / "run.mat"
    assert main(["export", str(run_dir), "--format", "mat", "--out", str(path)]) == 0
    return loadmat(path)


def test_mat_holds_every_column_as_a_column_vector_equal_to_the_log(run_dir, mat):
    frame = load_log(run_dir)
    for col in frame.columns:
        assert mat[col].shape == (len(frame), 1), col
        np.testing.assert_array_equal(mat[col][:, 0], frame[col].to_numpy(), err_msg=col)


def test_mat_metadata_decodes_to_the_logs_metadata(run_dir, mat):
    frame = load_log(run_dir)
    assert json.loads(str(mat["metadata_json"][0])) == json.loads(json.dumps(frame.attrs["metadata"]))
    assert json.loads(str(mat["summary_json"][0]))["run"] == frame.attrs["summary"]["run"]


def test_mat_lists_the_column_names_in_log_order(run_dir, mat):
    names = [str(c[0]) for c in mat["column_names"].ravel()]
    assert names == list(load_log(run_dir).columns)


def test_csv_reads_back_equal_to_the_log(run_dir, tmp_path):
    path = tmp_path / "run.csv"
    assert main(["export", str(run_dir), "--format", "csv", "--out", str(path)]) == 0
    back = pd.read_csv(path)
    pd.testing.assert_frame_equal(back, load_log(run_dir), check_exact=True)


def test_csv_sidecar_holds_the_metadata(run_dir, tmp_path):
    path = tmp_path / "run.csv"
    assert main(["export", str(run_dir), "--format", "csv", "--out", str(path)]) == 0
    meta = json.loads(sidecar_path(path).read_text())
    assert meta["metadata"]["scenario_name"] == "simple_augmented"


def test_default_output_is_next_to_the_log(run_dir):
    assert main(["export", str(run_dir), "--format", "mat"]) == 0
    assert (run_dir / "log.mat").is_file()


def test_export_refuses_a_directory_without_a_log(tmp_path, capsys):
    assert main(["export", str(tmp_path), "--format", "mat"]) == 2
    err = capsys.readouterr().err
    assert str(tmp_path) in err and "no log.parquet" in err
    assert not (tmp_path / "log.mat").exists()


@pytest.mark.parametrize("fmt, name", [("mat", "log.csv"), ("csv", "log.MAT")])
def test_an_out_named_for_the_other_format_is_refused(run_dir, tmp_path, fmt, name, capsys):
    assert main(["export", str(run_dir), "--format", fmt, "--out", str(tmp_path / name)]) == 2
    assert f"for a {fmt} file (give --format" in capsys.readouterr().err
    assert not (tmp_path / name).exists()


def test_matlab_names_are_valid_and_unique():
    names = matlab_names(["time_s", "1st", "a-b", "a_b", "x" * 80])
    assert names[:4] == ["time_s", "x1st", "a_b", "a_b_2"]
    assert all(n[0].isalpha() and len(n) <= 63 and n.replace("_", "").isalnum() for n in names)
    assert matlab_name("alpha_deg") == "alpha_deg"


@pytest.mark.parametrize("fmt", ["csv", "mat"])
@pytest.mark.parametrize("name", ["log.parquet", "summary.json", ""])
def test_an_out_over_the_runs_own_files_is_refused(run_dir, fmt, name, capsys):
    before = {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()}
    out = run_dir / name if name else run_dir
    assert main(["export", str(run_dir), "--format", fmt, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"--out {out}: would overwrite the run" in err and "choose another --out" in err
    assert {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()} == before


@pytest.mark.parametrize("name", ["log.parquet", "summary.json", "view.html", "fig.png"])
def test_an_out_named_for_another_bench_file_is_refused(run_dir, tmp_path, name, capsys):
    assert main(["export", str(run_dir), "--format", "csv", "--out", str(tmp_path / name)]) == 2
    assert "name for a csv file (expected a .csv name)" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("fmt", ["csv", "mat"])
def test_export_refuses_an_unfinished_run_as_view_and_compare_do(run_dir, tmp_path, fmt, capsys):
    half = tmp_path / "half"
    half.mkdir()
    (half / "log.parquet").write_bytes((run_dir / "log.parquet").read_bytes())
    assert main(["export", str(half), "--format", fmt]) == 2
    assert f"{half}: an unfinished run (log.parquet without summary.json)" in capsys.readouterr().err
    assert sorted(p.name for p in half.iterdir()) == ["log.parquet"]
