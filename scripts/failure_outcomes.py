"""Each shipped failure case, flown by the 600-ft/s baseline and augmented flying wing.

Run: ``python scripts/failure_outcomes.py [--set FILE] [SCENARIO ...]`` (default
``scenarios/failures/failures_600.yaml`` on ``flying_wing_600_baseline`` and
``flying_wing_600_augmented``; about a minute).  Prints, per scenario and case: departed
(and when), the peak tracking error after the failure, the peak over the final window and
whether the run recovers (definitions: :mod:`bench.studies.failure_outcome`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.studies.failure_outcome import RECOVERY_FRACTION, outcome_of  # noqa: E402
from bench.config.failure_sets import load_failure_set  # noqa: E402

DEFAULT_SET = ROOT / "scenarios" / "failures" / "failures_600.yaml"
DEFAULT_SCENARIOS = ("flying_wing_600_baseline", "flying_wing_600_augmented")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", default=DEFAULT_SCENARIOS)
    parser.add_argument("--set", dest="failure_set", default=str(DEFAULT_SET))
    args = parser.parse_args()
    cases = [("no failure", {})] + load_failure_set(args.failure_set)   # the reference first
    print(f"recovers: no departure, and max |y - y_model| over the last manoeuvre exceeds the "
          f"no-failure run's by at most {RECOVERY_FRACTION:g} x the command amplitude")
    print(f"{'scenario':28s} {'case':24s} {'departs':>10s} {'peak err':>9s} {'final err':>9s} "
          f"{'recovers':8s} why it departed")
    for name in args.scenarios:
        reference = 0.0
        for case, overrides in cases:
            o, _ = outcome_of(name, overrides, reference)
            if not overrides:
                reference = o.final_window_peak_error       # the design without failure
            departs = f"{o.departure_time_s:.2f} s" if o.departed else "no"
            final = f"{o.final_window_peak_error:9.3f}" if not o.departed else f"{'-':>9s}"
            recovers = "-" if not overrides else "yes" if o.recovered else "no"
            print(f"{name:28s} {case:24s} {departs:>10s} {o.peak_error:9.3f} {final} "
                  f"{recovers:8s} {o.departure_reason or ''}", flush=True)
    print("errors in deg (alpha - alpha_model)")


if __name__ == "__main__":
    main()
