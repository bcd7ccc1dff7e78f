"""Throughput of sweeps serially, on 2 local worker processes and on 1 and 2 Dask workers,
against the targets of issue 24.

Run: ``python benchmarks/sweep_throughput.py`` (the first 4 points of the shipped
``monte_carlo_600.yaml`` and of ``envelope.yaml``, both variants: 8 cases each), or
``--limit 20`` for a bigger slice, ``--sweep envelope`` for one sweep, ``--no-dask``.
``--whole-command`` times what a user sees instead: ``bench sweep`` with ``--workers 1`` and
``--workers 2``, each a fresh process, on a copy of the sweep file with the first ``--limit``
draws (``--repeats`` runs of each, alternated).

Per sweep and mode, every case run from an empty output directory:

- *cases/s/core*: cases / (wall time x workers);
- *core-s/case*: wall time x workers / cases (the inverse);
- *overhead*: wall time x workers / summed in-simulation time (``sim_wall_time_s``, the
  flight loop alone); 1.0 would be a sweep that does nothing but fly;
- *speed-up*: this mode's cases per wall second / the single-worker mode's (serial for local
  workers, one Dask worker for Dask);
- *median case s*: the median of the cases' own times in their workers (``case_wall_time_s``),
  what a case costs once its worker is warm.

The serial mode runs in this process, warm (it flew the nominal case first); a local pool's
workers start cold with the sweep (spawn, imports, kernels from numba's cache, the design
point's linearisation in each): in a slice of a few cases per worker that start-up weighs
what it would not in the whole sweep.  Dask workers are warmed on other points of the sweep
before the timing.

Dask runs on real ``dask scheduler`` / ``dask worker`` processes (``tests/dask_processes.py``),
started before the timing (their start-up is printed, not counted).  The nominal case's
fast-path flight time is ``flying_wing_600_augmented`` as shipped (no uncertainty), the best
of 3 flights after a warm-up, in this process.

``--alternate K`` runs the modes in turn on K consecutive chunks of the slice and prints the
speed-up per chunk too: on a machine whose speed drifts over minutes, a whole-file run of one
mode after the other compares two different machines.

Targets: core-s per Monte Carlo case <= 1.5 x that nominal flight; overhead <= 1.2; 2 workers
>= 1.8 x the throughput of 1 (locally and on Dask); the 600-draw (1200-case) Monte Carlo in
<= 3 min on 2 cores (projected from the 2-local-worker throughput of the slice).  The machine
this runs on may be shared: the load average is printed with the results.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from bench.studies.sweep import LoadedSweep, load_sweep, run_sweep  # noqa: E402

#: The issue's targets.
CORE_S_PER_MC_CASE_VS_NOMINAL = 1.5
OVERHEAD_RATIO = 1.2
TWO_WORKER_SPEEDUP = 1.8
MC_600_WALL_S_ON_2_CORES = 180.0


def _limited(loaded: LoadedSweep, limit: int | None, skip: int = 0) -> LoadedSweep:
    """The sweep with only ``limit`` parameter points (all variants of each), after the first
    ``skip`` points."""
    if not limit:
        return loaded

    class Limited(LoadedSweep):
        def iter_cases(self, log_root=None):
            per_point = len(self.scenario_paths)
            lo, hi = skip * per_point, (skip + limit) * per_point
            for i, spec in enumerate(super().iter_cases(log_root)):
                if i >= hi:
                    return
                if i >= lo:
                    yield spec

    return Limited(loaded.path, loaded.sweep, loaded.scenario_paths)


def measure(loaded: LoadedSweep, label: str, workers: int, **kwargs) -> dict:
    """Run the whole (sliced) sweep into a fresh directory; throughput and overhead."""
    return _row(label, workers, [_timed_run(loaded, workers, **kwargs)])


def _timed_run(loaded: LoadedSweep, workers: int, **kwargs) -> tuple:
    """(wall s, the sweep's table, failures) of one run into a fresh directory."""
    with tempfile.TemporaryDirectory(prefix="sweep-bench-") as out:
        t0 = time.perf_counter()
        result = run_sweep(loaded, out, workers=workers, progress=False, **kwargs)
        return time.perf_counter() - t0, result.table, result.failures


def _row(label: str, workers: int, runs: list[tuple]) -> dict:
    """One mode's line from its runs (several when the modes alternated on chunks)."""
    import pandas as pd
    wall_s = sum(r[0] for r in runs)
    t = pd.concat([r[1] for r in runs], ignore_index=True)
    n = len(t)
    sim_s = float(t["sim_wall_time_s"].fillna(0).sum())
    return {"mode": label, "workers": workers, "cases": n, "failed": sum(r[2] for r in runs),
            "wall_s": wall_s, "cases_per_s_core": n / (wall_s * workers),
            "core_s_per_case": wall_s * workers / n, "sim_s_per_case": sim_s / n,
            "overhead": wall_s * workers / sim_s if sim_s else float("nan"),
            "median_case_s": float(t["case_wall_time_s"].median()),
            "chunk_rates": [len(r[1]) / r[0] for r in runs]}


def alternated(full: LoadedSweep, limit: int, chunks: int, modes: list[tuple]) -> list[dict]:
    """The modes run in turn on each of ``chunks`` consecutive parts of the slice (chunk 1 in
    every mode, then chunk 2 ...), so that a drift of the machine's speed over the minutes
    the whole takes falls on every mode alike.  ``modes``: ``(label, workers, run kwargs)``.
    Each chunk is a run of its own: a local pool's start-up counts once per chunk."""
    points = limit or len(full.cases()) // len(full.scenario_paths)
    bounds = [round(points * i / chunks) for i in range(chunks + 1)]
    runs: dict[str, list] = {label: [] for label, _, _ in modes}
    for lo, hi in zip(bounds, bounds[1:]):
        for label, workers, kwargs in modes:
            runs[label].append(_timed_run(_limited(full, hi - lo, skip=lo), workers, **kwargs))
    return [_row(label, workers, runs[label]) for label, workers, _ in modes]


def nominal_flight_s() -> float:
    """The shipped 600-ft/s augmented case's in-loop flight time (s), best of 3 after a warm-up."""
    from bench.flight.experiment import run_scenario
    run_scenario("flying_wing_600_augmented", plots=False)
    return min(run_scenario("flying_wing_600_augmented", plots=False).result.wall_time_s for _ in range(3))


def _print(name: str, rows: list[dict]) -> None:
    print(f"\n{name}")
    print(f"{'mode':<22}{'cases':>6}{'fail':>5}{'wall s':>9}{'cases/s/core':>14}{'core-s/case':>13}"
          f"{'sim s/case':>12}{'overhead':>10}{'speed-up':>10}{'median case s':>15}")
    for r in rows:
        print(f"{r['mode']:<22}{r['cases']:>6}{r['failed']:>5}{r['wall_s']:>9.2f}{r['cases_per_s_core']:>14.3f}"
              f"{r['core_s_per_case']:>13.3f}{r['sim_s_per_case']:>12.3f}{r['overhead']:>10.2f}"
              f"{r.get('speedup', float('nan')):>10.2f}{r['median_case_s']:>15.3f}")
    for r in rows:
        if "chunk_speedups" in r:
            print(f"  {r['mode']}: speed-up per chunk " + ", ".join(f"{x:.2f}" for x in r["chunk_speedups"]))


def _speedups(rows: list[dict]) -> None:
    by = {r["mode"]: r for r in rows}
    for mode, ref in (("2 local workers", "serial"), ("2 dask workers", "1 dask worker")):
        if mode in by and ref in by:
            by[mode]["speedup"] = ((by[mode]["cases"] / by[mode]["wall_s"])
                                   / (by[ref]["cases"] / by[ref]["wall_s"]))
            if len(by[mode]["chunk_rates"]) > 1:
                by[mode]["chunk_speedups"] = [a / b for a, b in zip(by[mode]["chunk_rates"],
                                                                    by[ref]["chunk_rates"])]


def _verdicts(name: str, rows: list[dict], nominal_s: float, full_cases: int) -> None:
    def mark(ok: bool) -> str:
        return "meets" if ok else "MISSES"
    print(f"targets, {name}:")
    for r in rows:
        print(f"  {r['mode']:<18} overhead {r['overhead']:.2f} ({mark(r['overhead'] <= OVERHEAD_RATIO)} "
              f"<= {OVERHEAD_RATIO})" + (f"; speed-up {r['speedup']:.2f} ({mark(r['speedup'] >= TWO_WORKER_SPEEDUP)}"
                                         f" >= {TWO_WORKER_SPEEDUP})" if "speedup" in r else ""))
    if "monte_carlo" in name:
        best = min(r["core_s_per_case"] for r in rows)
        print(f"  core-s per case (best mode) {best:.3f} = {best / nominal_s:.2f} x the nominal flight "
              f"{nominal_s:.3f} s ({mark(best <= CORE_S_PER_MC_CASE_VS_NOMINAL * nominal_s)} <= "
              f"{CORE_S_PER_MC_CASE_VS_NOMINAL})")
        local2 = next((r for r in rows if r["mode"] == "2 local workers"), None)
        if local2 is not None:
            projected = full_cases * local2["wall_s"] / local2["cases"]
            steady = full_cases * local2["median_case_s"] / local2["workers"]
            print(f"  the whole sweep ({full_cases} cases) on 2 local workers: {projected / 60:.1f} min "
                  f"projected from the slice's wall time, {steady / 60:.1f} min from its median case "
                  f"({mark(projected <= MC_600_WALL_S_ON_2_CORES)} / {mark(steady <= MC_600_WALL_S_ON_2_CORES)}"
                  f" <= {MC_600_WALL_S_ON_2_CORES / 60:.0f} min)")


def _sliced_file(name: str, limit: int, folder: Path) -> Path:
    """A copy of the sweep file with only its first ``limit`` random draws (the same draws:
    the generator's sequence does not depend on the number of samples), beside which the base
    scenarios still resolve as shipped names.  A grid or list sweep is copied whole."""
    import yaml
    from bench.studies.sweep.cases import resolve_sweep_path
    path = resolve_sweep_path(name)
    data = yaml.safe_load(path.read_text())
    if limit and "random" in data:
        data["random"]["samples"] = min(limit, data["random"]["samples"])
    out = folder / path.name
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def whole_command(name: str, limit: int, workers: int, repeats: int) -> None:
    """Wall time of ``bench sweep FILE --workers 1`` against ``--workers N``, each a fresh
    process (imports, the pool's start-up, the statistics and figures included), alternated
    ``repeats`` times; the bench is this tree's (``ROOT``), as are its workers'."""
    import subprocess
    runner = ("import sys; sys.path.insert(0, sys.argv.pop(1)); from bench.cli import console_main; "
              "sys.exit(console_main())")
    with tempfile.TemporaryDirectory(prefix="sweep-whole-") as tmp:
        sweep_file = _sliced_file(name, limit, Path(tmp))
        walls: dict[int, list[float]] = {1: [], workers: []}
        for r in range(repeats):
            for n in (1, workers):
                out = Path(tmp) / f"out-{n}-{r}"
                load = os.getloadavg()[0]
                t0 = time.perf_counter()
                proc = subprocess.run([sys.executable, "-c", runner, str(ROOT), "sweep", str(sweep_file),
                                       "--workers", str(n), "--out", str(out), "--no-progress"],
                                      capture_output=True, text=True)
                wall = time.perf_counter() - t0
                if proc.returncode != 0:
                    print(proc.stderr[-2000:])
                    raise SystemExit(f"bench sweep --workers {n} exited {proc.returncode}")
                walls[n].append(wall)
                print(f"  bench sweep {sweep_file.name} ({limit or 'all'} draws) --workers {n}: "
                      f"{wall:.2f} s wall (load average {load:.2f} at its start)")
    best1, bestn = min(walls[1]), min(walls[workers])
    print(f"whole command, best of {repeats}: --workers 1 {best1:.2f} s, --workers {workers} {bestn:.2f} s: "
          f"speed-up {best1 / bestn:.2f} ({'meets' if best1 / bestn >= TWO_WORKER_SPEEDUP else 'MISSES'} "
          f">= {TWO_WORKER_SPEEDUP})")


def alternated_dask(full: LoadedSweep, limit: int, chunks: int, workers: int) -> list[dict]:
    """:func:`alternated` on a 1-worker and a ``workers``-worker Dask cluster, both up (and
    warmed on other points of the sweep) for the whole measurement."""
    from contextlib import ExitStack
    from dask_processes import DaskProcesses
    with ExitStack() as stack:
        modes = []
        for n in (1, workers):
            tmp = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="dask-bench-")))
            cluster = stack.enter_context(DaskProcesses(n, tmp))
            run_sweep(_limited(full, n, skip=limit), tmp / "warm-up", dask=cluster.address, progress=False)
            modes.append((f"{n} dask worker" + ("s" if n > 1 else ""), n, {"dask": cluster.address}))
        return alternated(full, limit, chunks, modes)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sweep", action="append", help="a sweep file or shipped name (repeatable; "
                        "default: monte_carlo_600 and envelope)")
    parser.add_argument("--limit", type=int, default=4, help="first N parameter points of each sweep "
                        "(0: all)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-dask", action="store_true")
    parser.add_argument("--whole-command", action="store_true", help="instead: the wall time of "
                        "`bench sweep` with --workers 1 and with --workers N, each a fresh process, "
                        "on the first --limit draws")
    parser.add_argument("--repeats", type=int, default=2, help="with --whole-command: runs of each")
    parser.add_argument("--alternate", type=int, default=1, metavar="K",
                        help="run the modes in turn on K consecutive chunks of the slice (serial "
                             "and local workers; 1 and 2 Dask workers), so that the machine's "
                             "drift falls on every mode alike")
    args = parser.parse_args(argv)
    names = args.sweep or ["monte_carlo_600", "envelope"]
    print(f"{os.cpu_count()} cores; load average before: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if args.whole_command:
        for name in names:
            whole_command(name, args.limit, args.workers, args.repeats)
        print(f"load average after: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
        return 0
    nominal_s = nominal_flight_s()
    print(f"nominal flying_wing_600_augmented fast-path flight: {nominal_s:.3f} s")
    for name in names:
        full = load_sweep(name)
        loaded = _limited(full, args.limit)
        local = [("serial", 1, {}), (f"{args.workers} local workers", args.workers, {})]
        if args.alternate > 1:
            # the fork server's start-up (once per command, started early by bench sweep) out of chunk 1
            with tempfile.TemporaryDirectory(prefix="sweep-warm-") as tmp:
                run_sweep(_limited(full, args.workers, skip=args.limit), tmp, workers=args.workers,
                          progress=False)
            rows = alternated(full, args.limit, args.alternate, local)
        else:
            rows = [measure(loaded, label, n, **kw) for label, n, kw in local]
        if not args.no_dask and args.alternate > 1:
            rows += alternated_dask(full, args.limit, args.alternate, args.workers)
        elif not args.no_dask:
            from dask_processes import DaskProcesses
            for n in (1, args.workers):
                with tempfile.TemporaryDirectory(prefix="dask-bench-") as tmp:
                    t0 = time.perf_counter()
                    with DaskProcesses(n, Path(tmp)) as cluster:
                        started = time.perf_counter() - t0
                        # warm the workers (imports, kernels, the design point's linearisation)
                        # on other points of the sweep, as a long sweep's later cases find them
                        run_sweep(_limited(full, n, skip=args.limit), Path(tmp) / "warm-up",
                                  dask=cluster.address, progress=False)
                        label = f"{n} dask worker" + ("s" if n > 1 else "")
                        rows.append(measure(loaded, label, n, dask=cluster.address))
                        rows[-1]["startup_s"] = started
        _speedups(rows)
        _print(f"{full.path.name}: {rows[0]['cases']} of {len(full.cases())} cases", rows)
        for r in rows:
            if "startup_s" in r:
                print(f"  ({r['mode']}: cluster start-up {r['startup_s']:.1f} s, not counted)")
        _verdicts(full.path.name, rows, nominal_s, len(full.cases()))
    print(f"load average after: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
