"""The workers' environment (bench/blas_threads.py, bench/workers.py): one BLAS thread, the
user's own settings kept, the code this process runs, whatever the working directory, and
their imports kept out of the garbage collector's passes."""

import json
import os
import subprocess
import sys
import textwrap

import pytest

from bench.blas_threads import ONE_THREAD_ENV, one_thread_per_process
from bench.cli import main

# Run in a fresh interpreter: the forkserver's environment is fixed when the first pool of a
# process starts it, so a worker of this test process would show whatever an earlier test had.
_WORKER_FACTS = textwrap.dedent("""
    import json, os, sys
    import bench
    from bench.workers import worker_pool

    def facts():
        import numpy
        import bench
        numpy.ones((400, 400)) @ numpy.ones((400, 400))   # large enough for OpenBLAS to split
        return {"env": {k: os.environ.get(k) for k in %r},
                "threads": [open(f"/proc/self/task/{t}/comm").read().strip()
                            for t in sorted(os.listdir("/proc/self/task"), key=int)],
                "bench": bench.__file__}

    if __name__ == "__main__":
        with worker_pool(1, ("os", "bench")) as pool:
            worker = pool.submit(facts).result()
        worker["parent_env_after"] = {k: os.environ.get(k) for k in %r}
        worker["parent_bench"] = bench.__file__
        print(json.dumps(worker))
""") % (list(ONE_THREAD_ENV), list(ONE_THREAD_ENV))


def _worker_facts(tmp_path, cwd=None, **env_set) -> dict:
    """What a worker of a pool started by a fresh process reports, and that process."""
    script = tmp_path / "pool.py"
    script.write_text(_WORKER_FACTS)
    env = {k: v for k, v in os.environ.items() if k not in ONE_THREAD_ENV}
    env.update(env_set)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    out = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True,
                         timeout=120, cwd=cwd, check=True)
    return json.loads(out.stdout)


def test_a_worker_runs_its_linear_algebra_in_one_thread(tmp_path):
    worker = _worker_facts(tmp_path)
    assert worker["env"] == ONE_THREAD_ENV
    # no OpenBLAS thread beside the worker's own: one would carry the main thread's name
    # (pyarrow's allocator and the worker's watch on its command keep named ones)
    main_thread, *others = worker["threads"]
    assert main_thread not in others, worker["threads"]
    assert set(worker["parent_env_after"].values()) == {None}   # the caller's environment is left as it was


def test_a_thread_count_the_user_set_is_kept(tmp_path, monkeypatch):
    worker = _worker_facts(tmp_path, OPENBLAS_NUM_THREADS="2")
    assert worker["env"]["OPENBLAS_NUM_THREADS"] == "2"
    assert worker["env"]["OMP_NUM_THREADS"] == "1"
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "4")
    one_thread_per_process()
    assert os.environ["OPENBLAS_NUM_THREADS"] == "4"


@pytest.mark.skipif(sys.version_info < (3, 11), reason="PYTHONSAFEPATH is Python 3.11's")
def test_workers_run_this_process_code_from_a_directory_with_another_bench_package(tmp_path):
    other = tmp_path / "elsewhere"
    (other / "bench").mkdir(parents=True)
    (other / "bench" / "__init__.py").write_text("# another project's bench package\n")
    worker = _worker_facts(tmp_path, cwd=other)
    assert worker["bench"] == worker["parent_bench"]


def test_the_command_line_asks_for_one_thread_before_a_command_runs(monkeypatch, capsys):
    for name in ONE_THREAD_ENV:
        monkeypatch.delenv(name, raising=False)
    assert main(["list"]) == 0
    assert {k: os.environ.get(k) for k in ONE_THREAD_ENV} == ONE_THREAD_ENV   # so its workers get it


def test_what_a_worker_imported_is_out_of_the_garbage_collectors_passes():
    import gc
    from bench.workers import worker_pool
    with worker_pool(1, ("os", "pandas")) as pool:
        frozen = pool.submit(gc.get_freeze_count).result()
    assert frozen > 10_000              # numpy and pandas alone are tens of thousands of objects
