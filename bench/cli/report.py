"""``bench compare`` and ``bench reproduce``: the user's comparison and the paper in one command.

Handlers return an exit status: 0 done (for ``reproduce``, a claim that does
not hold is a result, not an error), 1 a worker process of ``reproduce`` died,
2 bad input (logs that cannot be compared, an unknown case, a bad ``--set``, an
``--out`` that cannot be written), 130 interrupted (143 SIGTERM).  Both write their ``--out`` whole or
not at all (:mod:`bench.io.outdir`).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

COMPARE_EPILOG = """\
examples:
  bench compare runs/simple_baseline runs/simple_augmented
  bench compare reproduce/flying_wing_600_baseline reproduce/flying_wing_600_augmented --out runs/cmp600
  bench compare runs/a runs/b --force        compare even if commands or durations differ

writes metrics.csv, metrics.md and overlay_{response,controls,nn,errors}.png into --out
(default: runs/compare), replacing it whole.  Exit status 2 when a log is missing, corrupt or
unfinished (no summary.json), or the logs cannot be compared (without --force).
"""

REPRODUCE_EPILOG = """\
examples:
  bench reproduce                              every paper case -> reproduce/report.md
  bench reproduce --out /tmp/paper
  bench reproduce --cases simple --set duration_s=5 --out /tmp/quick   a quick, shortened look

the cases, figures and claims are listed in data/paper_claims.yaml.  Exit status 0 when the
reproduction ran, whatever the verdicts; 1 when a worker process died (killed); 2 for bad
input; 130 when interrupted.
"""


class _Formatter(argparse.RawDescriptionHelpFormatter):
    pass


def _refuse_out_among_inputs(out: Path, inputs, what: str) -> None:
    """Refuse an ``--out`` that is part of an input run (:func:`bench.io.log.part_of_run`, as
    ``bench export`` and ``bench view`` refuse theirs)."""
    from bench.errors import OutputDirError
    from bench.io.log import part_of_run
    for given in inputs:
        if part_of_run(out, given) is not None:
            raise OutputDirError(f"--out {out}: would replace {what} {given}; choose another --out")


def cmd_compare(args) -> int:
    from bench.analysis.compare import (check_comparable, format_text, load_runs, metrics_table,
                                        mixed_quantities, units_note, write_table)
    from bench.io.outdir import check_out_dir, publish_dir

    out = Path(args.out) if args.out else Path("runs") / "compare"
    _refuse_out_among_inputs(out, args.logs, "the run")
    check_out_dir(out, kind="comparison")
    runs = load_runs(args.logs)   # LogError (exit 2) names the file given
    problems = check_comparable(runs)
    if problems and not args.force:
        print("bench compare: error: these logs cannot be compared:", file=sys.stderr)
        for p in problems:
            print(f"  {p}", file=sys.stderr)
        print("  (use --force to compare anyway)", file=sys.stderr)
        return 2
    for p in problems:
        print(f"warning (--force): {p}", file=sys.stderr)
    for symbol, what in mixed_quantities(runs).items():
        print(f"bench compare: warning: the table's [{symbol}] columns mix quantities: {what}",
              file=sys.stderr)
    table = metrics_table(runs)
    print(format_text(table))
    print(units_note(runs))
    with publish_dir(out, kind="comparison") as pub:
        csv_path, md_path = write_table(table, pub.path, note=units_note(runs))
        written = [csv_path, md_path]
        if not args.no_plots:
            from bench.figures.compare_plots import overlay_gaps, write_overlay_figures
            for gap in overlay_gaps(runs):
                print(f"warning (--force): {gap}", file=sys.stderr)
            from bench.figures.plots import write_view_beside
            written += write_overlay_figures(runs, pub.path)
            view = write_view_beside(runs, pub.path)
            written += [view] if view is not None else []
    print(f"wrote {len(written)} files to {out}/: " + ", ".join(p.name for p in written))
    return 0


def cmd_reproduce(args) -> int:
    t0 = time.perf_counter()
    from bench.parallel.workers import REPORT_JOB_IMPORTS, default_workers, start_server
    workers = args.workers or default_workers()
    if workers > 1:     # the fork server imports what the jobs need while this process imports its own
        start_server(REPORT_JOB_IMPORTS)
    from bench.io.outdir import check_out_dir
    from bench.report import load_paper, reproduce, select_cases
    try:
        select_cases(load_paper(), args.cases)   # documented: ValueError for an unknown selector
    except ValueError as exc:
        print(f"bench reproduce: error: {exc}", file=sys.stderr)
        return 2
    check_out_dir(args.out, kind="reproduce")
    rep = reproduce(args.out, overrides=args.set or (), cases=args.cases,
                    progress=lambda line: print(line, flush=True), workers=workers,
                    all_figures=args.all_figures)
    print("\nclaims:")
    width = max((len(c.claim["id"]) for c in rep.claims), default=0)
    for c in rep.claims:
        print(f"  {c.claim['id']:<{width}}  {c.verdict:<14} {c.measured}")
    t = rep.timings_s
    print(f"\ntime: {time.perf_counter() - t0:.1f} s wall; work summed over the workers: simulation "
          f"{t['simulation']:.1f} s, setup+metrics+log I/O {t['setup_metrics_io']:.1f} s, figures "
          f"{t['plots']:.1f} s, comparisons {t['comparisons']:.1f} s, ablations {t['ablation']:.1f} s; "
          f"report {t['report']:.1f} s")
    print(f"report: {rep.report_path}" + (f" (and {rep.html_path.name})" if rep.html_path else ""))
    if rep.html_path is None:
        print("note: report.html not written: it needs the optional 'markdown' package "
              "(pip install 'nn-augmentation-bench[html]')", file=sys.stderr)
    return 0


def register(sub) -> None:
    p = sub.add_parser("compare", help="compare run logs: metrics table and overlay figures",
                       formatter_class=_Formatter, epilog=COMPARE_EPILOG,
                       description="Compare runs flown with the same command on the same time grid: "
                                   "a metrics table (terminal, CSV, Markdown) and overlay figures.")
    p.add_argument("logs", nargs="+", metavar="LOG_DIR", help="run directories (holding log.parquet)")
    p.add_argument("--out", help="output directory (default: runs/compare)")
    p.add_argument("--force", action="store_true",
                   help="compare even when commands, durations or time grids differ")
    p.add_argument("--no-plots", action="store_true", help="skip the overlay figures")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("reproduce", help="run every paper case and write report.md",
                       formatter_class=_Formatter, epilog=REPRODUCE_EPILOG,
                       description="Reproduce the paper: run its cases (simple example, flying wing), "
                                   "compare each baseline/augmented pair, judge the paper's claims and "
                                   "write report.md with every figure.")
    p.add_argument("--out", default="reproduce", help="output directory (default: reproduce)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="local processes to run the cases in (default: the cores available; "
                        "1: everything in this process)")
    p.add_argument("--cases", nargs="+", metavar="CASE",
                   help="run only these cases or groups (simple, flight), e.g. for a quick look")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a key in every case, e.g. duration_s=5 (repeatable)")
    p.add_argument("--all-figures", action="store_true",
                   help="draw every figure of every case, not only those the report shows "
                        "(each case's interactive view.html holds every signal either way)")
    p.set_defaults(func=cmd_reproduce)
