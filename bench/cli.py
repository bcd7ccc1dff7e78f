"""The ``bench`` command line.

Each sub-command lives in a module exposing ``register(subparsers)``; the
modules are listed in :data:`COMMAND_MODULES`.  Exit statuses (every command):

* 0 success;
* 1 the command ran but failed its purpose: ``bench run`` departed (its log is
  written), ``bench sweep`` had a case that failed (not one that departed or
  could not be trimmed: those are results);
* 2 bad input: a usage error, a file or key that does not validate, a flight
  condition that cannot be trimmed, an ``--out`` that cannot be written or is in
  use.  One message on stderr names what is wrong; no traceback;
* 130 interrupted by Ctrl-C, 143 terminated by SIGTERM (the previous complete
  output is kept); 141 stdout was closed (``bench list | head -1``).

The rule for "bad input": any :class:`bench.errors.BenchInputError` (which
:class:`bench.scenario.ScenarioError`, the sweep, log and output-directory errors
derive from), and any ``ValueError`` raised while a validated scenario is being
assembled (see :func:`bench.experiment._assemble`).  Every other exception is
our bug and keeps its traceback.  ``BENCH_DEBUG=1`` shows the traceback of the
bad-input errors too.

Module imports are kept light (argparse only): the heavy ones happen inside
:func:`main`, where Ctrl-C and SIGTERM are handled.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
from pathlib import Path

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2
EXIT_INTERRUPTED = 128 + signal.SIGINT      # 130
EXIT_TERMINATED = 128 + signal.SIGTERM      # 143
EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE     # 141, as for a program killed by SIGPIPE

COMMAND_MODULES = ("bench.cli", "bench.cli_aircraft", "bench.cli_sweep", "bench.cli_report", "bench.cli_view",
                   "bench.cli_margins", "bench.cli_ablate", "bench.cli_delay")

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


RUN_EPILOG = """\
example:
  bench run simple_augmented --set nn.k_z=5 --out runs/kz5

exit status: 0 flew the whole duration; 1 departed (log, summary and figures are written);
2 bad input (scenario, --set, untrimmable flight condition, --out); 130 Ctrl-C, 143 SIGTERM
(nothing written: --out keeps its previous complete result).
"""


def cmd_run(args) -> int:
    from bench.experiment import run_scenario
    from bench.outdir import check_out_dir
    name = Path(args.scenario).stem
    out = Path(args.out) if args.out else Path("runs") / name
    check_out_dir(out)   # before the scenario is even loaded: a bad --out costs nothing
    outcome = run_scenario(args.scenario, args.set or (), out_dir=out, plots=not args.no_plots)
    _print_metrics(outcome.summary)
    if outcome.result.interrupted:
        print(f"nothing written; {out} is as it was", file=sys.stderr)
        return EXIT_INTERRUPTED
    print(f"log: {out / 'log.parquet'}")
    return EXIT_FAILED if outcome.result.departed else EXIT_OK


def cmd_list(args) -> int:
    from bench.scenario import SCENARIO_DIR, ScenarioError, read_mapping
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
                       epilog=RUN_EPILOG)
    p.add_argument("scenario", help="scenario file or shipped scenario name (see 'bench list')")
    p.add_argument("--out", help="output directory (default: runs/<scenario name>)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scenario key, e.g. nn.gamma1=50 (repeatable)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("list", help="list the scenarios that ship", formatter_class=_Formatter,
                       epilog="example:\n  bench list\n")
    p.set_defaults(func=cmd_list)


def _version() -> str:
    import bench
    return f"bench {bench.__version__} ({bench.DIST_NAME})"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bench", formatter_class=_Formatter, epilog=EXAMPLES,
        description="Flight-control test bench: does an online NN rescue an existing linear autopilot?")
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in COMMAND_MODULES:
        importlib.import_module(module).register(sub)
    return parser


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that it unwinds like Ctrl-C (cleanup, no partial output)."""


_terminated = False


def _on_sigterm(signum, frame) -> None:
    global _terminated
    _terminated = True
    raise Terminated()


def _interrupted_status() -> int:
    return EXIT_TERMINATED if _terminated else EXIT_INTERRUPTED


def _silence_stdout() -> None:
    """After EPIPE: point stdout at /dev/null so the interpreter's final flush does not fail too."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def _run(argv: list[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_INPUT
    code = int(args.func(args))
    return _interrupted_status() if code == EXIT_INTERRUPTED else code


def main(argv: list[str] | None = None) -> int:
    """Run one command; return its exit status (see the module docstring)."""
    global _terminated
    _terminated = False
    previous = None
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:   # not the main thread (embedded use): leave SIGTERM alone
        pass
    try:
        from bench.errors import BenchInputError
        try:
            code = _run(argv)
            sys.stdout.flush()   # an EPIPE on the last buffered output is caught here, not at exit
            return code
        except BenchInputError as exc:
            if os.environ.get("BENCH_DEBUG"):
                raise
            print(f"bench: error: {exc}", file=sys.stderr)
            return EXIT_INPUT
    except KeyboardInterrupt:   # also Terminated, and Ctrl-C during the imports above
        print("bench: terminated" if _terminated else "bench: interrupted", file=sys.stderr)
        return _interrupted_status()
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
