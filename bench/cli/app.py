"""The ``bench`` command line: the parser, the exit statuses, signals and errors.

Each sub-command lives in a module of :mod:`bench.cli` exposing
``register(subparsers)``; the modules are listed in :data:`COMMAND_MODULES`.  Exit statuses (every command):

* 0 success;
* 1 the command ran but failed its purpose: ``bench run`` departed (its log is
  written), ``bench sweep`` had a case that failed (not one that departed or
  could not be trimmed: those are results), a worker process died
  (:class:`bench.errors.WorkerLostError`, one line on stderr), or the disk filled up or
  was read-only while the outputs were written (one line; nothing half-written is published);
* 2 bad input: a usage error, a file or key that does not validate, a flight
  condition that cannot be trimmed, an ``--out`` that cannot be written or is in
  use.  One message on stderr names what is wrong; no traceback;
* 130 interrupted by Ctrl-C, 143 terminated by SIGTERM (the previous complete
  output is kept); 141 stdout was closed (``bench list | head -1``).

The rule for "bad input": any :class:`bench.errors.BenchInputError` (which
:class:`bench.errors.ScenarioError`, the sweep, log and output-directory errors
derive from), and any ``ValueError`` raised while a validated scenario is being
assembled (see :func:`bench.flight.experiment.assemble_named`).  Every other exception is
our bug and keeps its traceback.  ``BENCH_DEBUG=1`` shows the traceback of the
bad-input errors too.

Module imports are kept light (argparse only): the heavy ones happen inside
:func:`main`, where Ctrl-C and SIGTERM are handled.  An interrupt that lands inside an
import is still an interrupt: an extension module whose initialisation it breaks raises
``ImportError`` *from* the ``KeyboardInterrupt``, and that is reported as interrupted too, as
is any error once Ctrl-C or SIGTERM has arrived (pydantic-core, interrupted while it builds a
validator, raises a ``SchemaError`` that keeps the interrupt only in its message).

The ``bench`` executable is :func:`console_main`: after an interruption it leaves without
finalising the interpreter (every cleanup of ours has already run while the interrupt
unwound), because an interrupt can leave CPython unable to finish cleanly: one raised in
code compiled from a string (``dataclass``, ``namedtuple``) makes it kill itself with SIGINT
at exit whatever the status, and an extension whose initialisation was cut short
(matplotlib's ``ft2font``) aborts it.  :func:`main` returns the status and is what
embedding code and the tests call.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import signal
import sys

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2
EXIT_INTERRUPTED = 128 + signal.SIGINT      # 130
EXIT_TERMINATED = 128 + signal.SIGTERM      # 143
EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE     # 141, as for a program killed by SIGPIPE

#: Write errors that are the machine's, not the bench's nor the input's: a full disk, a quota,
#: a read-only file system (one line and status 1; the outputs are published whole or not at all).
DISK_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EROFS})

COMMAND_MODULES = ("bench.cli.run", "bench.cli.aircraft", "bench.cli.sweep", "bench.cli.report",
                   "bench.cli.view", "bench.cli.margins", "bench.cli.ablate", "bench.cli.delay",
                   "bench.cli.gain", "bench.cli.evaluate", "bench.cli.search")

EXAMPLES = """\
examples:
  bench list                                   the scenarios that ship
  bench run simple_augmented                   fly one, log to runs/simple_augmented/
  bench run simple_augmented --set nn.gamma1=50 --set duration_s=40 --out runs/try
"""


class Formatter(argparse.RawDescriptionHelpFormatter):
    """Help text laid out as written (examples, exit statuses)."""


def _version() -> str:
    import bench
    return f"bench {bench.__version__} ({bench.DIST_NAME})"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bench", formatter_class=Formatter, epilog=EXAMPLES,
        description="Flight-control test bench: does an online NN rescue an existing linear autopilot?")
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in COMMAND_MODULES:
        importlib.import_module(module).register(sub)
    return parser


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that it unwinds like Ctrl-C (cleanup, no partial output)."""


_terminated = False
#: Ctrl-C or SIGTERM arrived during the command: an error raised from then on is the interruption.
_signalled = False


def _on_sigint(signum, frame) -> None:
    global _signalled
    _signalled = True
    raise KeyboardInterrupt()


def _on_sigterm(signum, frame) -> None:
    global _terminated, _signalled
    _terminated = _signalled = True
    raise Terminated()


def _interrupted_status() -> int:
    return EXIT_TERMINATED if _terminated else EXIT_INTERRUPTED


