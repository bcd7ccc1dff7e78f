"""``bench gain-margin``: the loop-gain margin of a scenario, baseline and augmented, by bisection."""

from __future__ import annotations

import argparse
import sys

from bench.cli.results import add_result_options, check_result_out, emit_result
from bench.studies.delay_margin import TRACKING_BOUND_PCT
from bench.studies.gain_margin import LIMIT_CYCLE_FACTOR, MAX_GAIN_DB, TOLERANCE_DB

EPILOG = f"""\
examples:
  bench gain-margin flying_wing_600_augmented                  both variants, both directions
  bench gain-margin flying_wing_300_baseline --json            the result as JSON on stdout
  bench gain-margin flying_wing_600_mrac --tolerance-db 1 --out runs/gm

The margin is the range of a gain at the plant input (times the scenario's own
uncertainty.input_gain) over which the scenario flies without departing, with peak
|y - y_model| <= {TRACKING_BOUND_PCT:g} % of peak |y_model| and without a limit cycle (the plant input reversing more than {LIMIT_CYCLE_FACTOR:g}x as
often as at unity gain), for the scenario with no adaptive law (baseline) and with its own law
(augmented). Bisection on a --tolerance-db grid up to --max-gain-db each way. Beside it: the
linear gain margins of the baseline (python-control, loop broken at the plant input).
See bench/studies/gain_margin.py. Output with --out: DIR/gain_margin.json.
Exit status: 0 done, 2 bad input, 130 interrupted.
"""


def cmd_gain_margin(args) -> int:
    from bench.studies.gain_margin import format_report, gain_margins

    def progress(variant, trial):
        if not args.quiet:
            verdict = ("flies" if trial.passed else "departs" if trial.departed
                       else "limit cycle" if trial.limit_cycle else "beyond bound")
            print(f"  {variant:<10} gain {trial.gain_db:+7.2f} dB: {verdict} "
                  f"(peak error {trial.peak_tracking_error_pct:.1f} %)", file=sys.stderr, flush=True)

    check_result_out(args.out)      # before anything flies
    result = gain_margins(args.scenario, args.set or (), tolerance_db=args.tolerance_db,
                          max_gain_db=args.max_gain_db, bound_pct=args.bound_pct,
                          directions=args.direction or ("up", "down"), on_trial=progress)
    return emit_result(args, result, "gain_margin.json", format_report)


def register(sub) -> None:
    p = sub.add_parser("gain-margin", help="loop-gain margin of a scenario (baseline and augmented)",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EPILOG,
                       description="Find, by bisection on a gain at the plant input, the range of "
                                   "gain over which the scenario's closed loop flies, without and "
                                   "with its adaptive law.")
    p.add_argument("scenario", help="scenario file or shipped scenario name (see 'bench list')")
    add_result_options(p, "gain_margin.json")
    p.add_argument("--tolerance-db", type=float, default=TOLERANCE_DB, help="bisection resolution, dB")
    p.add_argument("--max-gain-db", type=float, default=MAX_GAIN_DB,
                   help="largest gain change tried each way, dB")
    p.add_argument("--direction", action="append", choices=("up", "down"),
                   help="only this direction (repeatable; default both)")
    p.add_argument("--bound-pct", type=float, default=TRACKING_BOUND_PCT,
                   help="tracking bound: peak |y - y_model| in %% of peak |y_model|")
    p.add_argument("--quiet", action="store_true", help="no per-run progress on stderr")
    p.set_defaults(func=cmd_gain_margin)
