"""Peak memory of a Monte Carlo sweep against its number of draws (issue 24: a 10,000-draw run
within 1.2x of a 100-draw run).

Run: ``python benchmarks/sweep_memory.py`` (100 and 10,000 draws of a tiny case on 2 local
workers), or ``--draws 100 1000 --scenario simple_augmented``.

Each sweep runs in a fresh Python process (``run_sweep`` into an empty directory, progress
bar off), which prints the peak resident set of the sweep's own process (``RUSAGE_SELF``)
and of its largest worker: the workers are forks of the fork server, not children of the
sweep's process, so their peaks (``VmHWM`` in ``/proc/<pid>/status``) are read every 0.2 s
while they live.  The case is tiny on purpose (``duration_s`` set short by the
sweep's ``set:``): what is measured is what the sweep machinery holds per case, not a flight.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

TINY = """\
description: memory benchmark, {draws} draws of a {duration_s}-s case
base: {scenario}
set: {{duration_s: {duration_s}}}
monte_carlo: true
random:
  samples: {draws}
  seed: 24
  ranges: {{{ranges}}}
"""

#: Keys drawn per scenario kind (the simple example has no aircraft to scale).
RANGES = {"simple": "nn.gamma1: [10, 1000], nn.k_z: [1, 10]",
          "flying_wing": "plant.aero_scale.cm_alpha: [0.7, 1.3], plant.actuator.wn_rad_s: [30.0, 75.0]"}

CHILD = """\
import json, os, resource, sys, threading, time
sys.path.insert(0, {root!r})
from bench.studies.sweep import run_sweep

def descendants_peak_kb(root):
    # the workers are forks of the fork server, itself a child of this process: RUSAGE_CHILDREN
    # sees neither while they live, so each one's own peak (VmHWM) is read from /proc
    parents = {{}}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{{entry}}/stat") as f:
                    parents[int(entry)] = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                pass
    peak, stack = 0, [root]
    while stack:
        pid = stack.pop()
        for child in (c for c, p in parents.items() if p == pid):
            stack.append(child)
            try:
                with open(f"/proc/{{child}}/status") as f:
                    peak = max(peak, *(int(l.split()[1]) for l in f if l.startswith("VmHWM:")))
            except (OSError, ValueError):
                pass
    return peak

peak = [0]
done = threading.Event()
def sample():
    while not done.wait(0.2):
        peak[0] = max(peak[0], descendants_peak_kb(os.getpid()))
threading.Thread(target=sample, daemon=True).start()
t0 = time.perf_counter()
result = run_sweep({sweep!r}, {out!r}, workers={workers}, progress=False)
wall = time.perf_counter() - t0
done.set()
print(json.dumps({{"cases": len(result.table), "failures": result.failures, "wall_s": wall,
                  "self_maxrss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
                  "workers_maxrss_kb": max(peak[0], resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)}}))
"""


def measure(draws: int, scenario: str, duration_s: float, workers: int, tmp: Path) -> dict:
    kind = "simple" if scenario.startswith("simple") else "flying_wing"
    sweep = tmp / f"tiny_{draws}.yaml"
    sweep.write_text(TINY.format(draws=draws, duration_s=duration_s, scenario=scenario, ranges=RANGES[kind]))
    code = CHILD.format(root=str(ROOT), sweep=str(sweep), out=str(tmp / f"out_{draws}"), workers=workers)
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SystemExit(f"{draws} draws: the sweep failed:\n{done.stderr[-3000:]}")
    row = json.loads(done.stdout.strip().splitlines()[-1])
    row["draws"], row["process_wall_s"] = draws, time.perf_counter() - t0
    return row


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--draws", type=int, nargs="+", default=[100, 10_000])
    parser.add_argument("--scenario", default="flying_wing_600_augmented")
    parser.add_argument("--duration-s", type=float, default=0.05)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory(prefix="sweep-memory-") as tmp:
        for draws in args.draws:
            rows.append(measure(draws, args.scenario, args.duration_s, args.workers, Path(tmp)))
            r = rows[-1]
            print(f"{draws:>7} draws: {r['cases']} cases ({r['failures']} failed) in {r['wall_s']:.1f} s; "
                  f"peak RSS sweep process {r['self_maxrss_kb'] / 1024:.1f} MiB, "
                  f"largest worker {r['workers_maxrss_kb'] / 1024:.1f} MiB", flush=True)
    base = rows[0]
    print(f"scenario {args.scenario}, duration_s {args.duration_s}, {args.workers} workers; ratio to "
          f"{base['draws']} draws (target <= 1.2):")
    for r in rows[1:]:
        print(f"  {r['draws']} draws: sweep process {r['self_maxrss_kb'] / base['self_maxrss_kb']:.3f}x, "
              f"largest worker {r['workers_maxrss_kb'] / base['workers_maxrss_kb']:.3f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
