"""Running a sweep: lock its directory, fly what is not finished yet, assemble the table."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator

import numpy as np
import pandas as pd

from bench.io.atomic_files import remove_stale_temporaries
from bench.io.outdir import DirLock, check_out_dir
from bench.studies.sweep.schema import CASES_DIR, FINISHED_STATUSES, OUTCOME_STATUSES, RUN_TIME_COLUMNS
from bench.studies.sweep.cases import (CaseSpec, LoadedSweep, load_sweep, read_case, record_row, table_of_rows,
                               write_case, write_table)
from bench.studies.sweep.executors import connect_dask, execute


# ------------------------------------------------------------------------ sweep
@dataclass
class SweepResult:
    """What a sweep did: the table, and which cases ran now and which were already finished
    (``ran``, ``skipped``: keys in sweep order); ``repeats``: places of the sweep whose point
    an earlier place already flies (each has its row in the table, from that one flight)."""

    table: pd.DataFrame
    out_dir: Path
    ran: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    interrupted: bool = False
    repeats: int = 0

    def count(self, status: str) -> int:
        return int((self.table["status"] == status).sum()) if len(self.table) else 0

    @property
    def failures(self) -> int:
        """Cases that failed (``error``, ``lost``): not results of the sweep but failures of it."""
        return int((~self.table["status"].isin(OUTCOME_STATUSES)).sum()) if len(self.table) else 0


def _progress(total: int, enabled: bool, skipped: int):
    from tqdm import tqdm
    return tqdm(total=total, unit="case", disable=not enabled, dynamic_ncols=True,
                desc=f"sweep ({skipped} done before)" if skipped else "sweep")


def run_sweep(sweep: str | Path | LoadedSweep, out_dir: str | Path, workers: int | None = None,
              dask: Any = None, logs: bool = False, retry_failed: bool = False, progress: bool = True,
              on_case: Callable[[dict], None] | None = None) -> SweepResult:
    """Run every case of a sweep not already finished in ``out_dir``; write the table.

    Parameters
    ----------
    sweep : a sweep file, a shipped sweep's name, or a :class:`LoadedSweep`
    out_dir : directory of ``cases/``, ``results.parquet``, ``results.csv`` (and ``logs/``)
    workers, dask : see :func:`execute`
    logs : keep each case's log and figures in ``out_dir/logs/<key>/``
    retry_failed : run again the cases recorded with an error
    progress : show a progress bar (cases done, failed, ETA) on stderr
    on_case : called with each record as it is written

    Returns
    -------
    SweepResult
        ``interrupted`` is True after Ctrl-C (or SIGTERM in the CLI): the finished
        cases are kept and the table holds them; the next start resumes.

    Raises
    ------
    SweepError
        For a bad sweep file or an unusable ``dask`` address (before anything runs).
    bench.errors.OutputDirError
        For an ``out_dir`` that cannot be written or that another process is writing.
    """
    loaded = sweep if isinstance(sweep, LoadedSweep) else load_sweep(sweep)
    out = check_out_dir(out_dir, replace=False, kind="sweep")
    client = connect_dask(dask) if isinstance(dask, str) else dask
    try:
        with DirLock(out):
            out.mkdir(parents=True, exist_ok=True)
            remove_stale_temporaries((out, out / CASES_DIR))
            return _run_locked(loaded, Path(out_dir), workers, client, logs, retry_failed, progress,
                               on_case)
    finally:
        if client is not None and client is not dask:
            client.close()


def _run_locked(loaded: LoadedSweep, out: Path, workers, dask, logs, retry_failed, progress,
                on_case) -> SweepResult:
    """Fly the cases not finished yet, one record at a time, then assemble the table from the
    case files: neither the cases nor their records are ever all held in memory.  What is
    kept per case while the sweep runs is a flag in three arrays by the case's place in the
    sweep (which cases count, which were finished before, which ran now): no Python object per
    case outlives it, so memory stays flat however many cases there are."""
    log_root = out / "logs" if logs else None
    origin, done_before = _origins_and_finished(loaded.iter_cases(log_root), out, retry_failed)
    first = origin == np.arange(origin.size)
    ran_now = np.zeros_like(first)
    pending_count = int(np.sum(first & ~done_before))
    position: dict[str, int] = {}       # of the cases handed out and not back yet

    def pending() -> Iterator[CaseSpec]:
        for pos, spec in enumerate(loaded.iter_cases(log_root)):
            if first[pos] and not done_before[pos]:
                position[spec.key] = pos
                yield spec
    result = SweepResult(pd.DataFrame(), out, repeats=int(np.sum(~first)))
    lost: dict[str, dict] = {}          # records not written (their worker died): rerun next time
    failed = departed = 0
    bar = _progress(pending_count, progress, int(done_before.sum()))
    try:
        for spec, record in execute(pending(), workers, dask, count=pending_count):
            if record["status"] in FINISHED_STATUSES:
                write_case(out, record)
            else:
                lost[spec.key] = record
            ran_now[position.pop(spec.key)] = True
            failed += record["status"] not in OUTCOME_STATUSES
            departed += record["status"] == "departed"
            bar.set_postfix(failed=failed, departed=departed, refresh=False)
            bar.update()
            if on_case is not None:
                on_case(record)
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        bar.close()
    for pos, spec in enumerate(loaded.iter_cases(log_root)):
        if ran_now[pos]:
            result.ran.append(spec.key)
        elif done_before[pos]:
            result.skipped.append(spec.key)
    flown = (ran_now | done_before)[origin]          # a repeated point: as its first place
    result.table = table_of_rows(
        record_row(record, loaded.sweep.varied_keys)
        for record in _records_in_order(loaded.iter_cases(log_root), out, flown, lost))
    if len(result.table):
        write_table(out, result.table)
    return result


def _origins_and_finished(specs: Iterable[CaseSpec], out: Path,
                          retry_failed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Per case (by place in ``specs``): the place of the first case with its key (int), and
    whether ``out`` holds it finished (bool; an ``error`` counts as not finished with
    ``retry_failed``).

    A point listed twice (two equal ``cases``, or equal Monte Carlo draws of whole-number or
    stepped keys) is flown once, at its first place, since runs are deterministic, and has a
    row at each place: a Monte Carlo counts every draw."""
    seen: dict[str, int] = {}
    origin, finished = [], []
    for pos, spec in enumerate(specs):
        first = seen.setdefault(spec.key, pos)
        done = read_case(out, spec.key) if first == pos else None
        origin.append(first)
        finished.append(done is not None and not (retry_failed and done["status"] == "error"))
    return np.array(origin, dtype=np.int64), np.array(finished, dtype=bool)


def _records_in_order(specs: Iterable[CaseSpec], out: Path, wanted: np.ndarray,
                      lost: dict[str, dict]) -> Iterator[dict]:
    """The records of the ``wanted`` cases (bool per place in ``specs``) in sweep order, read
    back from ``cases/`` (or the lost ones, never written), each at its place in this sweep."""
    for pos, spec in enumerate(specs):
        if not wanted[pos]:
            continue
        record = lost.get(spec.key) or read_case(out, spec.key)
        if record is not None:
            yield {**record, "index": spec.index}


def comparable(table: pd.DataFrame) -> pd.DataFrame:
    """The table without its run-time columns: equal for equal sweep files (determinism checks)."""
    return table.drop(columns=[c for c in RUN_TIME_COLUMNS if c in table]).reset_index(drop=True)
