"""``bench search``: the worst case of a requirement over a Monte Carlo file's uncertainty ranges."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

EPILOG = """\
examples:
  bench search monte_carlo_600 --requirement alpha_band
  bench search monte_carlo_600 --requirement q_limit --variant baseline --budget 100 --seed 3
  bench search monte_carlo_600 --requirement alpha_band --set duration_s=10 --out /tmp/wc

CMA-ES (the cma package) over the sweep's random.ranges, each case a full scenario run,
minimising the requirement's STL robustness (bench/analysis/requirements.py); it stops at the first
violation or after --budget runs. Output: DIR/worst_case.yaml (fly it again with
`bench run DIR/worst_case.yaml`) and DIR/search.json (every run, its values and robustness).
Progress on stderr. The same --seed gives the same search.
Exit status: 0 no violating case within the budget, 1 a violating case was found (the design
fails its requirement, as `bench run` exits 1 on a departure), 2 bad input (sweep file,
variant, requirement, --budget, --seed, --set, --out), 130 Ctrl-C, 143 SIGTERM.
"""


def _progress(budget: int):
    def report(run, best):
        value = "not flown" if run.robustness is None else f"{run.robustness:.4g}"
        verdict = "" if run.robustness is None else ", violates" if run.robustness < 0 else ", meets"
        flew = {"ok": "flew", "departed": "departed", "not_flown": "not flown"}.get(run.status, run.status)
        print(f"run {run.index + 1}/{budget}: robustness {value} ({flew}{verdict}); best "
              f"{best.robustness if best.robustness is None else format(best.robustness, '.4g')}",
              file=sys.stderr, flush=True)
    return report


def default_out(sweep: str, requirement: str, variant: str, seed: int) -> Path:
    """``runs/search/<sweep>_<requirement>_<variant>_seed<seed>``: one directory per search a
    user tells apart (a search of another variant or seed never replaces this one's case)."""
    return Path("runs") / "search" / f"{Path(sweep).stem}_{requirement}_{variant}_seed{seed}"


def cmd_search(args) -> int:
    from bench.io.atomic_files import remove_stale_temporaries, write_json
    from bench.errors import ScenarioError
    from bench.io.outdir import DirLock, check_out_dir
    from bench.config.scenario import parse_override
    from bench.studies.worst_case import CASE_FILE, search_worst_case, write_case_scenario
    if args.budget < 1:
        raise ScenarioError(f"--budget {args.budget}: expected a number of runs >= 1")
    if args.seed < 0:
        raise ScenarioError(f"--seed {args.seed}: expected an integer >= 0")
    extra = {".".join(keys): value for keys, value in map(parse_override, args.set or ())}
    out = Path(args.out) if args.out else default_out(args.sweep, args.requirement, args.variant, args.seed)
    check_out_dir(out, replace=False, kind="search")
    with DirLock(out):       # a second search into this --out is refused while this one runs
        result = search_worst_case(args.sweep, args.variant, args.requirement, args.budget, args.seed,
                                   requirements_file=args.requirements, extra=extra,
                                   progress=_progress(args.budget))
        out.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries([out])     # what a search killed mid-write left
        # search.json last, the previous one removed first: a pair cut short has none, never
        # the previous history beside this search's case
        (out / "search.json").unlink(missing_ok=True)
        case = write_case_scenario(result, out / CASE_FILE)
        write_json(out / "search.json", result.as_dict())
    verdict = "VIOLATED" if result.violated else "not violated"
    print(f"{result.requirement.name}: {verdict} after {result.runs_used} of {result.budget} runs; "
          f"lowest robustness {result.robustness:.6g}")
    for key, value in result.params.items():
        print(f"  {key} = {value}")
    print(f"case: {case} (bench run {case})")
    print(f"history: {out / 'search.json'}")
    return 1 if result.violated else 0


def register(sub) -> None:
    p = sub.add_parser("search", help="worst case of a requirement over a Monte Carlo file's ranges",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EPILOG,
                       description="Search a Monte Carlo file's uncertainty ranges for the case that "
                                   "minimises an STL requirement's robustness, and write it as a "
                                   "scenario file.")
    p.add_argument("sweep", help="Monte Carlo sweep file, or a shipped sweep's name (scenarios/sweeps/)")
    p.add_argument("--requirement", required=True, help="requirement name in --requirements")
    p.add_argument("--requirements", default="flight",
                   help="requirements file, or a shipped one's name (default: flight)")
    p.add_argument("--variant", default="augmented", help="the sweep's base variant (default: augmented)")
    p.add_argument("--budget", type=int, default=100, help="most runs (default: 100)")
    p.add_argument("--seed", type=int, default=0, help="optimizer seed (default: 0)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scenario key in every run, e.g. duration_s=10 (repeatable)")
    p.add_argument("--out", help="output directory (default: "
                   "runs/search/<sweep>_<requirement>_<variant>_seed<seed>)")
    p.set_defaults(func=cmd_search)
