"""``bench sweep``: run a sweep file's cases (locally in parallel, or on Dask) and tabulate them."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

EPILOG = """\
examples:
  bench sweep scenarios/sweeps/simple_gains.yaml                  all cores, runs/sweeps/simple_gains/
  bench sweep simple_gains --workers 1 --out /tmp/gains            serially, in this process
  bench sweep envelope --dask tcp://scheduler:8786 --out runs/env  on a dask.distributed cluster
  bench sweep envelope --dry-run                                   list the cases, run nothing

Started again with the same --out, a sweep skips the cases it finished.
Output: DIR/cases/<key>.json (one per finished case), DIR/results.parquet and .csv
(one row per case), DIR/map.png (with a 'map' in the sweep file), DIR/monte_carlo.json,
.csv and .png (with 'monte_carlo: true': departure probability, percentiles, CDFs). See docs/sweeps.md.
Statuses in the table: ok, departed, no_trim (the flight condition cannot be trimmed), error
(the case raised: see the 'error' column).  One sweep at a time may write a --out.
Exit status: 0 every case gave a result (departures and no-trim points are results), 1 some
case failed (error, or its worker died), 2 bad sweep file, --out, --workers or --dask address,
130 interrupted by Ctrl-C, 143 by SIGTERM (finished cases are kept; workers are stopped).
"""


def _print_cases(loaded) -> None:
    specs = loaded.cases()
    print(f"{loaded.path}: {len(specs)} cases ({', '.join(loaded.scenario_paths)}) over "
          f"{', '.join(loaded.sweep.varied_keys)}")
    for spec in specs:
        params = ", ".join(f"{k}={v}" for k, v in spec.params.items())
        print(f"  {spec.key}  {spec.variant:<12} {params}")


def _print_report(result, stream=None) -> None:
    stream = stream or sys.stdout
    t = result.table
    repeats = (f" ({len(t)} rows: {result.repeats} repeat a point flown at an earlier place)"
               if result.repeats else "")
    print(f"{len(result.ran)} cases run, {len(result.skipped)} already finished{repeats}; "
          f"{result.count('departed')} departed, {result.count('no_trim')} cannot be trimmed, "
          f"{result.failures} failed", file=stream)
    if not len(t):   # interrupted before any case finished: no table written
        return
    for row in t[t["status"].isin(["error", "lost"])].itertuples(index=False):
        print(f"  failed {row.key}: {row.error}", file=stream)
    print(f"table: {result.out_dir / 'results.parquet'} (and .csv)", file=stream)


def cmd_sweep(args) -> int:
    from bench.parallel.workers import SWEEP_CASE_IMPORTS, default_workers, start_server
    workers = args.workers or default_workers()
    if not (args.dry_run or args.dask or workers == 1):
        # The fork server imports what a case needs while this process imports its own and
        # reads the sweep; the workers fork from it when the cases start.  A bad sweep file
        # exits at once (the server goes with this process).
        start_server(SWEEP_CASE_IMPORTS)
    return _sweep(args)


def _sweep(args) -> int:
    from bench.io.outdir import check_out_dir
    from bench.studies.notices import warn_on_stderr
    from bench.studies.sweep import load_sweep, run_sweep
    from bench.studies.sweep.cases import idle_command_notes, inert_key_notes
    loaded = load_sweep(args.sweep)
    for note in idle_command_notes(loaded) + inert_key_notes(loaded):   # once for the file
        warn_on_stderr(note)
    if args.dry_run:
        _print_cases(loaded)
        return 0
    out = Path(args.out) if args.out else Path("runs") / "sweeps" / loaded.name
    check_out_dir(out, replace=False, kind="sweep")
    result = run_sweep(loaded, out, workers=args.workers, dask=args.dask, logs=args.logs,
                       retry_failed=args.retry_failed, progress=not args.no_progress)
    _print_report(result)
    if result.interrupted:                # the status and its line are bench.cli.app's: 130
        kept = (f"the finished cases are kept in {result.out_dir / 'cases'}" if len(result.table)
                else "no case had finished")
        print(f"bench sweep: stopped; {kept}: run the same command again to resume", file=sys.stderr)
        raise KeyboardInterrupt             # 'interrupted' for Ctrl-C, 143 'terminated' for SIGTERM
    if not args.no_plots and len(result.table):
        from bench.figures.sweep_plots import map_problem, write_sweep_figures
        problem = map_problem(result.table, loaded)
        if problem:
            print(f"bench: warning: {problem}", file=sys.stderr)
        for path in write_sweep_figures(result.table, loaded, out):
            print(f"figure: {path}")
    if loaded.sweep.monte_carlo and len(result.table):
        _print_monte_carlo(result.table, out, figure=not args.no_plots)
    return 1 if result.failures else 0


def _print_monte_carlo(table, out: Path, figure: bool) -> None:
    """The statistics of a Monte Carlo sweep (``monte_carlo: true``): written and printed."""
    from bench.io.atomic_files import strict_json
    import pandas as pd
    from bench.studies.sweep.monte_carlo import analyse, format_summary
    stats = analyse(out, table=table, figure=figure)
    print(format_summary(pd.DataFrame(stats["summary"])))
    if stats["paired"]:
        print("paired:", strict_json(stats["paired"]))
    if figure and not stats["figure"]:
        print("no draw was flown (every case is an error, see the table's error column): no figure")
    print(f"statistics: {out / 'monte_carlo.json'} (and .csv{', .png' if stats['figure'] else ''})")


def register(sub) -> None:
    p = sub.add_parser("sweep", help="run a sweep over design space or flight envelope",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EPILOG,
                       description="Run every case of a sweep file (a grid, a list or random samples "
                                   "of scenario keys) as a full scenario run, and write one results table.")
    p.add_argument("sweep", help="sweep file, or a shipped sweep's name (scenarios/sweeps/)")
    p.add_argument("--out", help="output directory (default: runs/sweeps/<sweep name>)")
    p.add_argument("--workers", type=int, help="local worker processes (default: all cores; 1: serial)")
    p.add_argument("--dask", metavar="ADDRESS", help="dask scheduler address, e.g. tcp://host:8786")
    p.add_argument("--logs", action="store_true", help="keep each case's log and figures in DIR/logs/")
    p.add_argument("--retry-failed", action="store_true", help="run again the cases that failed")
    p.add_argument("--dry-run", action="store_true", help="validate and list the cases, run nothing")
    p.add_argument("--no-plots", action="store_true", help="skip map.png and monte_carlo.png")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_sweep)
