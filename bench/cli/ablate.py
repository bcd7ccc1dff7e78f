"""``bench ablate``: fly a scenario with each element of the NN law taken away, and say which tracks.

Registered by :mod:`bench.cli.app` through :func:`register`.
"""

from __future__ import annotations

import argparse

EPILOG = """\
examples:
  bench ablate simple_augmented                     the table and the conclusion
  bench ablate flying_wing_600_augmented --json     one JSON object (for scripts)
  bench ablate simple_augmented --out runs/abl      also each variant's log and ablation.{json,csv,md}
  bench ablate simple_augmented --set duration_s=20

Variants: shipped, learning_off (weights frozen), robust_off (nu_r = 0), sign_smoothed
(zeta/||zeta|| with a boundary layer), e_mod_off (lambda1 = lambda2 = 0), nn_off (baseline).
Exit status: 0 the ablation ran (departures of variants are results), 2 bad input
(a scenario that does not validate, or one without an NN), 130 interrupted.
"""


def cmd_ablate(args) -> int:
    from bench.studies.ablation import ablate, format_markdown
    abl = ablate(args.scenario, args.set or (), out_dir=args.out)
    if args.json:
        from bench.io.atomic_files import strict_json
        print(strict_json(abl.as_dict(), indent=2))
        return 0
    over = f" with {', '.join(abl.overrides)}" if abl.overrides else ""
    print(f"Ablation of {abl.scenario}{over} (errors in % of peak y_m)\n")
    print(format_markdown(abl))
    if args.out:
        print(f"table and logs: {args.out}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("ablate", help="which part of the NN law does the tracking",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EPILOG,
                       description="Fly an augmented scenario as shipped and with learning, the "
                                   "robustifying term, the unsmoothed sign term, e-modification and "
                                   "the whole NN taken away in turn; tabulate tracking, control and "
                                   "chatter, and say which element carries the tracking.")
    p.add_argument("scenario", help="augmented scenario file or shipped name (see 'bench list')")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--out", help="write each variant's log and the table here")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scenario key for every variant (repeatable)")
    p.set_defaults(func=cmd_ablate)
