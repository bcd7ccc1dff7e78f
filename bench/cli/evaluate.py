"""``bench evaluate``: the scorecard of a baseline and its adaptive variants."""

from __future__ import annotations

import argparse
import sys

EPILOG = """\
examples:
  bench evaluate flying_wing_600_augmented --quick          baseline and NN, a first look
  bench evaluate flying_wing_600_augmented flying_wing_600_mrac flying_wing_600_l1 --out runs/ev
  bench evaluate flying_wing_600_augmented --workers 2 --dask tcp://scheduler:8786

The variants: the first scenario with every adaptive law off (the baseline) and each
scenario's own law; they must share aircraft, controller and command. Per variant: tracking
and control activity of the nominal flight, the time-delay and loop-gain margins of the
nonlinear loop (bisection; the linear prediction for the baseline beside them), each case of
the failure set, Monte Carlo departure probability over --ranges, and the worst case found by
search over the same ranges. Written to OUT: scorecard.md, scorecard.json, scorecard.png,
scorecard.html (html extra), parts/ (each finished job: an interrupted evaluate resumes).
See docs/evaluation.md. Exit status: 0 done, 2 bad input, 130 interrupted.
"""


def cmd_evaluate(args) -> int:
    from pathlib import Path
    from dataclasses import replace
    from bench.errors import ScenarioError
    from bench.report.evaluate import FULL, QUICK, evaluate

    budgets = QUICK if args.quick else FULL
    if args.draws is not None:
        if args.draws < 0:
            raise ScenarioError(f"--draws must be 0 or more, got {args.draws}")
        budgets = replace(budgets, monte_carlo_draws=args.draws)
    if args.search_runs is not None:
        if args.search_runs < 0:
            raise ScenarioError(f"--search-runs must be 0 or more, got {args.search_runs}")
        budgets = replace(budgets, search_runs=args.search_runs)
    dask = None
    if args.dask:
        from bench.studies.sweep.executors import connect_dask
        dask = connect_dask(args.dask)
    out = Path(args.out) if args.out else Path("runs") / "evaluate" / Path(args.scenarios[0]).stem
    say = (lambda line: None) if args.quiet else (lambda line: print(line, file=sys.stderr, flush=True))
    from bench.parallel.workers import default_workers
    try:
        card = evaluate(args.scenarios, out, budgets, overrides=args.set or (),
                        workers=args.workers or default_workers(), dask=dask, ranges=args.ranges,
                        failures=args.failures, requirements=args.requirements,
                        requirement=args.requirement, progress=not args.quiet, say=say)
    except KeyboardInterrupt:             # Ctrl-C or SIGTERM: the finished jobs are kept
        if (out / "parts").is_dir():
            print(f"bench evaluate: stopped; the jobs finished are kept in {out / 'parts'}: run the "
                  f"same command again to go on from them", file=sys.stderr)
        raise
    if args.json:
        from bench.io.atomic_files import strict_json
        print(strict_json(card, indent=1, default=str))
    else:
        from bench.report.scorecard import markdown
        print(markdown(card))
        print("written: " + ", ".join(card["files"]))
    return 0


def register(sub) -> None:
    p = sub.add_parser("evaluate", help="the scorecard of a baseline and its adaptive variants",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EPILOG,
                       description="Judge a baseline and its adaptive variants on one evaluation: "
                                   "tracking, nonlinear margins, failures, Monte Carlo, worst case.")
    p.add_argument("scenarios", nargs="+", metavar="SCENARIO",
                   help="scenario files or shipped names (see 'bench list')")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a key of every scenario, e.g. duration_s=40 (repeatable)")
    p.add_argument("--quick", action="store_true",
                   help="a first look: 20 Monte Carlo draws, 20 search runs, coarse bisections")
    p.add_argument("--out", help="output directory (default runs/evaluate/<first scenario>)")
    p.add_argument("--json", action="store_true", help="print the scorecard as JSON")
    p.add_argument("--ranges", help="sweep file whose random.ranges the Monte Carlo and search draw "
                                    "(default for the flying wing: monte_carlo_600)")
    p.add_argument("--failures", help="failure-set file (default for the flying wing: the shipped set)")
    p.add_argument("--requirements", help="STL requirements file whose robustness each flight "
                                          "reports (default for the flying wing: flight)")
    p.add_argument("--requirement", help="the requirement the worst-case search falsifies "
                                         "(default for the flying wing: elevon_off_stop)")
    p.add_argument("--draws", type=int, help="Monte Carlo draws per variant (0: none)")
    p.add_argument("--search-runs", type=int, help="worst-case search runs per variant (0: none)")
    p.add_argument("--workers", type=int, help="local worker processes (default: the cores)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on a dask.distributed scheduler")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_evaluate)
