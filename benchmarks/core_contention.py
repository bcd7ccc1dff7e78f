"""What two processes at once cost each other on this machine, with no bench code in the way.

Run: ``python benchmarks/core_contention.py`` (numbers in its output; nothing is asserted).

A pool of two workers can reach at most ``2 x (one process alone) / (each of two at once)``
times the throughput of one.  This measures that ceiling for two kinds of work, each in
fresh processes started by ``subprocess`` (no pool, no fork server, no bench imports):

- ``jsbsim``: bare ``fdm.run()`` of the flying wing, the work a sweep case is made of;
- ``python``: a pure-Python integer loop that touches no memory beyond its frame, so that
  what it loses is CPU time the machine did not give (another tenant, the hypervisor), not
  a shared cache or memory bandwidth.

Each round runs one process alone, then two at once, alternately, and reports the median
over rounds.  The steal time the kernel counts (``/proc/stat``) over the run is printed
beside it: time the hypervisor gave this machine's vCPUs to someone else.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ROUNDS = 5
JSBSIM_STEPS = 150_000
PYTHON_LOOPS = 12_000_000


def _jsbsim_work() -> float:
    sys.path.insert(0, str(ROOT))
    from bench.sim.plants.flying_wing import flying_wing_plant
    plant = flying_wing_plant(1.0 / 400.0, 300.0, 5000.0)
    run = plant.fdm.run
    t0 = time.perf_counter()
    for _ in range(JSBSIM_STEPS):
        run()
    return time.perf_counter() - t0


def _python_work() -> float:
    t0 = time.perf_counter()
    acc = 0
    for i in range(PYTHON_LOOPS):
        acc ^= i
    return time.perf_counter() - t0


WORK = {"jsbsim": _jsbsim_work, "python": _python_work}


def _steal_ticks() -> int:
    with open("/proc/stat") as f:
        fields = f.readline().split()
    return int(fields[8]) if len(fields) > 8 else 0


def _run_at_once(kind: str, n: int) -> list[float]:
    """Seconds of work of each of ``n`` processes started together."""
    procs = [subprocess.Popen([sys.executable, __file__, "--child", kind], stdout=subprocess.PIPE,
                              text=True) for _ in range(n)]
    return [float(p.communicate()[0].strip()) for p in procs]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--child", choices=sorted(WORK), help=argparse.SUPPRESS)
    parser.add_argument("--rounds", type=int, default=ROUNDS)
    args = parser.parse_args()
    if args.child:
        print(WORK[args.child]())
        return
    print(f"one process alone against two at once, median of {args.rounds} alternated rounds")
    for kind in WORK:
        alone, together = [], []
        steal0, t0 = _steal_ticks(), time.perf_counter()
        for _ in range(args.rounds):
            alone += _run_at_once(kind, 1)
            together += _run_at_once(kind, 2)
        steal_s = (_steal_ticks() - steal0) / 100.0       # USER_HZ ticks
        a, b = statistics.median(alone), statistics.median(together)
        print(f"  {kind:7s} alone {a:6.3f} s   each of two at once {b:6.3f} s   slowdown {b / a:5.3f}"
              f"   ceiling on 2 workers {2 * a / b:4.2f}x   steal {steal_s:5.1f} s of "
              f"{2 * (time.perf_counter() - t0):5.1f} vCPU-s")


if __name__ == "__main__":
    main()
