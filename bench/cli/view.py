"""``bench view`` (interactive HTML of runs) and ``bench export`` (a log as .mat or .csv)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bench.cli.app import DISK_ERRNOS


class _Formatter(argparse.RawDescriptionHelpFormatter):
    pass


def _error(msg: str) -> int:
    print(f"bench: error: {msg}", file=sys.stderr)
    return 2


def default_view_path(run_dirs) -> Path:
    """``<run>/view.html`` for one run; ``view_<a>_vs_<b>.html`` in the current directory for several."""
    dirs = [Path(d).parent if Path(d).is_file() else Path(d) for d in run_dirs]
    if len(dirs) == 1:
        return dirs[0] / "view.html"
    return Path("view_" + "_vs_".join(d.resolve().name for d in dirs) + ".html")


def _warn_incomparable(runs) -> None:
    """Say on stderr, as ``bench compare`` does, why runs cannot be compared (the page then
    draws no difference trace)."""
    from bench.analysis.compare import check_comparable
    problems = check_comparable(runs) if len(runs) > 1 else []
    if problems:
        print("bench view: warning: these runs cannot be compared, so the page draws no "
              "difference trace:", file=sys.stderr)
        for p in problems:
            print(f"  {p}", file=sys.stderr)


def cmd_view(args) -> int:
    from bench.analysis.compare import load_runs
    from bench.figures.html_view import ViewUnavailable, check_tolerance_pct, write_view
    if args.tolerance_pct is not None:
        try:
            check_tolerance_pct(args.tolerance_pct)
        except ValueError as exc:
            return _error(str(exc))
    try:
        runs = load_runs(args.log_dirs)
    except FileNotFoundError as exc:
        return _error(str(exc))
    _warn_incomparable(runs)
    out = Path(args.out) if args.out else default_view_path(args.log_dirs)
    try:
        write_view(runs, out, tolerance_pct=args.tolerance_pct)
    except ViewUnavailable as exc:
        return _error(str(exc))
    except ValueError as exc:
        return _error(str(exc))
    except OSError as exc:          # a place that cannot hold the file (not a directory, /proc)
        if exc.errno in DISK_ERRNOS:
            raise                   # a full or read-only disk: the machine's, status 1 (bench.cli.app)
        return _error(f"--out {out}: cannot write it ({exc.strerror or exc})")
    print(f"view: {out} ({out.stat().st_size / 1e6:.2f} MB; open it in a browser, works offline)")
    return 0


def cmd_export(args) -> int:
    from bench.errors import ExportError
    from bench.io.export import export_run
    try:
        files = export_run(args.log_dir, args.format, args.out)
    except ExportError as exc:
        return _error(str(exc))
    except OSError as exc:
        if exc.errno in DISK_ERRNOS:
            raise
        return _error(f"--out {args.out or args.log_dir}: cannot write the export ({exc.strerror or exc})")
    for f in files:
        print(f"wrote {f}")
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "view", help="interactive HTML view of one or more runs", formatter_class=_Formatter,
        description="Write a self-contained HTML page (no network needed) to explore run logs: pick "
                    "signals, zoom on a shared time axis, hover values; with several runs a difference "
                    "trace (y of run k minus y of run 1), with the band of the claim that judges "
                    "those runs identical, if one does.",
        epilog="examples:\n  bench view runs/simple_augmented\n"
               "  bench view runs/simple_baseline runs/simple_augmented --out compare.html\n")
    p.add_argument("log_dirs", nargs="+", metavar="LOG_DIR", help="run directory (or its log.parquet)")
    p.add_argument("--out", help="output file (default: LOG_DIR/view.html for one run, "
                                 "./view_<a>_vs_<b>.html for several)")
    p.add_argument("--tolerance-pct", type=float, default=None, metavar="PCT",
                   help="draw a band of this half-width on the difference, %% of run 1's peak "
                        "|y_model| (default: a band only on the pair of runs a nearly_identical "
                        "claim judges, that claim's max_difference_pct)")
    p.set_defaults(func=cmd_view)

    p = sub.add_parser(
        "export", help="export a run's log as MATLAB .mat or CSV", formatter_class=_Formatter,
        description="Export log.parquet as .mat (one variable per column, metadata as JSON text) or "
                    "as .csv (one header line; metadata in a sidecar .meta.json).",
        epilog="examples:\n  bench export runs/simple_augmented --format mat\n"
               "  bench export runs/simple_augmented --format csv --out simple.csv\n")
    p.add_argument("log_dir", metavar="LOG_DIR", help="run directory (or its log.parquet)")
    p.add_argument("--format", required=True, choices=("mat", "csv"), help="output format")
    p.add_argument("--out", help="output file (default: LOG_DIR/log.mat or LOG_DIR/log.csv)")
    p.set_defaults(func=cmd_export)
