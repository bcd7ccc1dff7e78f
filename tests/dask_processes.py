"""A real dask cluster for tests and benchmarks: ``dask scheduler`` and ``dask worker``
processes started as subprocesses of the caller (not a LocalCluster inside it), each in its
own session, so that one worker can be killed whole and everything stopped for sure.

Used by ``tests/test_sweep_dask.py`` and ``benchmarks/sweep_throughput.py``.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from bench.studies.sweep.executors import DASK_WORKER_ENVIRON

#: Seconds to wait for the scheduler file and for the workers to join.
START_TIMEOUT_S = 120
#: Seconds a process is given to stop on SIGTERM before it is SIGKILLed.
STOP_TIMEOUT_S = 10


def _dask_command() -> list[str]:
    """``dask`` of this interpreter's environment (its ``bin/``), else ``python -m dask``."""
    beside = Path(sys.executable).with_name("dask")
    if beside.is_file():
        return [str(beside)]
    found = shutil.which("dask")
    return [found] if found else [sys.executable, "-m", "dask"]


class DaskProcesses:
    """``workers`` single-threaded ``dask worker`` processes and their ``dask scheduler``;
    with ``allocator_settings`` (the default) the workers start as docs/sweeps.md says they
    should (:data:`bench.studies.sweep.executors.DASK_WORKER_ENVIRON`), else as the nanny's
    defaults have them.

    Attributes
    ----------
    address : str
        The scheduler's ``tcp://host:port``.
    workers : list of subprocess.Popen
        One ``dask worker`` command each (its nanny and the worker process in its session).
    """

    def __init__(self, workers: int, directory: Path, allocator_settings: bool = True):
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.config_dir = None
        if allocator_settings:   # docs/sweeps.md, "Allocator settings": a dask config for the nanny
            import yaml
            self.config_dir = self.directory / "dask-config"
            self.config_dir.mkdir(exist_ok=True)
            (self.config_dir / "bench.yaml").write_text(yaml.safe_dump(
                {"distributed": {"nanny": {"pre-spawn-environ": dict(DASK_WORKER_ENVIRON)}}}))
        self.scheduler_file = self.directory / "scheduler.json"
        self.processes: list[subprocess.Popen] = []
        self.workers: list[subprocess.Popen] = []
        self.address = ""
        self._n_workers = workers

    def start(self) -> "DaskProcesses":
        dask = _dask_command()
        self.scheduler = self._popen([*dask, "scheduler", "--host", "127.0.0.1", "--port", "0",
                                      "--no-dashboard", "--scheduler-file", str(self.scheduler_file)],
                                     "scheduler")
        deadline = time.monotonic() + START_TIMEOUT_S
        while not self._scheduler_address():
            if time.monotonic() > deadline or self.scheduler.poll() is not None:
                raise RuntimeError(f"dask scheduler did not start (see {self.directory}/scheduler.log)")
            time.sleep(0.1)
        for i in range(self._n_workers):
            self.workers.append(self._popen(
                [*dask, "worker", "--scheduler-file", str(self.scheduler_file), "--nthreads", "1",
                 "--nworkers", "1", "--no-dashboard", "--name", f"w{i}", "--death-timeout", "30"],
                f"worker{i}"))
        from dask.distributed import Client
        with Client(self.address, timeout="30s") as client:
            client.wait_for_workers(self._n_workers, timeout=START_TIMEOUT_S)
        return self

    def _scheduler_address(self) -> str:
        try:
            self.address = json.loads(self.scheduler_file.read_text())["address"]
        except (OSError, ValueError, KeyError):
            return ""
        return self.address

    def _popen(self, cmd: list[str], name: str) -> subprocess.Popen:
        log = open(self.directory / f"{name}.log", "wb")
        env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
        if self.config_dir is not None:
            env["DASK_CONFIG"] = str(self.config_dir)
            # the nanny lets a variable already in its environment win over its config; a
            # nanny run in this process before (a LocalCluster) leaves its own default here
            for name in DASK_WORKER_ENVIRON:
                env.pop(name, None)
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                                env=env, cwd=self.directory)
        log.close()
        self.processes.append(proc)
        return proc

    def kill_worker(self, i: int) -> None:
        """SIGKILL worker ``i``'s whole session (nanny and worker process): a machine lost."""
        _signal_session(self.workers[i], signal.SIGKILL)
        self.workers[i].wait(timeout=STOP_TIMEOUT_S)

    def stop(self) -> None:
        """Stop every process: workers, then the scheduler; SIGKILL what outlives SIGTERM."""
        for proc in [*self.workers, *self.processes]:
            _signal_session(proc, signal.SIGTERM)
        deadline = time.monotonic() + STOP_TIMEOUT_S
        for proc in self.processes:
            try:
                proc.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
            _signal_session(proc, signal.SIGKILL)
            proc.wait(timeout=STOP_TIMEOUT_S)
        for proc in self.processes:          # the children the commands started (a nanny's worker)
            end = time.monotonic() + STOP_TIMEOUT_S
            while session_alive(proc) and time.monotonic() < end:
                _signal_session(proc, signal.SIGKILL)
                time.sleep(0.05)

    def __enter__(self) -> "DaskProcesses":
        try:
            return self.start()
        except BaseException:
            self.stop()
            raise

    def __exit__(self, *exc) -> None:
        self.stop()


def _signal_session(proc: subprocess.Popen, sig: int) -> None:
    """Send ``sig`` to every process of ``proc``'s session (its process group: the command
    was started as the leader of a new session)."""
    try:
        os.killpg(proc.pid, sig)
    except (ProcessLookupError, PermissionError):
        pass


def session_alive(proc: subprocess.Popen) -> bool:
    """Whether a process of ``proc``'s process group is still running (zombies, dead and
    waiting to be reaped by whoever is their parent now, do not count)."""
    import psutil
    for p in psutil.process_iter(["status"]):
        try:
            if os.getpgid(p.pid) == proc.pid and p.info["status"] != psutil.STATUS_ZOMBIE:
                return True
        except (ProcessLookupError, psutil.Error):
            continue
    return False
