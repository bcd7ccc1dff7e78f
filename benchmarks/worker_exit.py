"""How long the workers of a parallel command outlive it when it is SIGKILLed.

Run: ``python benchmarks/worker_exit.py`` (numbers in its output; nothing is asserted;
``tests/test_signals.py`` asserts that they go).  Each trial starts a 2-worker
``bench sweep`` in a session of its own, waits until its workers fly, SIGKILLs the command
and times until no process of that session is left running (the workers, and the
resource tracker they hold open).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SWEEP = "base: simple_augmented\nset: {duration_s: 300}\ngrid: {nn.k_z: [1, 2, 3, 4]}\n"


def session_members(sid: int) -> list[int]:
    """The live processes of session ``sid`` (a zombie has exited: it only waits to be reaped)."""
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            state, _, _, session = stat.rsplit(")", 1)[1].split()[:4]
            if int(session) == sid and state != "Z":
                pids.append(int(entry.name))
    return pids


def trial(tmp: Path) -> float:
    sweep = tmp / "long.yaml"
    sweep.write_text(SWEEP)
    proc = subprocess.Popen([sys.executable, "-m", "bench.cli", "sweep", str(sweep), "--workers", "2",
                             "--no-progress", "--no-plots", "--out", str(tmp / "out")], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 120
    while len(session_members(proc.pid)) < 4 and time.monotonic() < deadline:   # command, tracker, 2 workers
        time.sleep(0.05)
    time.sleep(3.0)                                     # the workers are flying their cases
    proc.kill()
    t0 = time.monotonic()
    proc.wait()
    while session_members(proc.pid):
        if time.monotonic() - t0 > 60:
            return float("inf")
        time.sleep(0.01)
    return time.monotonic() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=5)
    args = parser.parse_args()
    times = []
    for i in range(args.trials):
        with tempfile.TemporaryDirectory() as tmp:
            times.append(trial(Path(tmp)))
    print("every process gone after SIGKILL of bench sweep --workers 2: "
          + " ".join(f"{t:.2f}" for t in times)
          + f" s (median {statistics.median(times):.2f} s, max {max(times):.2f} s)")


if __name__ == "__main__":
    main()
