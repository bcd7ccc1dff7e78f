"""Where a sweep case's time goes, phase by phase, in one process flying case after case.

Run: ``python benchmarks/sweep_case_cost.py`` (the first 6 draws of the shipped
``monte_carlo_600.yaml``, both variants, 12 cases), or ``--sweep envelope --limit 3``;
``--no-reuse`` computes every design afresh, parses every scenario file again and loads every
JSBSim model afresh (:mod:`bench.sim.kept_models`).

Each case is :func:`bench.studies.sweep.cases.run_case`, as a worker runs it; the phases are timed by
wrapping the functions it calls (nothing else is changed):

- *load*: resolving, merging, overriding and validating the scenario (``load_scenario``);
- *plant*: building the plant (JSBSim load) and trimming it (``build_plant``, ``wrap_plant``);
- *design*: the rest of ``assemble``: linearisation, the controller design (Eq. 11, Lyapunov
  ``P``, margins), the command;
- *reset+dispatch*: ``run_closed_loop`` minus its own in-loop time: the command samples, the
  log buffer, the plant's reset (the flying wing trims again there) and the controller's,
  choosing a loop (and, in a process's first case, compiling or loading the kernels);
- *flight*: the in-loop time the run summary reports (``run.wall_time_s``);
- *metrics*: the log frame, its units and metadata, the metrics, the assumptions report;
- *write*: the case file (``cases/<key>.json``), written by the sweep process;
- *other*: what the case took beyond all these.

The first case of each variant pays the kernels' compilation (or cache load) and the first
linearisations; the table prints the first case apart from the mean of the others.
"""

from __future__ import annotations

import argparse
import functools
import statistics
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bench.flight.build  # noqa: E402
import bench.flight.experiment  # noqa: E402
from bench.studies.sweep import load_sweep  # noqa: E402
from bench.studies.sweep.cases import run_case, write_case  # noqa: E402
from controllers import design_memo  # noqa: E402

PHASES = ("load", "plant", "design", "reset+dispatch", "flight", "metrics", "write", "other")


class PhaseClock:
    """Seconds spent per phase in the current case."""

    def __init__(self):
        self.spent: dict[str, float] = defaultdict(float)

    def wrap(self, module, name: str, phase: str) -> None:
        """Replace ``module.name`` by a version that adds its run time to ``phase``."""
        inner = getattr(module, name)

        @functools.wraps(inner)
        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return inner(*args, **kwargs)
            finally:
                self.spent[phase] += time.perf_counter() - t0
        setattr(module, name, timed)


def instrument() -> PhaseClock:
    clock = PhaseClock()
    clock.wrap(bench.flight.experiment, "load_scenario", "load")
    clock.wrap(bench.flight.build, "build_plant", "plant")
    clock.wrap(bench.flight.build, "wrap_plant", "plant")
    clock.wrap(bench.flight.experiment, "assemble", "assemble")          # plant + design
    clock.wrap(bench.flight.experiment, "run_closed_loop", "loop")        # compile + dispatch + flight
    for name in ("result_frame", "column_units", "attach", "run_metrics", "theorem_assumptions",
                 "package_versions", "git_revision"):
        clock.wrap(bench.flight.experiment, name, "metrics")
    return clock


def case_phases(clock: PhaseClock, spec, out: Path) -> dict[str, float]:
    clock.spent.clear()
    t0 = time.perf_counter()
    record = run_case(spec)
    t1 = time.perf_counter()
    write_case(out, record)
    total = time.perf_counter() - t0
    s = dict(clock.spent)
    flight = record["row"].get("sim_wall_time_s", 0.0) or 0.0
    phases = {"load": s.get("load", 0.0), "plant": s.get("plant", 0.0),
              "design": s.get("assemble", 0.0) - s.get("plant", 0.0),
              "reset+dispatch": s.get("loop", 0.0) - flight, "flight": flight,
              "metrics": s.get("metrics", 0.0), "write": time.perf_counter() - t1}
    phases["other"] = total - sum(phases.values())
    phases["total"] = total
    phases["status"] = record["status"]
    return phases


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sweep", default="monte_carlo_600")
    parser.add_argument("--limit", type=int, default=6, help="first N parameter points (all variants)")
    parser.add_argument("--no-reuse", action="store_true", help="compute every design afresh "
                        "(controllers.design_memo.reuse(False)), as before the reuse")
    args = parser.parse_args(argv)
    with design_memo.reuse(not args.no_reuse):
        return _run(args)


def _run(args) -> int:
    loaded = load_sweep(args.sweep)
    specs = loaded.cases()[: args.limit * len(loaded.scenario_paths)]
    clock = instrument()
    by_variant: dict[str, list[dict]] = defaultdict(list)
    with tempfile.TemporaryDirectory(prefix="case-cost-") as out:
        for spec in specs:
            by_variant[spec.variant].append(case_phases(clock, spec, Path(out)))
    print(f"sweep: {loaded.path.name}, {len(specs)} cases, one process, design reuse "
          f"{'off' if args.no_reuse else 'on'}; seconds per case")
    print(f"{'variant':<12}{'which':<14}" + "".join(f"{p:>17}" for p in (*PHASES, "total")))
    for variant, rows in by_variant.items():
        groups = [("first", rows[:1]), (f"mean of {len(rows) - 1}", rows[1:])]
        for label, group in groups:
            if not group:
                continue
            cells = "".join(f"{statistics.fmean(r[p] for r in group):>17.4f}" for p in (*PHASES, "total"))
            print(f"{variant:<12}{label:<14}{cells}")
        statuses = ", ".join(sorted({r['status'] for r in rows}))
        print(f"{'':<12}statuses: {statuses}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
