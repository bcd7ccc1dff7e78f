"""Wall time of ``bench reproduce`` warm and on an empty numba cache, and of one cold run.

Run: ``python benchmarks/reproduce_time.py`` (numbers in its output; nothing is asserted).

The cold cases point ``NUMBA_CACHE_DIR`` at a fresh temporary directory, so numba
compiles everything as on a first run after an install, without touching the
project's own cache.  Each command runs in a subprocess, as a user would run it.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def timed(argv: list[str], env: dict | None = None) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "bench.cli", *argv], cwd=ROOT, env=env, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "rep")
        cold_env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba-cold")}
        cold_run_env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba-cold-run")}
        run = ["run", "flying_wing_600_augmented", "--no-plots", "--out", str(Path(tmp) / "one")]
        print(f"bench run flying_wing_600_augmented, cold cache: {timed(run, cold_run_env):6.1f} s")
        print(f"bench run flying_wing_600_augmented, warm:       {timed(run):6.1f} s")
        timed(["reproduce", "--out", out])                        # make sure the cache is warm
        print(f"bench reproduce, warm, {os.cpu_count()} cores:             {timed(['reproduce', '--out', out]):6.1f} s")
        print(f"bench reproduce, warm, --workers 1:           "
              f"{timed(['reproduce', '--out', out, '--workers', '1']):6.1f} s")
        print(f"bench reproduce, empty numba cache:           {timed(['reproduce', '--out', out], cold_env):6.1f} s")


if __name__ == "__main__":
    main()
