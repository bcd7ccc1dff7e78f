"""The workers of bench/parallel/workers.py: one BLAS thread each, and the code this process runs,
whatever the working directory."""

import json
import os
import subprocess
import sys
import textwrap

# Run in a fresh interpreter: a pool started from there, as a command starts one.
_WORKER_FACTS = textwrap.dedent("""
    import json, sys
    import bench
    from bench.parallel.workers import worker_pool

    PATH_KEYS = ("PYTHONPATH", "PYTHONSAFEPATH")

    def facts():
        import os
        import bench
        from threadpoolctl import threadpool_info
        return {"threads": {i["internal_api"]: i["num_threads"] for i in threadpool_info()},
                "bench": bench.__file__, "env": {k: os.environ.get(k) for k in PATH_KEYS}}

    if __name__ == "__main__":
        import os
        with worker_pool(1) as pool:
            worker = pool.submit(facts).result()
        worker["parent_bench"] = bench.__file__
        worker["parent_env"] = {k: os.environ.get(k) for k in PATH_KEYS}
        print(json.dumps(worker))
""")


def _worker_facts(tmp_path, cwd=None) -> dict:
    """What a worker of a pool started by a fresh process reports, and that process."""
    script = tmp_path / "pool.py"
    script.write_text(_WORKER_FACTS)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    out = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True,
                         timeout=120, cwd=cwd, check=True)
    return json.loads(out.stdout)


def test_a_worker_runs_its_linear_algebra_in_one_thread(tmp_path):
    worker = _worker_facts(tmp_path)
    assert "openblas" in worker["threads"], worker
    assert set(worker["threads"].values()) == {1}, worker


def test_workers_run_this_process_code_from_a_directory_with_another_bench_package(tmp_path):
    other = tmp_path / "elsewhere"
    (other / "bench").mkdir(parents=True)
    (other / "bench" / "__init__.py").write_text("# another project's bench package\n")
    worker = _worker_facts(tmp_path, cwd=other)
    assert worker["bench"] == worker["parent_bench"]


def test_a_worker_starts_when_a_module_it_warms_up_is_not_installed():
    """The README's first install has no view extra: a warm-up import of bokeh is absent, and
    the workers must still start and run their jobs (bench reproduce died here)."""
    from bench.parallel.workers import worker_pool
    with worker_pool(1, imports=("bench_no_such_module", "bokeh_no_such.resources")) as pool:
        assert pool.submit(sum, (1, 2)).result(timeout=60) == 3


def test_a_workers_environment_is_the_commands(tmp_path):
    """The fork server imports with a path of its own (safe path, the command's sys.path):
    a worker must not pass that on to what it starts."""
    worker = _worker_facts(tmp_path)
    assert worker["env"] == worker["parent_env"], worker


# A pool left by an interrupt while its workers fly, then the exit the ``bench`` executable takes
# after an interrupt (:func:`bench.cli.app.console_main`: no interpreter finalisation).
_INTERRUPTED_POOL = textwrap.dedent("""
    import os, sys, time
    from bench.parallel.workers import worker_pool

    if __name__ == "__main__":
        try:
            with worker_pool(2) as pool:
                jobs = [pool.submit(time.sleep, 30) for _ in range(4)]
                time.sleep(1.0)                 # both workers are in their jobs
                raise KeyboardInterrupt
        except KeyboardInterrupt:
            print("interrupted", flush=True)
        os._exit(130)
""")


def test_a_pool_stopped_by_an_interrupt_frees_its_semaphores_before_the_block_is_left(tmp_path):
    """A pool stopped by Ctrl-C or SIGTERM releases its queues' named semaphores before the
    block is left: the command then exits without finalising the interpreter, and whatever
    was left for the exit's finalisers was reported by the resource tracker as leaked
    ("There appear to be 5 leaked semaphore objects")."""
    script = tmp_path / "interrupted_pool.py"
    script.write_text(_INTERRUPTED_POOL)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    out = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 130 and out.stdout.strip() == "interrupted", out.stderr
    assert "leaked" not in out.stderr, out.stderr