def _interrupt_behind(exc: BaseException) -> bool:
    """Whether ``exc`` was raised because of an interrupt: one arrived during the command (a
    library may turn the ``KeyboardInterrupt`` into an error of its own), or a
    ``KeyboardInterrupt`` is among its causes or contexts (e.g. the ``ImportError`` of an
    extension module interrupted while it initialised)."""
    if _signalled:
        return True
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def _silence_stdout() -> None:
    """After EPIPE: point stdout at /dev/null so the interpreter's final flush does not fail too."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def _empty_argument(parser: argparse.ArgumentParser, args: argparse.Namespace) -> str | None:
    """What is wrong with the first argument of the command given as an empty text
    (``--out ''``), named as the user wrote it, or None.  No option or operand takes one: an empty ``--out`` flew into the
    default directory, an empty scenario name was "a directory" (``Path('')`` is ``.``)."""
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for action in sub.choices[args.command]._actions:
        value = getattr(args, action.dest, None)
        values = value if isinstance(value, list) else [value]
        if any(isinstance(v, str) and not v.strip() for v in values):
            if action.option_strings:
                return f"{action.option_strings[-1]} is empty; give a value, or leave the option out for its default"
            return f"the {action.metavar or action.dest} is empty; give a value"
    return None


def _check_workers(args: argparse.Namespace) -> None:
    """``--workers N`` of any command that takes it: refused below 1, and warned of above the
    cores this process may use (each worker is a process with its own JSBSim and numpy, so N
    of them on fewer cores share the cores and multiply the memory)."""
    workers = getattr(args, "workers", None)
    if workers is None:
        return
    if workers < 1:
        from bench.errors import BenchInputError
        raise BenchInputError(f"bench {args.command}: --workers {workers}: expected 1 or more")
    from bench.parallel.workers import default_workers
    cores = default_workers()
    if workers > cores and not getattr(args, "dask", None):
        print(f"bench: warning: --workers {workers} is more than the {cores} cores this process may "
              f"use: the workers share them, and each holds its own memory", file=sys.stderr)


def _run(argv: list[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_INPUT
    empty = _empty_argument(parser, args)
    if empty is not None:
        from bench.errors import BenchInputError
        raise BenchInputError(f"bench {args.command}: {empty}")
    _check_workers(args)
    code = int(args.func(args))
    return _interrupted_status() if code == EXIT_INTERRUPTED else code


def main(argv: list[str] | None = None) -> int:
    """Run one command; return its exit status (see the module docstring)."""
    global _terminated, _signalled
    _terminated = _signalled = False
    previous = {}
    try:
        previous = {signal.SIGTERM: signal.signal(signal.SIGTERM, _on_sigterm),
                    signal.SIGINT: signal.signal(signal.SIGINT, _on_sigint)}
    except ValueError:   # not the main thread (embedded use): leave the signals alone
        pass
    try:
        from bench.errors import BenchInputError, WorkerLostError
        try:
            code = _run(argv)
            sys.stdout.flush()   # an EPIPE on the last buffered output is caught here, not at exit
            return code
        except (BenchInputError, WorkerLostError) as exc:
            if os.environ.get("BENCH_DEBUG") or _signalled:
                raise            # after a signal: the interruption (below), not the worker
            print(f"bench: error: {exc}", file=sys.stderr)
            return EXIT_INPUT if isinstance(exc, BenchInputError) else EXIT_FAILED
        except OSError as exc:
            if os.environ.get("BENCH_DEBUG") or _signalled or exc.errno not in DISK_ERRNOS:
                raise
            print(f"bench: error: cannot write {exc.filename or 'the outputs'}: {exc.strerror}",
                  file=sys.stderr)
            return EXIT_FAILED
    except KeyboardInterrupt:   # also Terminated, and Ctrl-C during the imports above
        print("bench: terminated" if _terminated else "bench: interrupted", file=sys.stderr)
        return _interrupted_status()
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except Exception as exc:
        if not _interrupt_behind(exc):
            raise
        print("bench: terminated" if _terminated else "bench: interrupted", file=sys.stderr)
        return _interrupted_status()
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def console_main() -> None:
    """The ``bench`` executable: :func:`main`, then exit with its status.  After an
    interruption the interpreter is left without finalising it (see the module docstring):
    the status is then exactly 130 or 143, never a self-inflicted SIGINT or an abort."""
    code = main()
    if code in (EXIT_INTERRUPTED, EXIT_TERMINATED):
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(code)
    sys.exit(code)
