"""Logs that cross between processes as shared-memory files (bench/shared_frames.py): they
arrive equal, leave no file behind, and anything else crosses the pipe as before."""

import pickle

import numpy as np
import pandas as pd
import pytest
from multiprocessing.reduction import ForkingPickler

from bench.shared_frames import MIN_SHARED_BYTES, share_through, sharing, stop_sharing
from bench.workers import worker_pool


def _log(n_rows: int = 40_001, n_cols: int = 12) -> pd.DataFrame:
    """A frame shaped like a run's log: float columns, ``attrs`` with the run's metadata."""
    rng = np.random.default_rng(0)
    frame = pd.DataFrame(rng.standard_normal((n_rows, n_cols)),
                         columns=["time_s"] + [f"x{i}" for i in range(n_cols - 1)])
    frame.iloc[3, 2] = np.nan
    frame.attrs = {"metadata": {"dt_s": 0.0025, "scenario_name": "a"}, "summary": {"run": {"steps": n_rows}}}
    return frame


def _assert_same(got: pd.DataFrame, sent: pd.DataFrame) -> None:
    pd.testing.assert_frame_equal(got, sent, check_exact=True)
    assert got.attrs == sent.attrs


def test_a_log_crosses_as_a_file_and_arrives_equal():
    frame = _log()
    with sharing() as directory:
        data = ForkingPickler.dumps(frame)
        assert len(data) < frame.to_numpy().nbytes / 100       # the values are not in the pickle
        assert len(list(directory.iterdir())) == 1
        _assert_same(pickle.loads(data), frame)
        assert list(directory.iterdir()) == []                   # the receiver deleted it


def test_a_frame_with_a_column_that_is_not_float_crosses_the_pipe():
    frame = _log().assign(flag=1)
    with sharing() as directory:
        data = ForkingPickler.dumps(frame)
        assert list(directory.iterdir()) == []
        assert len(data) > frame["x0"].to_numpy().nbytes
        _assert_same(pickle.loads(data), frame)


def test_a_small_frame_crosses_the_pipe():
    frame = _log(n_rows=10)
    assert frame.to_numpy().nbytes < MIN_SHARED_BYTES
    with sharing() as directory:
        _assert_same(pickle.loads(ForkingPickler.dumps(frame)), frame)
        assert list(directory.iterdir()) == []


def test_only_what_processes_send_each_other_is_routed():
    frame = _log()
    with sharing() as directory:
        data = pickle.dumps(frame)                 # a caller's own pickle, e.g. to a file
        assert len(data) > frame.to_numpy().nbytes and list(directory.iterdir()) == []


def test_after_the_block_frames_cross_the_pipe_and_the_directory_is_gone():
    frame = _log()
    with sharing() as directory:
        ForkingPickler.dumps(frame)                # never received: the block removes it
    assert not directory.exists()
    assert len(ForkingPickler.dumps(frame)) > frame.to_numpy().nbytes


def test_a_block_within_another_leaves_the_outer_one_sharing():
    frame = _log()
    with sharing() as outer:
        with sharing():
            pass
        ForkingPickler.dumps(frame)
        assert len(list(outer.iterdir())) == 1


def test_a_directory_that_refuses_the_file_sends_it_through_the_pipe(tmp_path):
    frame = _log()
    share_through(tmp_path / "not_there")           # open() fails as on a full file system
    try:
        data = ForkingPickler.dumps(frame)
    finally:
        stop_sharing()
    assert len(data) > frame.to_numpy().nbytes
    _assert_same(pickle.loads(data), frame)


def test_where_no_directory_can_be_made_frames_cross_the_pipe(monkeypatch, tmp_path):
    import bench.shared_frames as shared_frames
    monkeypatch.setattr(shared_frames, "_shared_memory_root", lambda: str(tmp_path / "not_there"))
    frame = _log()
    with sharing() as directory:
        assert directory is None
        data = ForkingPickler.dumps(frame)
    assert len(data) > frame.to_numpy().nbytes
    _assert_same(pickle.loads(data), frame)


def test_a_file_cut_short_is_an_error_not_a_shorter_log():
    frame = _log()
    with sharing() as directory:
        data = ForkingPickler.dumps(frame)
        (path,) = directory.iterdir()
        path.write_bytes(path.read_bytes()[:-8])
        with pytest.raises(EOFError, match="ends early"):
            pickle.loads(data)
        assert not path.exists()


def pickled_to_send(obj) -> bytes:
    """A worker's job: ``obj`` pickled as this process would send it."""
    return bytes(ForkingPickler.dumps(obj))


def test_a_worker_receives_a_log_and_sends_one_through_files():
    frame = _log()
    with worker_pool(1, ("pandas",)) as pool:
        data = pool.submit(pickled_to_send, frame).result()
        assert len(data) < frame.to_numpy().nbytes / 100
        _assert_same(pickle.loads(data), frame)
        _assert_same(pool.submit(pd.DataFrame.copy, frame).result(), frame)


def test_a_directory_left_by_a_killed_command_goes_with_the_next_one(tmp_path, monkeypatch):
    import os
    import subprocess
    import sys
    import bench.shared_frames as shared_frames
    monkeypatch.setattr(shared_frames, "_shared_memory_root", lambda: str(tmp_path))
    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True).stdout.strip()
    orphan = tmp_path / f"bench-frames-{gone}-k1lled00"       # its command was SIGKILLed
    orphan.mkdir()
    (orphan / "0.f8").write_bytes(b"\0" * 8)
    running = tmp_path / f"bench-frames-{os.getpid()}-st1ll0n0"
    running.mkdir()
    with sharing() as directory:
        assert directory.parent == tmp_path and directory.name.startswith(f"bench-frames-{os.getpid()}-")
    assert not orphan.exists() and running.exists()
