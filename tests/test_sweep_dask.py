"""Sweeps on a real dask cluster: ``dask scheduler`` and two ``dask worker`` processes started
as subprocesses (tests/dask_processes.py).  The table is the local one; a worker killed in
the middle of the sweep costs nothing but time; the cluster stops with no process left."""

from __future__ import annotations

import os

import pandas as pd
import pytest

pytest.importorskip("dask.distributed")

from dask_processes import DaskProcesses, session_alive  # noqa: E402

from bench.studies.sweep import comparable, run_sweep  # noqa: E402

# Eight cases of the simple example's 100-s flight (0.1-0.3 s of work each): long enough for
# a worker to be killed while it flies one, short enough for a test.
SWEEP = """\
description: dask test sweep
base: {baseline: simple_baseline, augmented: simple_augmented}
set: {duration_s: 100}
cases:
  - {nn.k_z: 1.0}
  - {nn.k_z: 3.0}
  - {nn.k_z: 10.0}
  - {nn.k_z: 30.0}
"""


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("dask-sweep") / "sweep.yaml"
    path.write_text(SWEEP)
    return path


@pytest.fixture(scope="module")
def local(sweep_file, tmp_path_factory):
    return run_sweep(sweep_file, tmp_path_factory.mktemp("local"), workers=1, progress=False)


@pytest.fixture
def cluster(tmp_path):
    """Two workers; stopped (everything it started SIGKILLed if need be) even if the test fails."""
    processes = DaskProcesses(2, tmp_path / "cluster")
    with processes:
        yield processes


def test_a_sweep_on_dask_worker_processes_gives_the_local_table(cluster, sweep_file, local, tmp_path):
    on_dask = run_sweep(sweep_file, tmp_path / "out", dask=cluster.address, progress=False)
    assert len(on_dask.ran) == 8 and on_dask.failures == 0
    pd.testing.assert_frame_equal(comparable(on_dask.table), comparable(local.table), check_exact=True)


def test_a_worker_killed_mid_sweep_has_its_cases_rerun_and_the_table_is_complete(
        cluster, sweep_file, local, tmp_path):
    import time
    from dask.distributed import Client
    finished, on_killed, killed = [], [], []

    def kill_a_busy_worker_after_the_first_case(record):
        finished.append(record["key"])
        if len(finished) != 1:
            return
        deadline = time.monotonic() + 30
        while not on_killed and time.monotonic() < deadline:   # a worker flying a case
            names = {a: w["name"] for a, w in observer.scheduler_info()["workers"].items()}
            busy = [(names[a], keys) for a, keys in observer.processing().items() if keys]
            if busy:
                killed.append(int(busy[0][0].removeprefix("w")))
                on_killed.extend(busy[0][1])
            else:
                time.sleep(0.005)
        if killed:
            cluster.kill_worker(killed[0])
    # The sweep's own client, connected before it: the cases still in flight when the first
    # comes back last a fraction of a second, less than a second client takes to connect (and
    # two clients of one process at once lose a task to "bound to a different event loop").
    with Client(cluster.address) as observer:
        on_dask = run_sweep(sweep_file, tmp_path / "out", dask=observer, progress=False,
                            on_case=kill_a_busy_worker_after_the_first_case)
    assert on_killed and cluster.workers[killed[0]].poll() is not None   # killed while flying ...
    assert len(finished) == 8 and on_dask.failures == 0, \
        on_dask.table.loc[on_dask.table["status"] != "ok", ["key", "status", "error"]].to_dict("records")
    assert {f"bench-case-{k}" for k in finished} >= set(on_killed)
    pd.testing.assert_frame_equal(comparable(on_dask.table), comparable(local.table), check_exact=True)


def test_a_stopped_cluster_leaves_no_process(tmp_path):
    processes = DaskProcesses(2, tmp_path / "cluster")
    try:
        processes.start()
        assert all(session_alive(p) for p in processes.processes)
    finally:
        processes.stop()
    assert not any(session_alive(p) for p in processes.processes)


def test_workers_without_the_allocator_settings_are_named_and_with_them_are_not(
        cluster, sweep_file, tmp_path, caplog):
    """The nanny's default (a trim threshold alone, glibc's adaptive mmap threshold off) is
    warned about once per sweep; workers started as docs/sweeps.md says get no warning."""
    from dask.distributed import Client
    from bench.studies.sweep.executors import DASK_WORKER_ENVIRON, allocation_note
    wanted = {name: str(value) for name, value in DASK_WORKER_ENVIRON.items()}
    with Client(cluster.address) as client:
        environs = client.run(lambda: {name: os.environ.get(name) for name in wanted})
        assert len(environs) == 2 and all(env == wanted for env in environs.values())
        assert allocation_note(client) is None
    with DaskProcesses(1, tmp_path / "defaults", allocator_settings=False) as defaults, \
            Client(defaults.address) as client:
        assert "1 of 1 dask workers run with MALLOC_TRIM_THRESHOLD_" in allocation_note(client)
        with caplog.at_level("WARNING"):
            run_sweep(sweep_file, tmp_path / "out", dask=client, progress=False)
        assert [r.getMessage() for r in caplog.records].count(allocation_note(client)) == 1
