"""``bench delay-margin``: the time-delay margin of a scenario, baseline and augmented, by bisection."""

from __future__ import annotations

import argparse
import sys

from bench.cli.results import add_result_options, check_result_out, emit_result
from bench.studies.delay_margin import MAX_DELAY_S, TOLERANCE_S, TRACKING_BOUND_PCT

EPILOG = f"""\
examples:
  bench delay-margin flying_wing_600_augmented                 both variants, text report
  bench delay-margin flying_wing_300_baseline --json           the result as JSON on stdout
  bench delay-margin flying_wing_600_augmented --set nn.gamma1=3 --set nn.gamma2=3 --out runs/dm

The margin is the largest transport delay (uncertainty.transport_delay_s, beyond the scenario's
own) that flies the whole scenario without departing and with peak |y - y_model| <=
{TRACKING_BOUND_PCT:g} % of peak |y_model|, for the scenario with no adaptive law (baseline) and with its own law (augmented; the
NN for a scenario that enables none). Bisection to --tolerance-s
({1e3 * TOLERANCE_S:g} ms): a scenario with a coarser dt_s is flown at dt_s = tolerance unless
--native-dt (then the bracket is in its own steps). Beside it: the linear prediction for the
baseline (python-control, loop broken at the plant input). See bench/studies/delay_margin.py.
Output with --out: DIR/delay_margin.json. Exit status: 0 done, 2 bad input, 130 interrupted.
"""


def cmd_delay_margin(args) -> int:
    from bench.studies.delay_margin import delay_margins, format_report

    def progress(variant, trial):
        if not args.quiet:
            verdict = "flies" if trial.passed else ("departs" if trial.departed else "beyond bound")
            print(f"  {variant:<10} delay {1e3 * trial.delay_s:7.1f} ms: {verdict} "
                  f"(peak error {trial.peak_tracking_error_pct:.1f} %)", file=sys.stderr, flush=True)

    check_result_out(args.out)      # before anything flies
    result = delay_margins(args.scenario, args.set or (), tolerance_s=args.tolerance_s,
                           native_dt=args.native_dt, max_delay_s=args.max_delay_s,
                           bound_pct=args.bound_pct, on_trial=progress)
    return emit_result(args, result, "delay_margin.json", format_report)


def register(sub) -> None:
    p = sub.add_parser("delay-margin", help="time-delay margin of a scenario (baseline and augmented)",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EPILOG,
                       description="Find, by bisection on a transport delay in the control path, the "
                                   "largest delay the scenario's closed loop flies, without "
                                   "and with its adaptive law.")
    p.add_argument("scenario", help="scenario file or shipped scenario name (see 'bench list')")
    add_result_options(p, "delay_margin.json")
    p.add_argument("--tolerance-s", type=float, default=TOLERANCE_S, help="bisection resolution, s")
    p.add_argument("--native-dt", action="store_true",
                   help="bisect in the scenario's own steps even if coarser than the tolerance")
    p.add_argument("--max-delay-s", type=float, default=MAX_DELAY_S, help="largest delay tried, s")
    p.add_argument("--bound-pct", type=float, default=TRACKING_BOUND_PCT,
                   help="tracking bound: peak |y - y_model| in %% of peak |y_model|")
    p.add_argument("--quiet", action="store_true", help="no per-run progress on stderr")
    p.set_defaults(func=cmd_delay_margin)
