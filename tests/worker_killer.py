"""Kill one local worker of the command a test runs in this process, as the system's
out-of-memory killer would (SIGKILL), once the pool has two workers busy."""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time


def kill_a_worker_soon(after_s: float = 0.5, timeout_s: float = 60.0) -> threading.Thread:
    """Start (and return) a thread that waits for two workers of a pool of this process,
    then ``after_s`` (within their first jobs), then SIGKILLs one of them."""
    def kill():
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            workers = [p.pid for p in multiprocessing.active_children()]   # the pool's workers
            if len(workers) >= 2:
                time.sleep(after_s)
                os.kill(int(workers[0]), signal.SIGKILL)
                return
            time.sleep(0.02)
    killer = threading.Thread(target=kill, daemon=True)
    killer.start()
    return killer
