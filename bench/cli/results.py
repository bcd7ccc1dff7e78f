"""What the margin commands share: a plain-data result printed as a report or JSON, and
written to ``--out DIR`` as one JSON file."""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Mapping


def add_result_options(p, file_name: str) -> None:
    """``--set``, ``--json`` and ``--out`` of a command that prints one result."""
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scenario key, e.g. nn.gamma1=3 (repeatable)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--out", help=f"write DIR/{file_name}")


def check_result_out(out: str | Path | None) -> None:
    """Refuse, before the work, an ``--out DIR`` that cannot take the result: a file, a path
    below a file, a place not writable or on a read-only file system, or an output another
    command replaces whole (:func:`bench.io.outdir.check_out_dir`, written into).

    Raises
    ------
    bench.errors.OutputDirError
    """
    if out:
        from bench.io.outdir import check_out_dir
        check_out_dir(out, replace=False)


def emit_result(args, result: Mapping, file_name: str, report: Callable[[Mapping], str]) -> int:
    """Write ``result`` to ``args.out/file_name`` (whole, if asked) and print it: JSON with
    ``--json``, else ``report(result)``.  Returns the exit status 0."""
    from bench.io.atomic_files import atomic_write_text, strict_json
    text = strict_json(result, default=str, indent=1)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / file_name, text + "\n")
    print(text if args.json else report(result))
    if args.out and not args.json:
        print(f"written: {Path(args.out) / file_name}")
    return 0
