"""The runner and the log: departures stop cleanly, files are whole, metadata travels."""

import json
import re

import numpy as np

from bench import load_log
from bench.cli import main
from bench.flight.experiment import run_scenario


def test_departure_stops_the_run_and_keeps_the_log(tmp_path):
    # The baseline tracks its command (x1 up to ~0.5 in 2 s) out of a state bound of 0.3.  (An
    # open loop, k_p = 0 and k_state = 0, is refused since f4881d6: its A_hat is not Hurwitz.)
    out = run_scenario("simple_baseline", {"plant.state_bound": 0.3, "duration_s": 10},
                       out_dir=tmp_path, plots=False)
    run = out.summary["run"]
    assert run["departed"] and run["departure_reason"].startswith("|x| exceeded")
    assert 0 < run["departure_time_s"] < 10
    log = load_log(tmp_path)
    assert log["time_s"].iloc[-1] == run["departure_time_s"]
    assert np.abs(log[["x1", "x2"]].to_numpy()[-1]).max() > 0.3
    assert json.loads((tmp_path / "summary.json").read_text())["run"]["departed"] is True


def test_log_columns_metadata_and_no_temporary_files(tmp_path):
    run_scenario("simple_augmented", {"duration_s": 2}, out_dir=tmp_path)
    log = load_log(tmp_path / "log.parquet")
    assert list(log.columns[:9]) == ["time_s", "y_cmd", "y", "y_model", "u_nominal", "u_adaptive",
                                     "u_robust", "u", "nn_weight_norm"]
    assert list(log.columns[-3:]) == ["x1", "x2", "delta"]
    meta = log.attrs["metadata"]
    assert meta["scenario"]["nn"]["enabled"] is True
    assert meta["versions"]["jsbsim"] and meta["git_revision"]
    assert log.attrs["summary"]["run"]["steps"] == len(log) == 2001
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
    assert {"response.png", "controls.png", "errors.png"} <= {p.name for p in tmp_path.iterdir()}


def test_applied_control_is_eq_19(tmp_path):
    log = run_scenario("simple_augmented", {"duration_s": 3}).frame
    np.testing.assert_allclose(log["u"], log["u_nominal"] - (log["u_adaptive"] - log["u_robust"]),
                               atol=1e-12)


def test_cli_run_writes_and_prints(tmp_path, capsys):
    assert main(["run", "simple_baseline", "--set", "duration_s=2", "--out", str(tmp_path),
                 "--no-plots"]) == 0
    text = capsys.readouterr().out
    assert "peak_tracking_error_pct" in text and (tmp_path / "summary.json").exists()


def test_the_frame_of_a_run_holds_its_data_column_by_column_across_copy_blocks():
    from bench.io.log import TRANSPOSE_BLOCK_ROWS, result_frame
    from bench.sim.runner import RunResult

    rng = np.random.default_rng(3)
    for n_rows in (0, 1, TRANSPOSE_BLOCK_ROWS, TRANSPOSE_BLOCK_ROWS + 1, 3 * TRANSPOSE_BLOCK_ROWS - 7):
        data = rng.normal(size=(n_rows, 5))
        columns = ("time_s", "y_cmd", "y", "y_model", "u")
        frame = result_frame(RunResult(columns, data))
        assert list(frame.columns) == list(columns)
        np.testing.assert_array_equal(frame.to_numpy(), data)
        data[:] = np.nan                                  # the frame owns its values
        assert not frame.isna().to_numpy().any()


def _strict(text: str):
    """Parse JSON as strict parsers do: NaN, Infinity and -Infinity are errors."""
    def refuse(constant):
        raise ValueError(f"not strict JSON: {constant}")
    return json.loads(text, parse_constant=refuse)


def test_a_metric_that_is_not_finite_is_null_in_every_json_file_and_nan_when_read(tmp_path, capsys):
    """Sensor noise of 1e300 overflows the rms (inf); the rate of a 2-step run is NaN; the
    baseline has no NN weights (NaN): summary.json, the log's metadata and the export's sidecar
    are strict JSON with null there, the terminal prints inf and nan as before, and load_log
    reads the nulls back as NaN."""
    import pyarrow.parquet as pq
    out = tmp_path / "run"
    assert main(["run", "simple_baseline", "--set", "duration_s=0.5", "--set",
                 "uncertainty.sensor.noise_std=[1e300, 1]", "--no-plots", "--out", str(out)]) == 1
    printed = capsys.readouterr().out
    assert re.search(r"rms_tracking_error +inf\n", printed) and re.search(r"peak_nn_weight_norm +nan\n", printed)
    summary = _strict((out / "summary.json").read_text())
    assert summary["metrics"]["rms_tracking_error"] is None and summary["metrics"]["peak_nn_weight_norm"] is None
    _strict(pq.read_schema(out / "log.parquet").metadata[b"bench"].decode())
    assert main(["export", str(out), "--format", "csv"]) == 0
    _strict((out / "log.meta.json").read_text())
    metrics = load_log(out).attrs["summary"]["metrics"]
    assert np.isnan(metrics["rms_tracking_error"]) and np.isnan(metrics["peak_nn_weight_norm"])
    assert metrics["peak_tracking_error"] == summary["metrics"]["peak_tracking_error"] > 1e298


def test_an_rms_beyond_float_range_is_inf_without_a_runtime_warning():
    """A run that blew up (|y| ~ 1e300) has an rms tracking error of inf: an outcome, said
    by the metric, not a numpy RuntimeWarning on the terminal."""
    import warnings

    import pandas as pd
    from bench.analysis.metrics import run_metrics
    n = 5
    frame = pd.DataFrame({"time_s": np.arange(n) * 0.01, "y_cmd": np.zeros(n), "y_model": np.zeros(n),
                          "y": np.array([0.0, 1e300, -1e300, 0.0, 0.0]), "u": np.zeros(n)})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        metrics = run_metrics(frame, 0.01)
    assert metrics["rms_tracking_error"] == np.inf and metrics["peak_tracking_error"] == 1e300
