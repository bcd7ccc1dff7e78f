"""The ``bench`` command line.

Each sub-command lives in a module exposing ``register(subparsers)``; the
modules are listed in :data:`COMMAND_MODULES`.  Handlers return an exit status:
0 success, 1 the run departed or failed its purpose, 2 bad input (the message
names the file and key), 130 interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

from bench.scenario import SCENARIO_DIR, ScenarioError, read_mapping

COMMAND_MODULES = ("bench.cli", "bench.cli_aircraft", "bench.cli_sweep", "bench.cli_report", "bench.cli_view",
                   "bench.cli_delay")

EXAMPLES = """\
examples:
  bench list                                   the scenarios that ship
  bench run simple_augmented                   fly one, log to runs/simple_augmented/
  bench run simple_augmented --set nn.gamma1=50 --set duration_s=40 --out runs/try
"""


class _Formatter(argparse.RawDescriptionHelpFormatter):
    pass


def _print_metrics(summary: dict, stream=None) -> None:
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
        print(f"  {key:<{width}}  {value:.6g}", file=stream)
    for key in ("contraction_measure_eq25", "control_power_ratio_eq27"):
        if key in summary.get("design", {}):
            print(f"  {key:<{width}}  {summary['design'][key]:.6g}", file=stream)


def cmd_run(args) -> int:
    from bench.experiment import run_scenario
    name = Path(args.scenario).stem
    out = Path(args.out) if args.out else Path("runs") / name
    outcome = run_scenario(args.scenario, args.set or (), out_dir=out, plots=not args.no_plots)
    _print_metrics(outcome.summary)
    print(f"log: {out / 'log.parquet'}")
    if outcome.result.interrupted:
        return 130
    return 0


def cmd_list(args) -> int:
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
    p = sub.add_parser("run", help="run one scenario and write its log", formatter_class=_Formatter,
                       description="Run a scenario (a YAML file, or the name of a shipped one) and "
                                   "write log.parquet, summary.json and figures.",
                       epilog="example:\n  bench run simple_augmented --set nn.k_z=5 --out runs/kz5\n")
    p.add_argument("scenario", help="scenario file or shipped scenario name (see 'bench list')")
    p.add_argument("--out", help="output directory (default: runs/<scenario name>)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scenario key, e.g. nn.gamma1=50 (repeatable)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("list", help="list the scenarios that ship", formatter_class=_Formatter,
                       epilog="example:\n  bench list\n")
    p.set_defaults(func=cmd_list)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bench", formatter_class=_Formatter, epilog=EXAMPLES,
        description="Flight-control test bench: does an online NN rescue an existing linear autopilot?")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in COMMAND_MODULES:
        try:
            mod = importlib.import_module(module)
        except ImportError as exc:
            if exc.name == module:  # a command module not yet in this tree
                continue
            raise
        mod.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args))
    except ScenarioError as exc:
        print(f"bench: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("bench: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
