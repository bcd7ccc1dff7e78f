"""Runs the worst-case search needs to find a violation, against the 1/p of random sampling.

For each variant of the Monte Carlo file (default: the augmented 600-ft/s design) this
flies the first ``--draws`` draws of the shipped Monte Carlo (the same draws, in the same
order, as ``bench sweep monte_carlo_600``), each a full run, and measures the robustness of
every shipped requirement read at the run's start (``at: start``).  ``p`` is the fraction
of draws that violate a requirement; random sampling needs ``1/p`` runs on average to find
a violating case (geometric distribution).  Then, for each requirement with ``p > 0``
(unless ``--requirements`` names them), :func:`bench.studies.worst_case.search_worst_case` runs with
``--seeds`` optimizer seeds and the same ranges, and the runs it used are recorded.

Output: ``data/investigation/search_vs_monte_carlo.csv`` (one row per Monte Carlo estimate
and per search) and ``..._draws.csv`` (the robustness of each draw), rewritten whole after
each step, so an interrupted run keeps what it measured::

    python scripts/search_vs_monte_carlo.py --draws 100 --seeds 5 --budget 60
    python scripts/search_vs_monte_carlo.py --draws-csv data/investigation/search_vs_monte_carlo_draws.csv
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import pandas as pd

from bench.io.atomic_files import atomic_write
from bench.flight.experiment import run_scenario
from bench.analysis.requirements import is_violated, load_requirements, robustness
from bench.resources import DATA_DIR
from bench.studies.sweep.cases import load_sweep, parameter_points
from bench.studies.worst_case import search_worst_case

OUT = DATA_DIR / "investigation" / "search_vs_monte_carlo.csv"


def _write(frame: pd.DataFrame, path: Path) -> None:
    atomic_write(path, lambda tmp: frame.to_csv(tmp, index=False))


def monte_carlo(loaded, variant: str, reqs, draws: int, first: int = 0) -> pd.DataFrame:
    """The robustness of each requirement on Monte Carlo draws ``first`` .. ``draws - 1`` of ``variant``."""
    scenario = loaded.scenario_paths[variant]
    rows = []
    start = time.perf_counter()
    for i, point in list(enumerate(parameter_points(loaded.sweep)))[first:draws]:
        outcome = run_scenario(scenario, {**loaded.sweep.fixed, **point}, plots=False)
        values = robustness(reqs, outcome.frame)
        rows.append({"variant": variant, "draw": i, "departed": outcome.result.departed, **values, **point})
        print(f"{variant} draw {i + 1}/{draws}: "
              + ", ".join(f"{k} {v:.4g}" for k, v in values.items())
              + f" ({time.perf_counter() - start:.0f} s)", file=sys.stderr, flush=True)
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sweep", default="monte_carlo_600")
    parser.add_argument("--variants", nargs="+", default=["augmented"])
    parser.add_argument("--draws", type=int, default=100, help="Monte Carlo draws per variant")
    parser.add_argument("--seeds", type=int, default=5, help="optimizer seeds per requirement")
    parser.add_argument("--budget", type=int, default=60, help="most runs per search")
    parser.add_argument("--requirements", nargs="*", default=None,
                        help="requirements to search (default: each with p > 0)")
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--draws-csv", type=Path, default=None,
                        help="reuse the Monte Carlo robustness of an earlier run's _draws.csv "
                             "(the same draws) and fly only the draws it does not have")
    args = parser.parse_args(argv)
    loaded = load_sweep(args.sweep)
    reqs = [r for r in load_requirements("flight") if r.at == "start"]
    rows: list[dict] = []
    draws_out = args.out.with_name(args.out.stem + "_draws.csv")
    all_draws = []
    for variant in args.variants:
        table = pd.DataFrame()
        if args.draws_csv is not None:
            table = pd.read_csv(args.draws_csv)
            table = table[table["variant"] == variant].head(args.draws)
        if len(table) < args.draws:      # fly the draws the csv does not have
            more = monte_carlo(loaded, variant, reqs, args.draws, first=len(table))
            table = pd.concat([table, more], ignore_index=True)
        all_draws.append(table)
        _write(pd.concat(all_draws), draws_out)
        for req in reqs:
            n_bad = int(sum(is_violated(v) for v in table[req.name]))
            p = n_bad / len(table)
            rows.append({"variant": variant, "requirement": req.name, "method": "monte_carlo",
                         "seed": None, "draws_or_budget": len(table), "violations": n_bad, "p": p,
                         "runs_to_violation": (1 / p) if p > 0 else math.inf,
                         "robustness_min": float(table[req.name].min()),
                         "departures": int(table["departed"].sum())})
        _write(pd.DataFrame(rows), args.out)
        searched = args.requirements if args.requirements is not None else [
            r["requirement"] for r in rows if r["variant"] == variant and r["method"] == "monte_carlo"
            and r["violations"] > 0]
        for name in searched:
            for seed in range(args.seeds):
                start = time.perf_counter()
                result = search_worst_case(loaded, variant, name, args.budget, seed)
                print(f"{variant} {name} seed {seed}: {'violated' if result.violated else 'not violated'} "
                      f"after {result.runs_used} runs, robustness {result.robustness:.4g} "
                      f"({time.perf_counter() - start:.0f} s)", file=sys.stderr, flush=True)
                rows.append({"variant": variant, "requirement": name, "method": "cma_search",
                             "seed": seed, "draws_or_budget": args.budget,
                             "violations": int(result.violated), "p": None,
                             "runs_to_violation": result.runs_used if result.violated else math.inf,
                             "robustness_min": result.robustness,
                             "departures": sum(r.status == "departed" for r in result.history)})
                _write(pd.DataFrame(rows), args.out)
    print(pd.DataFrame(rows).to_string(index=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
