"""``bench run`` and ``bench list``: fly one scenario; list the scenarios that ship."""

from __future__ import annotations

import sys
from pathlib import Path

from bench.cli.app import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, Formatter


def _print_metrics(summary: dict, meta: dict, stream=None) -> None:
    """How the run ended, then each metric and design measure with its unit
    (:func:`bench.io.log_units.metric_unit`, from the log's metadata ``meta``), the
    requirements' robustness and any design check of the adaptive law that fails."""
    from bench.analysis.assumptions import failing_design_checks
    from bench.io.log_units import format_quantity, metric_unit
    stream = stream or sys.stdout
    run = summary["run"]
    status = (f"DEPARTED at t = {run['departure_time_s']:.2f} s ({run['departure_reason']})"
              if run["departed"] else "stayed in the envelope")
    if run["interrupted"]:
        status = "INTERRUPTED at t = %.2f s" % run["duration_flown_s"]
    print(f"{summary['scenario_name']}: {status}; {run['steps']} steps in {run['wall_time_s']:.2f} s",
          file=stream)
    width = max(len(k) for k in summary["metrics"])
    for key, value in summary["metrics"].items():
        print(f"  {key:<{width}}  {format_quantity(value, metric_unit(key, meta))}", file=stream)
    for key in ("contraction_measure_eq25", "control_power_ratio_eq27"):
        if key in summary.get("design", {}):
            value = summary["design"][key]
            print(f"  {key:<{width}}  {format_quantity(value, metric_unit(key, meta))}", file=stream)
    for name, value in summary.get("requirements", {}).get("robustness", {}).items():
        verdict = ("no failure to recover from" if value is None
                   else f"{float(value):.4g} ({'violated' if not float(value) > 0 else 'satisfied'})")
        print(f"  requirement {name}: robustness {verdict}", file=stream)
    for line in failing_design_checks(summary.get("design", {})):     # the law's own checks
        print(f"  design check {line}", file=stream)


RUN_EPILOG = """\
example:
  bench run simple_augmented --set nn.k_z=5 --out runs/kz5

exit status: 0 flew the whole duration; 1 departed (log, summary and figures are written);
2 bad input (scenario, --set, untrimmable flight condition, --out); 130 Ctrl-C, 143 SIGTERM:
stopped in flight, what was flown is written like any run (summary.json run.interrupted:
true); stopped before the flight, or again while writing, nothing is (--out keeps its
previous complete result).
"""


def _flying(name: str, scenario, overrides=()) -> None:
    """Say that ``scenario`` flies, and warn of a command it will never see move, of a run
    length that is no whole number of steps and of a ``--set`` that changes nothing (a key of
    a law that is not enabled)."""
    from bench.config.scenario import parse_override
    keys = [".".join(parse_override(o)[0]) for o in overrides]
    for note in (scenario.idle_commands() + scenario.rounded_duration()
                 + [f"--set {n}" for n in scenario.inert_keys(keys)]):
        print(f"bench: warning: {note}", file=sys.stderr)
    print(f"flying {name}: {scenario.duration_s:g} s (Ctrl-C stops it and keeps what was flown)",
          file=sys.stderr, flush=True)


def cmd_run(args) -> int:
    from bench.flight.experiment import run_scenario
    from bench.io.outdir import check_out_dir
    name = Path(args.scenario).stem
    out = Path(args.out) if args.out else Path("runs") / name
    check_out_dir(out, kind="run")   # before the scenario is even loaded: a bad --out costs nothing
    outcome = run_scenario(args.scenario, args.set or (), out_dir=out, plots=not args.no_plots,
                           keep_interrupted=True,
                           on_flight=lambda scenario: _flying(name, scenario, args.set or ()))
    _print_metrics(outcome.summary, outcome.frame.attrs.get("metadata") or {})
    if outcome.result.interrupted:
        print(f"stopped: kept the {outcome.summary['run']['duration_flown_s']:g} s flown; "
              f"log: {out / 'log.parquet'}", file=sys.stderr)
        return EXIT_INTERRUPTED
    print(f"log: {out / 'log.parquet'}")
    return EXIT_FAILED if outcome.result.departed else EXIT_OK


def cmd_list(args) -> int:
    from bench.errors import ScenarioError
    from bench.config.scenario import SCENARIO_DIR, read_mapping
    files = sorted(SCENARIO_DIR.glob("*.yaml"))
    width = max((len(f.stem) for f in files), default=0)
    for f in files:
        try:
            desc = read_mapping(f).get("description", "")
        except ScenarioError as exc:
            desc = f"(invalid: {exc})"
        print(f"{f.stem:<{width}}  {desc}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("run", help="run one scenario and write its log", formatter_class=Formatter,
                       description="Run a scenario (a YAML file, or the name of a shipped one) and "
                                   "write log.parquet, summary.json and figures.",
                       epilog=RUN_EPILOG)
    p.add_argument("scenario", help="scenario file or shipped scenario name (see 'bench list')")
    p.add_argument("--out", help="output directory (default: runs/<scenario name>)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scenario key, e.g. nn.gamma1=50 (repeatable)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("list", help="list the scenarios that ship", formatter_class=Formatter,
                       epilog="example:\n  bench list\n")
    p.set_defaults(func=cmd_list)


