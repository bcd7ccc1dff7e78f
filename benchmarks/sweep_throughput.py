"""Throughput of a sweep serially, on 2 local worker processes and on a 2-worker Dask LocalCluster.

Run: ``python benchmarks/sweep_throughput.py`` (the simple example, 12 cases of 5 s), or
``python benchmarks/sweep_throughput.py --sweep scenarios/sweeps/envelope.yaml --limit 8``.

Prints, per mode: cases per minute, and the per-case overhead beyond the simulation:

- *in case*: case wall time minus in-simulation time (loading and validating the
  scenario, assembling plant and controller, trimming, metrics), measured in the worker;
- *dispatch*: the sweep's wall time x workers / cases minus the mean case wall time
  (pool or cluster start-up in the workers, pickling, scheduling, writing case files).

The Dask cluster's own start-up is timed separately and not counted in its throughput.
Every mode starts from an empty output directory, so every case runs.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.sweep import LoadedSweep, load_sweep, run_sweep  # noqa: E402

SIMPLE_SWEEP = """\
description: benchmark sweep, simple example
base: {baseline: simple_baseline, augmented: simple_augmented}
set: {duration_s: %(duration)s}
grid: {nn.gamma1: [10, 100, 1000], nn.k_z: [1, 10]}
"""


def _limited(loaded: LoadedSweep, limit: int | None) -> LoadedSweep:
    """The sweep with only its first ``limit`` parameter points (all variants of each)."""
    if not limit:
        return loaded

    class Limited(LoadedSweep):
        def cases(self, log_root=None):
            return super().cases(log_root)[: limit * len(self.scenario_paths)]

    return Limited(loaded.path, loaded.sweep, loaded.scenario_paths)


def measure(loaded: LoadedSweep, label: str, workers: int, **kwargs) -> dict:
    """Run the whole sweep into a fresh directory; throughput and overheads."""
    with tempfile.TemporaryDirectory(prefix="sweep-bench-") as out:
        t0 = time.perf_counter()
        result = run_sweep(loaded, out, workers=workers, progress=False, **kwargs)
        wall_s = time.perf_counter() - t0
    t = result.table
    n = len(t)
    case_s = t["case_wall_time_s"].mean()
    sim_s = t["sim_wall_time_s"].fillna(0).mean()
    return {"mode": label, "cases": n, "failed": int((t.status == "error").sum()), "wall_s": wall_s,
            "cases_per_min": 60.0 * n / wall_s, "sim_s": sim_s, "in_case_s": case_s - sim_s,
            "dispatch_s": wall_s * workers / n - case_s}


def _print(rows: list[dict]) -> None:
    print(f"{'mode':<24}{'cases':>6}{'wall s':>9}{'cases/min':>11}{'sim s/case':>12}"
          f"{'in-case ovh s':>15}{'dispatch ovh s':>16}")
    for r in rows:
        print(f"{r['mode']:<24}{r['cases']:>6}{r['wall_s']:>9.2f}{r['cases_per_min']:>11.1f}"
              f"{r['sim_s']:>12.3f}{r['in_case_s']:>15.3f}{r['dispatch_s']:>16.3f}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sweep", help="a sweep file (default: a 12-case simple-example sweep)")
    parser.add_argument("--duration-s", type=float, default=5.0, help="run length of the default sweep")
    parser.add_argument("--limit", type=int, help="only the first N parameter points of --sweep")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-dask", action="store_true")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        if args.sweep:
            loaded = load_sweep(args.sweep)
        else:
            path = Path(tmp) / "simple_bench.yaml"
            path.write_text(SIMPLE_SWEEP % {"duration": args.duration_s})
            loaded = load_sweep(path)
        loaded = _limited(loaded, args.limit)
        print(f"sweep: {loaded.path.name}, {len(loaded.cases())} cases; {args.workers} workers")
        rows = [measure(loaded, "serial (in-process)", 1),
                measure(loaded, f"{args.workers} local processes", args.workers)]
        if not args.no_dask:
            from dask.distributed import LocalCluster
            t0 = time.perf_counter()
            with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                              dashboard_address=None) as cluster:
                print(f"dask LocalCluster start-up: {time.perf_counter() - t0:.2f} s (not counted)")
                rows.append(measure(loaded, f"dask, {args.workers} workers", args.workers,
                                    dask=cluster.scheduler_address))
        _print(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
