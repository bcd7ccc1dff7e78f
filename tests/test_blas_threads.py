"""One BLAS thread per process (bench/blas_threads.py): in the workers, and kept where set."""

import json
import os
import subprocess
import sys
import textwrap

from bench.blas_threads import ONE_THREAD_ENV, one_thread_in_children, one_thread_per_process
from bench.cli import main

# Run in a fresh interpreter: the forkserver's environment is fixed when the first pool of a
# process starts it, so a worker of this test process would show whatever an earlier test had.
_WORKER_THREADS = textwrap.dedent("""
    import json, os, sys
    from bench.workers import worker_pool

    def threads_after_a_threaded_product():
        import numpy
        numpy.ones((400, 400)) @ numpy.ones((400, 400))   # large enough for OpenBLAS to split
        return {"env": {k: os.environ.get(k) for k in %r},
                "threads": len(os.listdir("/proc/self/task"))}

    if __name__ == "__main__":
        with worker_pool(1, ("os",)) as pool:
            worker = pool.submit(threads_after_a_threaded_product).result()
        worker["parent_env_after"] = {k: os.environ.get(k) for k in %r}
        print(json.dumps(worker))
""") % (list(ONE_THREAD_ENV), list(ONE_THREAD_ENV))


def test_a_worker_runs_its_linear_algebra_in_one_thread(tmp_path):
    script = tmp_path / "pool.py"
    script.write_text(_WORKER_THREADS)
    env = {k: v for k, v in os.environ.items() if k not in ONE_THREAD_ENV}
    env["PYTHONPATH"] = os.pathsep.join(sys.path)
    out = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True,
                         timeout=120, check=True)
    worker = json.loads(out.stdout)
    assert worker["env"] == ONE_THREAD_ENV
    assert worker["threads"] == 1                          # no OpenBLAS thread beside the worker's own
    assert set(worker["parent_env_after"].values()) == {None}   # the caller's environment is left as it was


def test_a_thread_count_the_user_set_is_kept(monkeypatch):
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "4")
    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    with one_thread_in_children():
        assert os.environ["OPENBLAS_NUM_THREADS"] == "4"
        assert os.environ["OMP_NUM_THREADS"] == "1"
    assert os.environ["OPENBLAS_NUM_THREADS"] == "4"
    assert "OMP_NUM_THREADS" not in os.environ
    one_thread_per_process()
    assert os.environ["OPENBLAS_NUM_THREADS"] == "4"


def test_the_command_line_asks_for_one_thread_before_a_command_runs(monkeypatch, capsys):
    for name in ONE_THREAD_ENV:
        monkeypatch.delenv(name, raising=False)
    assert main(["list"]) == 0
    assert {k: os.environ.get(k) for k in ONE_THREAD_ENV} == ONE_THREAD_ENV   # so its workers get it
